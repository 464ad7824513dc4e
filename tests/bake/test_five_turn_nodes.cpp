// The relation at nodes of five quarter turns (five_turn_nodes.h; paper §4.3, §5) on a real
// atlas: spot_quadrangulated at MIP levels 1 and 2 (15 and 16 such nodes: one patch corner and two
// straight sides). A smooth function baked by bakeSurfaceFunction, float bilinear lookups of the
// box-filtered chain (levels 0..l) on the node's cuts within two level-j texels of the node.
// Known answers (measured): the least-squares fit keeps 0.393 of the S1/S2 jump of the bake without
// it (0.0082 / 0.0208 at l = 1, 0.0164 / 0.0417 at l = 2) and half of that on C/S1 and C/S2 (0.029
// / 0.055 without: X dilated); the fit is the optimum of its objective, recomputed here (every
// single +-0.005 move of a free value raises it); on the codes, X re-fitted by enforceFiveTurnCodes
// lowers that objective below X's own rounding. Must-fail: without the relation the jumps exceed
// 1e-2, and enforceFiveTurnCodes changes nothing on a bake without it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/five_turn_nodes.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::bake {
namespace {

float smooth(const glm::vec3& p) { return 0.5f + 0.3f * std::sin(40.0f * p.x + 25.0f * p.y) + 0.15f * std::cos(30.0f * p.z); }

// The level-j float image (2 x 2 box means of level j - 1; one channel).
std::vector<Image> chain(const Image& base, uint32_t levels) {
  std::vector<Image> out{base};
  for (uint32_t j = 1; j < levels; ++j) {
    const Image& f = out.back();
    Image c(f.width / 2, f.height / 2, 1);
    for (uint32_t y = 0; y < c.height; ++y)
      for (uint32_t x = 0; x < c.width; ++x)
        c.texel(y * c.width + x)[0] = 0.25f * (f.texel(2 * y * f.width + 2 * x)[0] + f.texel(2 * y * f.width + 2 * x + 1)[0] +
                                               f.texel((2 * y + 1) * f.width + 2 * x)[0] +
                                               f.texel((2 * y + 1) * f.width + 2 * x + 1)[0]);
    out.push_back(std::move(c));
  }
  return out;
}

// Bilinear lookup of level j at level-0 texel-centre coordinates q.
double lookup(const Image& im, uint32_t j, glm::dvec2 q) {
  const double s = std::ldexp(1.0, -int(j));
  const double x = (q.x + 0.5) * s - 0.5, y = (q.y + 0.5) * s - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
  const auto at = [&](double i, double k) {
    const int ii = std::clamp(int(i), 0, int(im.width) - 1), kk = std::clamp(int(k), 0, int(im.height) - 1);
    return double(im.texel(uint32_t(kk) * im.width + uint32_t(ii))[0]);
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// The largest difference between the two sides' lookups on each node's S1/S2 seam edge, at
// distances 0, 1/4 and 1/2 level-j texel from the node, levels 0..l.
// Which cuts of the node: S1/S2's, the other two (C/S1, C/S2), all three.
enum class Cuts { kS1S2, kCorner, kAll };
template <typename Lookup>
double worstJumpOf(const BakeAtlas& atlas, const std::vector<SeamEdge>& edges, const FiveTurnReport& report, Lookup lookupAt,
                   Cuts cuts = Cuts::kS1S2) {
  double worst = 0;
  for (const FiveTurnNode& node : report.nodes)
    for (const SeamEdge& e : edges) {
      if (e.v0 != node.vertex && e.v1 != node.vertex) continue;
      if ((cuts == Cuts::kS1S2 && e.cut != node.cut) || (cuts == Cuts::kCorner && e.cut == node.cut)) continue;
      const bool first = e.v0 == node.vertex;
      const glm::dvec2 a0(first ? e.uvA0 : e.uvA1), a1(first ? e.uvA1 : e.uvA0);
      const glm::dvec2 b0(first ? e.uvB0 : e.uvB1), b1(first ? e.uvB1 : e.uvB0);
      for (uint32_t j = 0; j <= atlas.mipLevel; ++j)
        for (const double r : {0.0, 0.25, 0.5}) {
          const double t = r * std::ldexp(1.0, int(j)) / double(e.texelsA);
          if (t > 1) continue;
          const double la = lookupAt(j, a0 + t * (a1 - a0)), lb = lookupAt(j, b0 + t * (b1 - b0));
          worst = std::max(worst, std::abs(la - lb));
        }
    }
  return worst;
}

double worstJump(const BakeAtlas& atlas, const std::vector<SeamEdge>& edges, const FiveTurnReport& report, const Image& image,
                 Cuts cuts = Cuts::kS1S2) {
  const std::vector<Image> levels = chain(image, atlas.mipLevel + 1);
  return worstJumpOf(atlas, edges, report, [&](uint32_t j, glm::dvec2 q) { return lookup(levels[j], j, q); }, cuts);
}

// The same on the stored 8-bit codes (quantize with the relations, the seam check's box chain), in codes.
double worstCodeJump(const BakeAtlas& atlas, const TexelSamples& s, const std::vector<SeamEdge>& edges,
                     const FiveTurnReport& report, const Image& image, Cuts cuts = Cuts::kS1S2) {
  StoredTexels stored{atlas.width, atlas.height, 1, {}};
  for (const uint16_t c : quantize(image, 255, &s)) stored.codes.push_back(uint8_t(std::min<uint16_t>(c, 255)));
  const std::vector<StoredTexels> levels = mipChain8(stored, atlas.mipLevel + 1);
  return worstJumpOf(atlas, edges, report, [&](uint32_t j, glm::dvec2 q) {
    return sampleBilinearCode(levels[j], atlas.width, atlas.height, q, 0, 8);
  }, cuts);
}

// The fit's objective (five_turn_nodes.h), computed here on the float chain: over every seam edge
// at each node, levels 0 .. l, points every quarter level-j texel up to two (within the edge),
// w (A - B)^2 + bias_A^2 + bias_B^2 with bias = lookup(image) - lookup(image with the two end
// units' pads back at before's offsets).
double objective(const BakeAtlas& atlas, const TexelSamples& s, const std::vector<SeamEdge>& edges, const Image& before,
                 const Image& image) {
  Image reset = image;
  for (const FiveTurnRelation& rel : s.fiveTurn)
    for (const std::vector<TexelPad>* unit : {&rel.pads1, &rel.pads2})
      for (const TexelPad& p : *unit) {
        const double t = double(before.texel(p.padA)[0]) - double(before.texel(p.inB)[0]);
        reset.texel(p.padA)[0] = float(double(image.texel(p.inB)[0]) + t);
        reset.texel(p.padB)[0] = float(double(image.texel(p.inA)[0]) + t);
      }
  const std::vector<Image> im = chain(image, atlas.mipLevel + 1), re = chain(reset, atlas.mipLevel + 1);
  double sum = 0;
  for (const FiveTurnRelation& rel : s.fiveTurn)
    for (const SeamEdge& e : edges) {
      if (e.v0 != rel.vertex && e.v1 != rel.vertex) continue;
      const bool first = e.v0 == rel.vertex;
      const glm::dvec2 a0(first ? e.uvA0 : e.uvA1), a1(first ? e.uvA1 : e.uvA0);
      const glm::dvec2 b0(first ? e.uvB0 : e.uvB1), b1(first ? e.uvB1 : e.uvB0);
      for (uint32_t j = 0; j <= atlas.mipLevel; ++j)
        for (int step = 0; step <= 8; ++step) {
          const double t = double(step) * std::ldexp(1.0, int(j)) / 4.0 / double(e.texelsA);
          if (t > 1) break;
          const glm::dvec2 pa = a0 + t * (a1 - a0), pb = b0 + t * (b1 - b0);
          const double A = lookup(im[j], j, pa), B = lookup(im[j], j, pb);
          const double bA = A - lookup(re[j], j, pa), bB = B - lookup(re[j], j, pb);
          sum += kFiveTurnJumpWeight * (A - B) * (A - B) + bA * bA + bB * bB;
        }
    }
  return sum;
}

TEST(FiveTurnNodes, LookupsAgreeAtTheNodeOnSpotQuadrangulated) {
  const core::PolygonSoup soup = core::readMesh(std::string(RA_SOURCE_DIR) + "/scenes/spot_quadrangulated.obj");
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh, {});
  ASSERT_EQ(layout.validate(), "");
  for (const uint32_t l : {1u, 2u}) {
    SCOPED_TRACE("mip level " + std::to_string(l));
    core::AtlasOptions options;
    options.targets.texels = 1 << 18;
    options.targets.mipLevel = l;
    const core::AtlasResult result = core::computeAtlas(layout, options);
    ASSERT_EQ(result.validate(), "");
    AtlasBakeReport bakeReport;
    const BakeAtlas atlas = bakeAtlasOf(layout, result, &bakeReport);
    const TexelSamples s = computeTexelSamples(atlas);
    // The nodes are the layout's (bakeAtlasOf lists them), every one found at its vertex.
    EXPECT_TRUE(atlas.fiveTurnListed);
    EXPECT_EQ(bakeReport.fiveTurnNodes, atlas.fiveTurnSites.size());
    EXPECT_EQ(s.fiveTurn.size(), atlas.fiveTurnSites.size());
    EXPECT_EQ(s.fiveTurnUnlisted, 0u);
    // atlas.json keeps the list (and its reader the flag).
    const AtlasFile file = parseAtlasJson(nlohmann::json::parse(atlasJsonText(describeAtlas(atlas), "mesh.obj")), "round trip");
    EXPECT_TRUE(file.description.fiveTurnListed);
    ASSERT_EQ(file.description.fiveTurnSites.size(), atlas.fiveTurnSites.size());
    for (size_t k = 0; k < atlas.fiveTurnSites.size(); ++k) {
      EXPECT_EQ(file.description.fiveTurnSites[k].corner, atlas.fiveTurnSites[k].corner);
      EXPECT_EQ(file.description.fiveTurnSites[k].cuts, atlas.fiveTurnSites[k].cuts);
    }
    {
      // An atlas that lists none (older atlas.json): the texel shape alone finds the same nodes,
      // counted as unlisted.
      BakeAtlas old = atlas;
      old.fiveTurnSites.clear(), old.fiveTurnListed = false;
      const TexelSamples os = computeTexelSamples(old);
      EXPECT_EQ(os.fiveTurn.size(), s.fiveTurn.size());
      EXPECT_EQ(os.fiveTurnUnlisted, s.fiveTurn.size());
      // Must-fail: a site whose corner is one of its straight sides is skipped, not fitted.
      BakeAtlas wrong = atlas;
      FiveTurnSite& site = wrong.fiveTurnSites[0];
      const Cut& c0 = wrong.cuts[site.cuts[0]];
      site.corner = c0.patchA == site.corner ? c0.patchB : c0.patchA;
      const TexelSamples ws = computeTexelSamples(wrong);
      EXPECT_EQ(ws.fiveTurn.size(), s.fiveTurn.size() - 1);
      EXPECT_EQ(ws.fiveTurnSkipped, 1u);
    }
    const SurfaceFn fn = [](const glm::vec3& p, const glm::vec3&, float* out) { out[0] = smooth(p); };
    // Without the relation: bakeSurfaceFunction's steps up to finishTexels.
    Image before(s.width, s.height, 1);
    for (const uint32_t t : s.bakeList) fn(s.position[t], s.normal[t], before.texel(t));
    std::vector<float> padValues(s.padTriangle.size(), 0.0f), nodeValues(s.nodeTriangle.size(), 0.0f);
    for (size_t k = 0; k < s.padTriangle.size(); ++k)
      if (s.padTriangle[k] != kNoTriangle) fn(s.padPosition[k], s.padNormal[k], &padValues[k]);
    for (size_t k = 0; k < s.nodeTriangle.size(); ++k)
      if (s.nodeTriangle[k] != kNoTriangle) fn(s.nodePosition[k], s.nodeNormal[k], &nodeValues[k]);
    finishTexels(atlas, s, before, &padValues, &nodeValues);
    Image applied = before;
    const FiveTurnReport report = applyFiveTurnNodes(atlas, s, applied);
    ASSERT_GE(report.nodes.size(), 3u);
    EXPECT_EQ(report.skipped, 0u);
    for (const FiveTurnNode& node : report.nodes) EXPECT_GE(node.cut, 0);
    // bakeSurfaceFunction applies it: the same image.
    const Image baked = bakeSurfaceFunction(atlas, s, 1, fn);
    EXPECT_EQ(baked.pixels, applied.pixels);
    const std::vector<SeamEdge> edges = findSeamEdges(atlas);
    const double after = worstJump(atlas, edges, report, applied), without = worstJump(atlas, edges, report, before);
    const double cornerAfter = worstJump(atlas, edges, report, applied, Cuts::kCorner);
    const double cornerWithout = worstJump(atlas, edges, report, before, Cuts::kCorner);
    std::printf("l = %u: %zu five-turn nodes, largest jump on S1/S2 %.4g with the fit, %.4g without; on C/S1, C/S2 %.4g, %.4g\n", l,
                report.nodes.size(), after, without, cornerAfter, cornerWithout);
    // Known answer (measured; spot's nodes): the fit keeps 0.393 of the S1/S2 jump at both levels
    // (each jump trades against the bias on the two cuts beside C); at V, where the three cuts meet,
    // C's side sits between S1's and S2's: half of it on C/S1 and C/S2.
    EXPECT_NEAR(after / without, 0.393, 0.005);
    EXPECT_NEAR(cornerAfter / after, 0.5, 0.01);
    EXPECT_GT(without, 1e-2);  // must-fail: without the relation
    EXPECT_GT(cornerWithout, 1e-2);
    // The fit is the least-squares optimum of its objective (computed here independently): moving
    // any single free value by +-0.005 does not lower it (up to the ridges' 1e-6), and the
    // bake without the relation costs more.
    const double best = objective(atlas, s, edges, before, applied);
    double lowest = 1e300;
    uint32_t raised = 0, tried = 0;
    for (const FiveTurnRelation& rel : s.fiveTurn)
      for (size_t q = 0; q < rel.corner.size(); ++q)
        for (int which = 0; which < 3; ++which)
          for (const float step : {-0.005f, 0.005f}) {
            Image moved = applied;
            if (which == 2) {
              moved.texel(rel.corner[q])[0] += step;
            } else {
              const TexelPad& p = which == 0 ? rel.pads1[q] : rel.pads2[q];
              moved.texel(p.padA)[0] += step, moved.texel(p.padB)[0] += step;
            }
            const double o = objective(atlas, s, edges, before, moved);
            lowest = std::min(lowest, o - best);
            raised += o > best, ++tried;
          }
    const double none = objective(atlas, s, edges, before, before);
    std::printf("l = %u: objective %.6g with the fit, %.6g without; of %u single moves %u raise it, the lowest change %.3g\n", l,
                best, none, tried, raised, lowest);
    EXPECT_GE(lowest, -1e-6);
    EXPECT_GE(raised, tried * 9 / 10);
    EXPECT_GT(none, 2 * best);
    // Codes: enforceFiveTurnCodes re-fits X on the stored codes.
    const double codesAfter = worstCodeJump(atlas, s, edges, report, applied), codesWithout = worstCodeJump(atlas, s, edges, report, before);
    TexelSamples floatsOnly = s;
    floatsOnly.fiveTurn.clear();
    const double codesCorner = worstCodeJump(atlas, s, edges, report, applied, Cuts::kCorner);
    const double codesCornerFloatsOnly = worstCodeJump(atlas, floatsOnly, edges, report, applied, Cuts::kCorner);
    // The objective on the stored values (code / 255): lower with X re-fitted on the codes than with
    // X's own rounding (quantize without the node list), at every level tried.
    const auto asImage = [&](const std::vector<uint16_t>& codes) {
      Image im(s.width, s.height, 1);
      for (size_t k = 0; k < codes.size(); ++k) im.pixels[k] = float(codes[k]) / 255.0f;
      return im;
    };
    std::vector<uint16_t> codes = quantize(applied, 255, &floatsOnly);
    const double storedRounded = objective(atlas, s, edges, before, asImage(codes));
    const uint32_t changed = enforceFiveTurnCodes(s, applied, 255, codes);
    EXPECT_EQ(codes, quantize(applied, 255, &s));  // quantize applies it
    const double storedFitted = objective(atlas, s, edges, before, asImage(codes));
    std::printf("l = %u: enforceFiveTurnCodes changed %u codes of %zu corner-square texels; objective on the codes %.6g, "
                "%.6g with X rounded alone\n", l, changed, report.nodes.size() * s.padUnit, storedFitted, storedRounded);
    EXPECT_GT(changed, 0u);
    EXPECT_LT(storedFitted, storedRounded);
    // Must-fail: enforceFiveTurnCodes leaves a bake without the relation alone (the float X is not the fit).
    std::vector<uint16_t> plain = quantize(before, 255, &floatsOnly);
    EXPECT_EQ(enforceFiveTurnCodes(s, before, 255, plain), 0u);
    std::printf("l = %u: on 8-bit codes S1/S2 %.3f codes with the fit, %.3f without; C/S1, C/S2 %.3f, %.3f without "
                "enforceFiveTurnCodes\n", l, codesAfter, codesWithout, codesCorner, codesCornerFloatsOnly);
    EXPECT_GT(codesWithout, 4.0);
  }
}

}  // namespace
}  // namespace rectatlas::bake
