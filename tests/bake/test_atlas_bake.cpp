// The GMCG atlas as the bake's input (atlas_bake.h; paper §4-5, Fig. 13) on real atlases: a
// subdivided cube (exact cut and copy counts) and spot's control mesh at MIP levels 0, 1, 2.
// Invariants: validate() is empty; every kept interior arc is an x1 cut with (L + 1) copies at
// l = 0 and L 2^l x 2^l at l >= 1, every other interior arc a visible cut; at l = 0 the two texels
// of a copy are one 3D point; a baked smooth function is bit-identical across every copy at every
// MIP level 0..l of an order-independent 2 x 2 box chain. Must-fail: a moved copy texel, one
// changed texel value, and the bake without the cut relations are all detected. The seam check
// (seam_check.h) passes with 0 code difference on every x1 seam edge at l = 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "../mesh_builders.h"
#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/union_find.h"
#include "../scratch_dir.h"

namespace rectatlas::bake {
namespace {

namespace fs = std::filesystem;

struct Built {
  core::HalfedgeMesh mesh;
  core::LayoutResult layout;
  core::AtlasResult atlas;
  BakeAtlas bake;
  AtlasBakeReport report;
};

std::unique_ptr<Built> build(const core::PolygonSoup& soup, core::AtlasOptions options,
                             core::LayoutOptions layoutOptions = {}) {
  auto b = std::make_unique<Built>();
  b->mesh = core::HalfedgeMesh::build(soup);
  b->layout = core::computeLayout(b->mesh, layoutOptions);
  EXPECT_EQ(b->layout.validate(), "");
  b->atlas = core::computeAtlas(b->layout, options);
  EXPECT_EQ(b->atlas.validate(), "");
  b->bake = bakeAtlasOf(b->layout, b->atlas, &b->report);
  return b;
}

core::AtlasOptions perUnit(double texelsPerUnit, uint32_t mipLevel) {
  core::AtlasOptions o;
  o.targets.texelsPerUnit = texelsPerUnit;
  o.targets.mipLevel = mipLevel;
  return o;
}

core::AtlasOptions texels(double count, uint32_t mipLevel) {
  core::AtlasOptions o;
  o.targets.texels = count;
  o.targets.mipLevel = mipLevel;
  return o;
}

// The cube [0,3]^3 as its six faces: the traced graph without track removal (which leaves two
// strips of three faces); every node then has three corners.
std::unique_ptr<Built> sixFaceCube(core::AtlasOptions options) {
  core::LayoutOptions sixFaces;
  sixFaces.removeTracks = false;
  return build(test::subdividedCube(3), options, sixFaces);
}

core::PolygonSoup spot() { return core::readMesh(std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj"); }

// Interior arcs, those whose arc constraint sizing kept, and the copies those should give
// ((L + 1) at l = 0, L 2^l x 2^l at l >= 1, with L the kept half-arc length), from the layout and
// the sizing alone.
struct ArcCounts {
  uint32_t interior = 0, kept = 0;
  uint64_t copies = 0;
};

ArcCounts arcCounts(const Built& b, uint32_t mipLevel) {
  const core::HalfedgeMesh& mesh = b.layout.layoutMesh.mesh();
  const auto& L = b.layout.patches;
  const uint32_t S = 1u << mipLevel;
  std::vector<int32_t> keptLength(L.arcs.size(), 0);
  for (size_t c = 0; c < b.atlas.problem.arcConstraints.size(); ++c)
    if (b.atlas.sizes.drop[c] == core::sizing::ArcDrop::Kept)
      keptLength[b.atlas.problem.arcConstraints[c].arc] = b.atlas.sizes.length[b.atlas.problem.arcConstraints[c].a];
  ArcCounts n;
  for (uint32_t a = 0; a < L.arcs.size(); ++a) {
    if (mesh.isBoundary(core::HalfedgeMesh::edge(core::HalfedgeId(L.arcHalfedges[L.arcs[a].first])))) continue;
    ++n.interior;
    if (keptLength[a] == 0) continue;
    ++n.kept;
    n.copies += mipLevel == 0 ? uint64_t(keptLength[a]) + 1 : uint64_t(keptLength[a]) * S * S;
  }
  return n;
}

void signal(const glm::vec3& p, const glm::vec3& n, float* out) {
  out[0] = 0.5f + 0.4f * std::sin(2.1f * p.x + 0.7f * p.y * p.z) * std::cos(1.3f * p.z);
  out[1] = 0.5f + 0.45f * n.x * std::cos(1.7f * p.y);
}

// The box chain, each texel the mean of its 2 x 2 block summed in sorted order (independent of
// the block's orientation, so equal sets of values give bit-identical means).
std::vector<Image> mipChain(const Image& level0, uint32_t levels) {
  std::vector<Image> chain{level0};
  for (uint32_t j = 1; j < levels; ++j) {
    const Image& f = chain.back();
    Image c(f.width / 2, f.height / 2, f.channels);
    for (uint32_t y = 0; y < c.height; ++y)
      for (uint32_t x = 0; x < c.width; ++x)
        for (uint32_t ch = 0; ch < c.channels; ++ch) {
          float v[4] = {f.texel((2 * y) * f.width + 2 * x)[ch], f.texel((2 * y) * f.width + 2 * x + 1)[ch],
                        f.texel((2 * y + 1) * f.width + 2 * x)[ch], f.texel((2 * y + 1) * f.width + 2 * x + 1)[ch]};
          std::sort(v, v + 4);
          c.texel(y * c.width + x)[ch] = ((v[0] + v[1]) + (v[2] + v[3])) * 0.25f;
        }
    chain.push_back(std::move(c));
  }
  return chain;
}

// Per MIP level j: how many level-j texel pairs the x1 copies relate completely (all 4^j level-0
// texels of one block copied into one block of the other side) and how many of those differ.
// Pads (texel_grid.h TexelPad, l >= 1): their padding texels are the partner plus an offset, so a
// pair of level-j blocks j < l holding pad texels is checked with the pad relation (padA - inB ==
// padB - inA, on the other pair of the same pads) instead, and at level l (equal sums of different
// values) to float rounding, 1e-6. Node relations (texel_grid.h NodeRelation, l >= 1): a pair of
// blocks holding a node texel is counted but not compared (its texels are their base plus an
// offset field; SpotNodeRelationsAreExactAndNearerTheContinuedPoints checks the lookups there).
struct LevelCheck {
  std::vector<uint64_t> pairs, mismatches;
  uint64_t padPairs = 0;  // pairs of any level checked through the pad relation
};

LevelCheck checkCopies(const BakeAtlas& atlas, const std::vector<Image>& chain) {
  LevelCheck r;
  std::vector<uint8_t> isPad(atlas.texelCount(), 0);
  for (const Cut& cut : atlas.cuts)
    for (const TexelPad& p : cut.pads) isPad[p.padA] = isPad[p.padB] = 1;
  std::vector<uint8_t> isNode(atlas.texelCount(), 0);
  for (const NodeRelation& node : atlas.nodes)
    for (const NodeTexel& t : node.texels) isNode[t.texel] = 1;
  for (uint32_t j = 0; j < chain.size(); ++j) {
    const uint32_t w = atlas.width, bw = w >> j;
    const auto block = [&](uint32_t t) { return uint64_t((t / w) >> j) * bw + ((t % w) >> j); };
    uint64_t pairs = 0, mismatches = 0;
    for (const Cut& cut : atlas.cuts) {
      if (cut.kind != CutKind::kInvisibleX1) continue;
      std::map<std::pair<uint64_t, uint64_t>, uint32_t> count;
      std::map<std::pair<uint64_t, uint64_t>, bool> padded, atNode;
      for (const TexelCopy& c : cut.copies) {
        ++count[{block(c.a), block(c.b)}];
        padded[{block(c.a), block(c.b)}] |= isPad[c.a] || isPad[c.b];
        atNode[{block(c.a), block(c.b)}] |= isNode[c.a] || isNode[c.b];
      }
      std::map<uint64_t, std::array<uint64_t, 3>> padOf;  // padA block -> inB, padB, inA blocks
      for (const TexelPad& p : cut.pads) padOf[block(p.padA)] = {block(p.inB), block(p.padB), block(p.inA)};
      for (const auto& [key, n] : count) {
        if (n != (1u << (2 * j))) continue;
        if (atNode[key]) {
          ++pairs;
          continue;
        }
        const float* a = chain[j].texel(uint32_t(key.first));
        const float* b = chain[j].texel(uint32_t(key.second));
        if (padded[key]) {
          ++r.padPairs;
          const auto it = padOf.find(key.first);
          if (j + 1 < chain.size() && it == padOf.end()) continue;  // (inA, padB): checked with its padA
          pairs += j + 1 < chain.size() ? 2 : 1;                   // the relation covers both pairs
          for (uint32_t ch = 0; ch < chain[j].channels; ++ch) {
            const float d = j + 1 < chain.size()
                                ? (a[ch] - b[ch]) - (chain[j].texel(uint32_t(it->second[1]))[ch] -
                                                     chain[j].texel(uint32_t(it->second[2]))[ch])
                                : a[ch] - b[ch];
            if (std::abs(d) > 1e-6f) {
              ++mismatches;
              break;
            }
          }
          continue;
        }
        ++pairs;
        for (uint32_t ch = 0; ch < chain[j].channels; ++ch)
          if (a[ch] != b[ch]) {
            ++mismatches;
            break;
          }
      }
    }
    r.pairs.push_back(pairs);
    r.mismatches.push_back(mismatches);
  }
  return r;
}

// The half-arc length of each x1 cut, from its copy count.
uint32_t cutLength(const Cut& cut, uint32_t mipLevel) {
  const uint32_t S = 1u << mipLevel;
  return mipLevel == 0 ? uint32_t(cut.copies.size()) - 1 : uint32_t(cut.copies.size()) / (S * S);
}

TEST(AtlasBake, CubeHasTwelveX1CutsWithExactCopyCounts) {
  // The cube [0,3]^3: six 3 x 3 squares; at 2 texels per unit each patch is 6 x 6 at level l
  // when the level-0 scale is 2 * 2^l.
  for (uint32_t l : {0u, 1u, 2u}) {
    const auto b = sixFaceCube(perUnit(2.0 * (1u << l), l));
    EXPECT_EQ(b->bake.validate(), "");
    EXPECT_EQ(b->bake.mipLevel, l);
    EXPECT_EQ(b->bake.patches.size(), 6u);
    const uint32_t S = 1u << l;
    for (const PatchRect& r : b->bake.patches) {
      EXPECT_EQ(r.w, 7 * S);
      EXPECT_EQ(r.h, 7 * S);
      EXPECT_EQ(r.x % S, 0u);
      EXPECT_EQ(r.y % S, 0u);
    }
    EXPECT_EQ(b->report.x1Cuts, 12u) << "l = " << l;
    EXPECT_EQ(b->report.visibleCuts, 0u);
    EXPECT_EQ(b->report.unpairedArcs + b->report.lengthMismatches, 0u);
    ASSERT_EQ(b->bake.cuts.size(), 12u);
    // l = 0: 7 texels per arc; l >= 1: 6 S columns x S / 2 layers x 2 directions, plus at each of
    // the 8 valence-3 corners three P x P squares (P = S / 2).
    const uint32_t perCut = l == 0 ? 7 : 6 * S * S, P = S / 2;
    for (const Cut& cut : b->bake.cuts) EXPECT_GE(cut.copies.size(), perCut);
    EXPECT_EQ(b->report.valence3Nodes, l == 0 ? 0u : 8u);
    EXPECT_EQ(b->report.extendedEnds, 0u);
    uint32_t copies = 0;
    for (const Cut& cut : b->bake.cuts) copies += uint32_t(cut.copies.size());
    EXPECT_EQ(copies, 12 * perCut + (l == 0 ? 0 : 8 * 3 * P * P));
    EXPECT_EQ(b->report.copies, copies);
    EXPECT_EQ(b->bake.triangleCount(), 6u * 9 * 2);
  }
}

TEST(AtlasBake, SpotCutsAreTheKeptAndDroppedInteriorArcs) {
  for (uint32_t l : {0u, 1u, 2u}) {
    const auto b = build(spot(), texels(1 << 16, l));
    EXPECT_EQ(b->bake.validate(), "") << "l = " << l;
    EXPECT_EQ(b->bake.width, b->atlas.width());
    EXPECT_EQ(b->bake.height, b->atlas.height());
    EXPECT_EQ(b->bake.patches.size(), b->layout.patchCount());
    const ArcCounts n = arcCounts(*b, l);
    EXPECT_GT(n.kept, 0u);
    EXPECT_EQ(b->report.x1Cuts, n.kept) << "l = " << l;
    EXPECT_EQ(b->report.unpairedArcs, 0u);
    EXPECT_EQ(b->report.lengthMismatches, 0u);
    EXPECT_EQ(b->report.x1Cuts + b->report.visibleCuts, n.interior);
    EXPECT_EQ(b->bake.cuts.size(), n.interior);
    // Along the arcs as counted from sizing, plus 2 P^2 per extended arc end and 3 P^2 per
    // valence-3 node (l >= 1, P = 2^(l-1)).
    const uint64_t P = l == 0 ? 0 : 1u << (l - 1);
    const uint64_t expected = n.copies + b->report.extendedEnds * 2 * P * P + b->report.valence3Nodes * 3 * P * P;
    if (l == 0) EXPECT_EQ(b->report.extendedEnds + b->report.valence3Nodes, 0u);
    else EXPECT_GT(b->report.extendedEnds, 0u);
    EXPECT_EQ(b->report.copies, expected);
    uint64_t copies = 0;
    for (const Cut& cut : b->bake.cuts) {
      EXPECT_NE(cut.patchA, kNoPatch);
      EXPECT_NE(cut.patchB, kNoPatch);
      if (cut.kind == CutKind::kVisible) EXPECT_TRUE(cut.copies.empty());
      else EXPECT_EQ(cut.kind, CutKind::kInvisibleX1);
      copies += cut.copies.size();
    }
    EXPECT_EQ(copies, expected);
  }
}

// l = 0: both texels of a copy sit on one 3D point (from the samples' positions). Must-fail: a
// copy moved by one texel along its patch is caught.
TEST(AtlasBake, X1CopiesAreOneThreeDPoint) {
  for (const bool cube : {true, false}) {
    const auto b = cube ? sixFaceCube(perUnit(3, 0)) : build(spot(), texels(1 << 16, 0));
    const TexelSamples s = computeTexelSamples(b->bake);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : b->bake.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float tolerance = 1e-4f * glm::length(hi - lo);
    const auto far = [&](const TexelCopy& c) {
      return s.triangle[c.a] == kNoTriangle || s.triangle[c.b] == kNoTriangle ||
             glm::length(s.position[c.a] - s.position[c.b]) > tolerance;
    };
    uint32_t checked = 0, bad = 0;
    for (const Cut& cut : b->bake.cuts)
      for (const TexelCopy& c : cut.copies) {
        ++checked;
        bad += far(c);
      }
    EXPECT_GT(checked, 0u);
    EXPECT_EQ(bad, 0u) << (cube ? "cube" : "spot");
    // Must-fail: the first copy of the longest cut, its b texel one step along the cut.
    const Cut* longest = nullptr;
    for (const Cut& cut : b->bake.cuts)
      if (!longest || cut.copies.size() > longest->copies.size()) longest = &cut;
    ASSERT_NE(longest, nullptr);
    ASSERT_GE(longest->copies.size(), 3u);
    const TexelCopy moved{longest->copies[0].a, longest->copies[1].b};
    EXPECT_TRUE(far(moved)) << "must-fail: a copy one texel off is not one 3D point";
  }
}

// A smooth function baked through the relations: bit-identical across every complete copy pair at
// every MIP level 0..l. Expected pair counts per level (from the cut lengths L, S = 2^l):
// l = 0: L + 1 per cut; level j < l: 2 (L S / 2^j) (S / 2 / 2^j); level l: L - 1.
TEST(AtlasBake, BakedCopiesAreBitIdenticalAtEveryMipLevel) {
  for (const bool cube : {true, false})
    for (uint32_t l : {0u, 1u, 2u}) {
      const auto b = cube ? sixFaceCube(perUnit(3.0 * (1u << l), l))
                          : build(spot(), texels(1 << 16, l));
      const BakeAtlas& atlas = b->bake;
      const TexelSamples s = computeTexelSamples(atlas);
      const Image image = bakeSurfaceFunction(atlas, s, 2, signal);
      const std::vector<Image> chain = mipChain(image, l + 1);
      const LevelCheck r = checkCopies(atlas, chain);
      const uint32_t S = 1u << l;
      for (uint32_t j = 0; j <= l; ++j) {
        uint64_t expected = 0;
        for (const Cut& cut : atlas.cuts) {
          if (cut.kind != CutKind::kInvisibleX1) continue;
          const uint64_t L = cutLength(cut, l);
          if (l == 0) expected += L + 1;
          else if (j < l) expected += 2 * (L * S >> j) * ((S / 2) >> j);
          else expected += L - 1;
        }
        // Node extensions and valence-3 corners (l >= 1) add pairs; l = 0 is exact.
        if (l == 0) EXPECT_EQ(r.pairs[j], expected) << (cube ? "cube" : "spot");
        else EXPECT_GE(r.pairs[j], expected) << (cube ? "cube" : "spot") << " l = " << l << " level " << j;
        EXPECT_EQ(r.mismatches[j], 0u) << (cube ? "cube" : "spot") << " l = " << l << " level " << j;
      }
      if (l > 0) {
        EXPECT_GT(r.padPairs, 0u) << (cube ? "cube" : "spot") << " l = " << l;
      }

      // Every group of copies holds at most one texel covered by a triangle at l >= 1 (padding
      // copies the inside), i.e. no relation merges two different surface points.
      if (l > 0) {
        core::UnionFind groups(atlas.texelCount());
        for (const Cut& c : atlas.cuts)
          for (const TexelCopy& copy : c.copies) groups.unite(copy.a, copy.b);
        std::vector<uint32_t> coveredIn(atlas.texelCount(), 0);
        uint32_t merged = 0;
        for (uint32_t t = 0; t < atlas.texelCount(); ++t)
          if (s.triangle[t] != kNoTriangle && ++coveredIn[groups.find(t)] == 2) ++merged;
        EXPECT_EQ(merged, 0u) << (cube ? "cube" : "spot") << " l = " << l;
      }

      // Must-fail 1: one copied texel changed after the bake.
      Image broken = image;
      const Cut* cut = nullptr;
      for (const Cut& c : atlas.cuts)
        if (c.kind == CutKind::kInvisibleX1) cut = &c;
      ASSERT_NE(cut, nullptr);
      broken.texel(cut->copies[cut->copies.size() / 2].b)[0] += 1.0f / 64;
      const LevelCheck rb = checkCopies(atlas, mipChain(broken, l + 1));
      EXPECT_GT(rb.mismatches[0], 0u) << "must-fail: a changed copy";
      // Must-fail 2 (l >= 1): the same bake without the cut relations leaves the padding to
      // dilation. (At l = 0 both sides evaluate the function at the same 3D point and may agree
      // even without relations: the cube's do.)
      if (l == 0) continue;
      BakeAtlas plain = atlas;
      for (Cut& c : plain.cuts) c.copies.clear();
      const TexelSamples ps = computeTexelSamples(plain);
      const LevelCheck rp = checkCopies(atlas, mipChain(bakeSurfaceFunction(plain, ps, 2, signal), l + 1));
      for (uint32_t j = 0; j <= l; ++j)
        EXPECT_GT(rp.mismatches[j], 0u) << "must-fail: without relations, level " << j;
    }
}

// mesh.obj + atlas.json rebuild the same atlas: triangles' patches, cuts and copies.
TEST(AtlasBake, SpotRoundTripThroughAtlasJson) {
  for (uint32_t l : {0u, 2u}) {
    const auto b = build(spot(), texels(1 << 16, l));
    const fs::path dir = rectatlas::test::scratchPath("rectatlas_test_atlas_bake_rt" + std::to_string(l));
    fs::remove_all(dir);
    fs::create_directories(dir);
    core::ObjWriteOptions obj;
    obj.precision = 0;
    core::writeObj(atlasSoup(b->bake), (dir / "mesh.obj").string(), obj);
    writeAtlasJson(describeAtlas(b->bake), "mesh.obj", (dir / "atlas.json").string());
    const BakeAtlas back = loadAtlas((dir / "atlas.json").string());
    EXPECT_EQ(back.validate(), "");
    EXPECT_EQ(back.mipLevel, l);
    EXPECT_EQ(back.width, b->bake.width);
    EXPECT_EQ(back.trianglePatch, b->bake.trianglePatch);
    ASSERT_EQ(back.cuts.size(), b->bake.cuts.size());
    for (size_t c = 0; c < back.cuts.size(); ++c) {
      EXPECT_EQ(back.cuts[c].kind, b->bake.cuts[c].kind);
      EXPECT_EQ(back.cuts[c].patchA, b->bake.cuts[c].patchA);
      EXPECT_EQ(back.cuts[c].patchB, b->bake.cuts[c].patchB);
      ASSERT_EQ(back.cuts[c].copies.size(), b->bake.cuts[c].copies.size());
      for (size_t k = 0; k < back.cuts[c].copies.size(); ++k) {
        EXPECT_EQ(back.cuts[c].copies[k].a, b->bake.cuts[c].copies[k].a);
        EXPECT_EQ(back.cuts[c].copies[k].b, b->bake.cuts[c].copies[k].b);
      }
      ASSERT_EQ(back.cuts[c].pads.size(), b->bake.cuts[c].pads.size());
      for (size_t k = 0; k < back.cuts[c].pads.size(); ++k) {
        const TexelPad &x = back.cuts[c].pads[k], &y = b->bake.cuts[c].pads[k];
        EXPECT_TRUE(x.padA == y.padA && x.inB == y.inB && x.padB == y.padB && x.inA == y.inA) << "cut " << c << " pad " << k;
      }
    }
    float maxUv = 0;
    for (size_t c = 0; c < back.cornerUvs.size(); ++c)
      maxUv = std::max(maxUv, glm::length(back.cornerUvs[c] - b->bake.cornerUvs[c]));
    EXPECT_LT(maxUv, 1e-3f);
  }
}

}  // namespace
}  // namespace rectatlas::bake

namespace rectatlas::bake {
namespace {

// The texture-space seam check (seam_check.h) on the stored 8-bit codes of real-atlas bakes: every
// x1 seam edge passes with 0 difference at MIP levels 0..l on the cube (l = 0, 1, 2: every node
// has three corners) and on spot at l = 0. Spot at l >= 1 has nodes of five corners (and nodes
// beside visible cuts) whose corner squares have no copy (atlas_bake.h): there the lookups are
// compared, with the check's own sampling, everywhere farther than one level-j texel from nodes.
// Quantized 8-bit codes of the two-channel signal as the seam check reads them.
StoredTexels stored8(const BakeAtlas& atlas, const std::vector<uint16_t>& codes) {
  StoredTexels stored{atlas.width, atlas.height, 2, {}};
  for (uint16_t c : codes) stored.codes.push_back(uint8_t(c));
  return stored;
}

StoredTexels bake8(const BakeAtlas& atlas) {
  const TexelSamples s = computeTexelSamples(atlas);
  return stored8(atlas, quantize(bakeSurfaceFunction(atlas, s, 2, signal), 255, &s));
}

TEST(AtlasBake, RealAtlasBakesPassTheSeamCheck) {
  for (const bool cube : {true, false})
   for (uint32_t l : {0u, 1u, 2u}) {
    const auto b = cube ? sixFaceCube(perUnit(3.0 * (1u << l), l))
                        : build(spot(), texels(1 << 16, l));
    const StoredTexels stored = bake8(b->bake);
    SeamCheckOptions options;
    options.mipLevel = l;
    const SeamCheckReport r = checkSeams(b->bake, stored, options);
    const KindCheck& x1 = r.kind(CutKind::kInvisibleX1);
    EXPECT_GT(x1.edges, 0u);
    if (cube || l == 0) {
      EXPECT_EQ(x1.all.max, 0.0) << (cube ? "cube" : "spot") << " l = " << l << ": " << r.firstFailure;
      EXPECT_TRUE(x1.passed) << r.firstFailure;
    } else {
      // Away from nodes (more than one level-j texel plus one from every node's UV on either
      // side) every x1 lookup agrees at every level 0..l up to sub-texel ties, sampled as the
      // check does.
      std::vector<glm::vec2> nodeUvs;
      for (uint32_t c = 0; c < b->bake.cornerUvs.size(); ++c)
        if (b->layout.patches.vertexIsNode[b->bake.triangles[c / 3][c % 3]]) nodeUvs.push_back(b->bake.cornerUvs[c]);
      const auto nearNode = [&](glm::dvec2 uv, double reach) {
        for (const glm::vec2& n : nodeUvs)
          if (std::abs(uv.x - n.x) <= reach && std::abs(uv.y - n.y) <= reach) return true;
        return false;
      };
      const std::vector<StoredTexels> chain = mipChain8(stored, l + 1);
      uint64_t compared = 0, differing = 0;
      double maxDifference = 0;
      for (const SeamEdge& e : r.edges) {
        if (e.kind != CutKind::kInvisibleX1) continue;
        const uint32_t n = std::max(1u, uint32_t(std::ceil(8.0 * std::max(e.texelsA, e.texelsB))));
        for (uint32_t i = 0; i < n; ++i) {
          const double t = (i + 0.5) / n;
          const glm::dvec2 a = glm::dvec2(e.uvA0) + t * (glm::dvec2(e.uvA1) - glm::dvec2(e.uvA0));
          const glm::dvec2 c = glm::dvec2(e.uvB0) + t * (glm::dvec2(e.uvB1) - glm::dvec2(e.uvB0));
          for (uint32_t j = 0; j <= l; ++j) {
            if (nearNode(a, double(1u << j) + 1) || nearNode(c, double(1u << j) + 1)) continue;
            ++compared;
            double d = 0;
            for (uint32_t ch = 0; ch < 2; ++ch)
              d = std::max(d, std::abs(sampleBilinearCode(chain[j], b->bake.width, b->bake.height, a, ch, 8) -
                                       sampleBilinearCode(chain[j], b->bake.width, b->bake.height, c, ch, 8)));
            differing += d > 0;
            maxDifference = std::max(maxDifference, d);
          }
        }
      }
      EXPECT_GT(compared, 1000u) << "spot l = " << l;
      // The only differences left are sub-texel ties between two inside vertices (atlas_bake.h):
      // one bilinear weight off by 1/256, i.e. a 256th of a neighbour difference (< 16 codes).
      EXPECT_LE(maxDifference, 1.0 / 16) << "spot l = " << l;
      EXPECT_LE(differing * 200, compared) << "spot l = " << l << ": " << differing << " of " << compared;
    }
    EXPECT_TRUE(r.unmatchedCuts.empty());
    // Must-fail: one copied texel's stored code changed.
    StoredTexels broken = stored;
    const Cut* cut = nullptr;
    for (const Cut& c : b->bake.cuts)
      if (c.kind == CutKind::kInvisibleX1) cut = &c;
    ASSERT_NE(cut, nullptr);
    uint8_t& code = broken.codes[size_t(cut->copies[cut->copies.size() / 2].b) * 2];
    code = uint8_t(code < 128 ? code + 20 : code - 20);
    if (cube || l == 0) {
      EXPECT_FALSE(checkSeams(b->bake, broken, options).kind(CutKind::kInvisibleX1).passed) << "must-fail";
    }
    // Must-fail (l >= 1, pads): the codes rounded without re-applying the pad relation
    // (enforcePadCodes) differ across the cut at some level.
    if (cube && l > 0) {
      const TexelSamples s = computeTexelSamples(b->bake);
      ASSERT_FALSE(s.pads.empty());
      const std::vector<uint16_t> raw = quantize(bakeSurfaceFunction(b->bake, s, 2, signal), 255, nullptr);
      const StoredTexels unenforced = stored8(b->bake, raw);
      EXPECT_FALSE(checkSeams(b->bake, unenforced, options).kind(CutKind::kInvisibleX1).passed)
          << "must-fail: pads without enforcePadCodes, l = " << l;
    }
  }
}

}  // namespace
}  // namespace rectatlas::bake

namespace rectatlas::bake {
namespace {

// Node relations (atlas_bake.h "Padding at nodes") on spot at l = 1, 2: every flat node whose arcs
// are all x1 cuts gets one; on the stored codes the x1 lookups near nodes agree across the cut as
// often as with plain copies (the relation is exact at every level 0..l), while the node's padding
// texels are nearer to the signal at their own patch's continued points than the copies are.
// Must-fail: the node values without enforceNodeCodes (quantized texel by texel) differ across
// the cuts near the nodes.
TEST(AtlasBake, SpotNodeRelationsAreExactAndNearerTheContinuedPoints) {
  for (uint32_t l : {1u, 2u}) {
    const auto b = build(spot(), texels(1 << 16, l));
    EXPECT_EQ(b->bake.nodes.size(), b->report.nodeRelations);
    ASSERT_GE(b->report.nodeRelations, 4u) << "l = " << l;
    const size_t unit = size_t(1) << (2 * (l - 1));
    for (const NodeRelation& node : b->bake.nodes) {
      EXPECT_EQ(node.texels.size(), node.slots * unit);
      EXPECT_EQ(node.fields, 3u) << "spot's related nodes are T-nodes: one pad field per cut";
    }
    const TexelSamples s = computeTexelSamples(b->bake);
    const Image image = bakeSurfaceFunction(b->bake, s, 2, signal);
    const StoredTexels with = stored8(b->bake, quantize(image, 255, &s));
    TexelSamples withoutNodes = s;
    withoutNodes.nodes.clear();
    const StoredTexels unenforced = stored8(b->bake, quantize(image, 255, &withoutNodes));
    BakeAtlas plain = b->bake;
    plain.nodes.clear();
    const TexelSamples ps = computeTexelSamples(plain);
    const StoredTexels copies = stored8(b->bake, quantize(bakeSurfaceFunction(plain, ps, 2, signal), 255, &ps));

    // Accuracy: node texels against the signal at their continued points (8-bit units), the end
    // units' pads (what lookups on the cut read) and the corner squares (forced block sums) apart.
    double errorWith[2] = {0, 0}, errorCopies[2] = {0, 0};
    size_t k = 0, count[2] = {0, 0};
    for (const NodeRelation& node : b->bake.nodes)
      for (size_t i = 0; i < node.texels.size(); ++i, ++k) {
        const NodeTexel& t = node.texels[i];
        const int corner = node.summed[i / unit];
        float f[2];
        signal(s.nodePosition[k], s.nodeNormal[k], f);
        for (uint32_t c = 0; c < 2; ++c) {
          const double target = std::clamp(double(f[c]), 0.0, 1.0) * 255;
          errorWith[corner] += std::abs(with.codes[size_t(t.texel) * 2 + c] - target);
          errorCopies[corner] += std::abs(copies.codes[size_t(t.texel) * 2 + c] - target);
          ++count[corner];
        }
      }
    for (int c = 0; c < 2; ++c) errorWith[c] /= double(count[c]), errorCopies[c] /= double(count[c]);
    std::printf("spot l = %u: %u node relations; mean error at the continued points: end-unit pads %.2f codes "
                "(copies %.2f), corner squares %.2f (copies %.2f)\n",
                l, b->report.nodeRelations, errorWith[0], errorCopies[0], errorWith[1], errorCopies[1]);
    EXPECT_LT(errorWith[0], 0.95 * errorCopies[0]) << "l = " << l;  // measured 0.87 (l = 1), 0.92 (l = 2)

    // Continuity near nodes, sampled as the seam check does (within 2^j + 1 texels of a node).
    SeamCheckOptions options;
    options.mipLevel = l;
    const SeamCheckReport r = checkSeams(b->bake, with, options);
    std::vector<glm::vec2> nodeUvs;
    for (uint32_t c = 0; c < b->bake.cornerUvs.size(); ++c)
      if (b->layout.patches.vertexIsNode[b->bake.triangles[c / 3][c % 3]]) nodeUvs.push_back(b->bake.cornerUvs[c]);
    const auto nearNode = [&](glm::dvec2 uv, double reach) {
      for (const glm::vec2& n : nodeUvs)
        if (std::abs(uv.x - n.x) <= reach && std::abs(uv.y - n.y) <= reach) return true;
      return false;
    };
    const auto differing = [&](const StoredTexels& stored) {
      const std::vector<StoredTexels> chain = mipChain8(stored, l + 1);
      uint64_t n = 0;
      for (const SeamEdge& e : r.edges) {
        if (e.kind != CutKind::kInvisibleX1) continue;
        const uint32_t samples = std::max(1u, uint32_t(std::ceil(8.0 * std::max(e.texelsA, e.texelsB))));
        for (uint32_t i = 0; i < samples; ++i) {
          const double t = (i + 0.5) / samples;
          const glm::dvec2 a = glm::dvec2(e.uvA0) + t * (glm::dvec2(e.uvA1) - glm::dvec2(e.uvA0));
          const glm::dvec2 c = glm::dvec2(e.uvB0) + t * (glm::dvec2(e.uvB1) - glm::dvec2(e.uvB0));
          for (uint32_t j = 0; j <= l; ++j) {
            if (!nearNode(a, double(1u << j) + 1) && !nearNode(c, double(1u << j) + 1)) continue;
            double d = 0;
            for (uint32_t ch = 0; ch < 2; ++ch)
              d = std::max(d, std::abs(sampleBilinearCode(chain[j], b->bake.width, b->bake.height, a, ch, 8) -
                                       sampleBilinearCode(chain[j], b->bake.width, b->bake.height, c, ch, 8)));
            n += d > 1.0 / 16;
          }
        }
      }
      return n;
    };
    const uint64_t dWith = differing(with), dCopies = differing(copies), dUnenforced = differing(unenforced);
    std::printf("spot l = %u: near-node x1 lookups differing: %llu with node relations, %llu copies, %llu unenforced\n",
                l, (unsigned long long)dWith, (unsigned long long)dCopies, (unsigned long long)dUnenforced);
    EXPECT_LE(dWith, dCopies) << "l = " << l;
    EXPECT_GT(dUnenforced, dWith) << "must-fail: node values without enforceNodeCodes, l = " << l;
  }
}

// The seam check as verify runs it at l >= 1 (corner footprints excluded) gates the cut ends at a
// node with a NodeRelation: with the relations every level is exact there; node values stored
// without enforceNodeCodes, or one node texel a code off, must fail; without relations (plain
// copies) the ends are excluded again.
TEST(AtlasBake, SpotNodeRelationsAreGatedByTheSeamCheck) {
  const auto b = build(spot(), texels(1 << 16, 2));
  ASSERT_GE(b->bake.nodes.size(), 4u);
  const TexelSamples s = computeTexelSamples(b->bake);
  const Image image = bakeSurfaceFunction(b->bake, s, 2, signal);
  SeamCheckOptions options;
  options.mipLevel = 2;
  options.excludeCorners = true;
  const StoredTexels with = stored8(b->bake, quantize(image, 255, &s));
  const SeamCheckReport ok = checkSeams(b->bake, with, options);
  EXPECT_TRUE(ok.passed) << ok.firstFailure;
  // spot's related nodes are T-nodes of three x1 cuts: 3 cut ends on each of two sides.
  EXPECT_EQ(ok.relatedCutEnds, 6u * b->bake.nodes.size());
  SeamCheckOptions ungated = options;
  ungated.gateRelatedNodes = false;
  const SeamCheckReport excluded = checkSeams(b->bake, with, ungated);
  EXPECT_TRUE(excluded.passed) << excluded.firstFailure;
  EXPECT_EQ(excluded.relatedCutEnds, 0u);
  // The gated samples are the ones no longer in the corner footprints.
  const KindCheck &g = ok.kind(CutKind::kInvisibleX1), &x = excluded.kind(CutKind::kInvisibleX1);
  EXPECT_GT(g.all.samples, x.all.samples);
  EXPECT_EQ(g.all.samples + g.corners.samples, x.all.samples + x.corners.samples);

  // Must-fail 1: node values stored without enforceNodeCodes.
  TexelSamples withoutNodes = s;
  withoutNodes.nodes.clear();
  const SeamCheckReport unenforced = checkSeams(b->bake, stored8(b->bake, quantize(image, 255, &withoutNodes)), options);
  EXPECT_FALSE(unenforced.passed);
  EXPECT_NE(unenforced.firstFailure.find("invisible x1 cut"), std::string::npos) << unenforced.firstFailure;
  // Must-fail 2: one end-unit pad of the first node a code off (channel 0, away from 255).
  {
    StoredTexels broken = with;
    const NodeRelation& node = b->bake.nodes[0];
    size_t k = 0;
    while (k < node.texels.size() && node.summed[k / (node.texels.size() / node.slots)]) ++k;
    ASSERT_LT(k, node.texels.size());
    uint8_t& code = broken.codes[size_t(node.texels[k].texel) * 2];
    code = code < 255 ? uint8_t(code + 1) : uint8_t(code - 1);
    const SeamCheckReport r = checkSeams(b->bake, broken, options);
    EXPECT_FALSE(r.passed);
    EXPECT_TRUE(checkSeams(b->bake, broken, ungated).passed);
  }
  // Plain copies (no relations): no related ends, the footprints are excluded and pass.
  BakeAtlas plain = b->bake;
  plain.nodes.clear();
  const TexelSamples ps = computeTexelSamples(plain);
  const SeamCheckReport copies =
      checkSeams(plain, stored8(b->bake, quantize(bakeSurfaceFunction(plain, ps, 2, signal), 255, &ps)), options);
  EXPECT_TRUE(copies.passed) << copies.firstFailure;
  EXPECT_EQ(copies.relatedCutEnds, 0u);
}

// A node relation survives atlas.json (texel_grid.h NodeRelation; atlas_json.h "nodes").
TEST(AtlasBake, NodeRelationsRoundTripThroughAtlasJson) {
  const auto b = build(spot(), texels(1 << 16, 2));
  ASSERT_FALSE(b->bake.nodes.empty());
  const AtlasDescription d = describeAtlas(b->bake);
  const AtlasFile back = parseAtlasJson(nlohmann::json::parse(atlasJsonText(d, "mesh.obj")), "test.json");
  ASSERT_EQ(back.description.nodes.size(), b->bake.nodes.size());
  for (size_t k = 0; k < b->bake.nodes.size(); ++k) {
    const NodeRelation &x = back.description.nodes[k], &y = b->bake.nodes[k];
    EXPECT_EQ(x.slots, y.slots);
    EXPECT_EQ(x.fields, y.fields);
    EXPECT_EQ(x.coefficients, y.coefficients);
    EXPECT_EQ(x.summed, y.summed);
    ASSERT_EQ(x.texels.size(), y.texels.size());
    for (size_t t = 0; t < x.texels.size(); ++t)
      EXPECT_TRUE(x.texels[t].texel == y.texels[t].texel && x.texels[t].base == y.texels[t].base &&
                  x.texels[t].from == y.texels[t].from);
  }
  // Must-fail: a coefficient outside -4..4 is rejected, naming the node.
  nlohmann::json j = nlohmann::json::parse(atlasJsonText(d, "mesh.obj"));
  j["nodes"][0]["coefficients"][0] = 7;
  try {
    parseAtlasJson(j, "bad.json");
    ADD_FAILURE() << "accepted a coefficient 7";
  } catch (const core::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("node 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rectatlas::bake

namespace rectatlas::bake {
namespace {

// enforcePadCodes (bake_image.h) on one unit of 4 pads at l = 2 whose level-1 layer cannot reach
// its offset: the stored codes keep the relation (padA - inB = padB - inA = D, the unit's D summing
// to a multiple of 4) and the level-0 layer stays near its own offset. Layer 0 (pads 0, 1): inA 242,
// inB 226, offset 5; layer 1 (pads 2, 3): inA 249, inB 199, offset 13, but padB = 249 + D <= 255
// caps D at 6. The excess of the capped leaves (mean offset 9 against 5.5 within the bounds) is
// shared so that the level-0 and the level-1 errors are equal: root 5.5 + 3.5 x 2 / 6 = 6.67 -> 7,
// D = {8, 8, 6, 6}. Without the clamping of the leaves' targets the root took the whole mean 9 and
// the level-0 layer 12 (7 codes off: qf_demosthenes_6k's cut 56, band p99 0.0129 against 0.0062).
// A unit whose offsets are all within bounds keeps them: D = {5, 5, 5, 5}.
TEST(AtlasBake, PadCodesShareWhatACappedLayerCannotTake) {
  for (const bool capped : {true, false}) {
    TexelSamples s;
    s.width = 16, s.height = 1, s.padUnit = 4;
    Image image(16, 1, 1);
    const double inA[4] = {242, 242, capped ? 249.0 : 242.0, capped ? 249.0 : 242.0};
    const double inB[4] = {226, 226, capped ? 199.0 : 226.0, capped ? 199.0 : 226.0};
    const double offset[4] = {5, 5, capped ? 13.0 : 5.0, capped ? 13.0 : 5.0};
    std::vector<uint16_t> codes(16);
    for (uint32_t i = 0; i < 4; ++i) {
      const TexelPad pad{4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3};
      s.pads.push_back(pad);
      image.texel(pad.padA)[0] = float((inB[i] + offset[i]) / 255.0);
      image.texel(pad.inB)[0] = float(inB[i] / 255.0);
      image.texel(pad.padB)[0] = float((inA[i] + offset[i]) / 255.0);  // 262 / 255 > 1 when capped
      image.texel(pad.inA)[0] = float(inA[i] / 255.0);
      for (const uint32_t t : {pad.padA, pad.inB, pad.padB, pad.inA})
        codes[t] = uint16_t(std::clamp<long>(std::lround(image.texel(t)[0] * 255.0), 0, 255));
    }
    enforcePadCodes(s, image, 255, codes);
    int64_t sum = 0;
    std::array<int64_t, 4> d{};
    for (uint32_t i = 0; i < 4; ++i) {
      const TexelPad& pad = s.pads[i];
      d[i] = int64_t(codes[pad.padA]) - int64_t(codes[pad.inB]);
      EXPECT_EQ(d[i], int64_t(codes[pad.padB]) - int64_t(codes[pad.inA])) << "pad " << i;
      EXPECT_LE(codes[pad.padA], 255);
      EXPECT_LE(codes[pad.padB], 255);
      sum += d[i];
    }
    EXPECT_EQ(sum % 4, 0);
    const std::array<int64_t, 4> want = capped ? std::array<int64_t, 4>{8, 8, 6, 6} : std::array<int64_t, 4>{5, 5, 5, 5};
    EXPECT_EQ(d, want) << (capped ? "capped" : "within bounds");
  }
}

}  // namespace
}  // namespace rectatlas::bake
