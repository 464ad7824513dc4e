// The texture-space seam check (DESIGN.md "Verification of seam invisibility" item 1; paper §4.3,
// Fig. 13): seam edges of the atlas, their cut kinds, and the two-sided bilinear lookups of the
// stored 8-bit texels along them at MIP levels 0..l. seam_check.h states every assumption.
#include "rectatlas/bake/seam_check.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <utility>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::bake {

std::vector<StoredTexels> mipChain8(const StoredTexels& level0, uint32_t levels) {
  RA_CHECK(level0.width > 0 && level0.height > 0 && level0.channels > 0);
  RA_CHECK_EQ(level0.codes.size(), size_t(level0.width) * level0.height * level0.channels);
  std::vector<StoredTexels> chain{level0};
  while (chain.size() < std::max(1u, levels)) {
    const StoredTexels& src = chain.back();
    if (src.width == 1 && src.height == 1) break;
    StoredTexels dst;
    dst.width = std::max(1u, src.width / 2);
    dst.height = std::max(1u, src.height / 2);
    dst.channels = src.channels;
    dst.codes.resize(size_t(dst.width) * dst.height * dst.channels);
    for (uint32_t y = 0; y < dst.height; ++y)
      for (uint32_t x = 0; x < dst.width; ++x) {
        const uint32_t xa = std::min(2 * x, src.width - 1), xb = std::min(2 * x + 1, src.width - 1);
        const uint32_t ya = std::min(2 * y, src.height - 1), yb = std::min(2 * y + 1, src.height - 1);
        for (uint32_t c = 0; c < dst.channels; ++c) {
          const uint32_t sum = uint32_t(src.at(xa, ya, c)) + src.at(xb, ya, c) + src.at(xa, yb, c) + src.at(xb, yb, c);
          dst.codes[(size_t(y) * dst.width + x) * dst.channels + c] = uint8_t((sum + 2) / 4);
        }
      }
    chain.push_back(std::move(dst));
  }
  return chain;
}

namespace {

// Texel index and fraction of one coordinate: x = (uv + 0.5) * size_k / size_0 - 0.5.
void lookupAxis(double uv, uint32_t size0, uint32_t sizeK, uint32_t bits, int64_t* i, double* a) {
  const double x = (uv + 0.5) * (double(sizeK) / double(size0)) - 0.5;
  double f = std::floor(x);
  double frac = x - f;
  if (bits > 0) {
    const double scale = std::ldexp(1.0, int(bits));
    frac = std::nearbyint(frac * scale) / scale;  // ties to even (default rounding mode)
    if (frac >= 1.0) f += 1.0, frac = 0.0;
  }
  *i = int64_t(f);
  *a = frac;
}

uint32_t clampIndex(int64_t i, uint32_t size) { return uint32_t(std::clamp<int64_t>(i, 0, int64_t(size) - 1)); }

}  // namespace

double sampleBilinearCode(const StoredTexels& level, uint32_t w0, uint32_t h0, glm::dvec2 uv, uint32_t channel,
                          uint32_t subTexelBits) {
  int64_t i = 0, j = 0;
  double a = 0, b = 0;
  lookupAxis(uv.x, w0, level.width, subTexelBits, &i, &a);
  lookupAxis(uv.y, h0, level.height, subTexelBits, &j, &b);
  const uint32_t i0 = clampIndex(i, level.width), i1 = clampIndex(i + 1, level.width);
  const uint32_t j0 = clampIndex(j, level.height), j1 = clampIndex(j + 1, level.height);
  const double c00 = level.at(i0, j0, channel), c10 = level.at(i1, j0, channel);
  const double c01 = level.at(i0, j1, channel), c11 = level.at(i1, j1, channel);
  return (1.0 - a) * (1.0 - b) * c00 + a * (1.0 - b) * c10 + (1.0 - a) * b * c01 + a * b * c11;
}

namespace {

struct EdgeSide {
  uint32_t lo = 0, hi = 0;     // welded vertex ids, lo < hi
  uint32_t triangle = 0;
  uint32_t cornerLo = 0, cornerHi = 0;  // corner indices 3 t + k
  bool operator<(const EdgeSide& o) const {
    return std::tie(lo, hi, triangle) < std::tie(o.lo, o.hi, o.triangle);
  }
};

// The texels around a point of a seam edge whose side runs along `axis` (0: u, 1: v): the two
// texel columns (rows) that bracket it along the edge (one when it sits on a texel centre), each
// with the nearest texel across, or both where it is within kTie of a tie (points of a cut at
// MIP level l >= 1 sit half-way between level-0 texels).
struct Bracket {
  std::vector<uint32_t> texels[2];  // [0]: the lower position along the edge, [1]: the upper
};

Bracket bracketTexels(const BakeAtlas& atlas, glm::vec2 uv, int axis) {
  constexpr float kTie = 1e-3f;
  const uint32_t size[2] = {atlas.width, atlas.height};
  const int other = 1 - axis;
  std::vector<uint32_t> across;
  const float f = std::floor(uv[other]);
  if (std::abs(uv[other] - f - 0.5f) <= kTie)
    across = {clampIndex(int64_t(f), size[other]), clampIndex(int64_t(f) + 1, size[other])};
  else
    across = {clampIndex(std::llround(uv[other]), size[other])};
  const float lo = std::floor(uv[axis] + kTie), hi = std::ceil(uv[axis] - kTie);
  const uint32_t along[2] = {clampIndex(int64_t(std::min(lo, hi)), size[axis]),
                             clampIndex(int64_t(std::max(lo, hi)), size[axis])};
  Bracket b;
  for (int k = 0; k < 2; ++k)
    for (uint32_t x : across)
      b.texels[k].push_back(axis == 0 ? atlas.texelIndex(along[k], x) : atlas.texelIndex(x, along[k]));
  return b;
}

// Per vertex, the first vertex of its position (welded by exact equality).
std::vector<uint32_t> weldedVertices(const BakeAtlas& atlas) {
  std::map<std::array<float, 3>, uint32_t> firstOf;
  std::vector<uint32_t> weld(atlas.positions.size());
  for (uint32_t v = 0; v < atlas.positions.size(); ++v) {
    const glm::vec3 p = atlas.positions[v];
    weld[v] = firstOf.emplace(std::array<float, 3>{p.x, p.y, p.z}, v).first->second;
  }
  return weld;
}

// A cut's relation texels (copies on both sides, midpoints and their neighbours), sorted.
std::vector<uint32_t> relationTexels(const Cut& cut) {
  std::vector<uint32_t> texels;
  for (const TexelCopy& copy : cut.copies) texels.insert(texels.end(), {copy.a, copy.b});
  for (const TexelMidpoint& m : cut.midpoints) texels.insert(texels.end(), {m.texel, m.a, m.b});
  std::sort(texels.begin(), texels.end());
  return texels;
}

// Every triangle side by welded edge (lo, hi, triangle), sorted.
std::vector<EdgeSide> sortedSides(const BakeAtlas& atlas) {
  const std::vector<uint32_t> weld = weldedVertices(atlas);
  std::vector<EdgeSide> sides;
  sides.reserve(3 * size_t(atlas.triangleCount()));
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t ca = 3 * t + k, cb = 3 * t + (k + 1) % 3;
      const uint32_t a = weld[atlas.triangles[t][k]], b = weld[atlas.triangles[t][(k + 1) % 3]];
      if (a == b) continue;
      sides.push_back(a < b ? EdgeSide{a, b, t, ca, cb} : EdgeSide{b, a, t, cb, ca});
    }
  std::sort(sides.begin(), sides.end());
  return sides;
}

constexpr float kSameUv = 1e-4f;  // texels

bool sameUvs(const BakeAtlas& atlas, const EdgeSide& a, const EdgeSide& b) {
  return std::max(glm::length(atlas.cornerUvs[a.cornerLo] - atlas.cornerUvs[b.cornerLo]),
                  glm::length(atlas.cornerUvs[a.cornerHi] - atlas.cornerUvs[b.cornerHi])) <= kSameUv;
}

}  // namespace

std::vector<uint32_t> uvCharts(const BakeAtlas& atlas) {
  const std::vector<EdgeSide> sides = sortedSides(atlas);
  core::UnionFind sets(atlas.triangleCount());
  size_t start = 0;  // the first side of the current edge
  for (size_t k = 0; k < sides.size(); ++k) {
    if (k == 0 || sides[k].lo != sides[start].lo || sides[k].hi != sides[start].hi) start = k;
    else if (sameUvs(atlas, sides[start], sides[k])) sets.unite(sides[start].triangle, sides[k].triangle);
  }
  std::vector<uint32_t> chart(atlas.triangleCount());
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) chart[t] = sets.find(t);
  return chart;
}

std::vector<SeamEdge> findSeamEdges(const BakeAtlas& atlas) {
  const std::vector<EdgeSide> sides = sortedSides(atlas);

  // Cuts by unordered patch pair, and each cut's texels (sorted) for the nearest-texel vote.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> cutsOf;
  std::vector<std::vector<uint32_t>> cutTexels(atlas.cuts.size());
  for (uint32_t c = 0; c < atlas.cuts.size(); ++c) {
    const Cut& cut = atlas.cuts[c];
    cutsOf[std::minmax(cut.patchA, cut.patchB)].push_back(c);
    cutTexels[c] = relationTexels(cut);
  }
  // The direction each cut's texels run along on each of its two patches (0: u, 1: v, -1: no
  // longer extent), from the bounding box of its relations there (copies a on patch A, b and
  // midpoints on patch B): a strip along a patch side is longer along it than across, also with
  // the 2^l-wide padding strip of a cut at MIP level l >= 1.
  std::vector<std::array<int, 2>> cutAxis(atlas.cuts.size(), {-1, -1});
  for (uint32_t c = 0; c < atlas.cuts.size(); ++c) {
    const Cut& cut = atlas.cuts[c];
    std::array<glm::uvec2, 2> lo{glm::uvec2(UINT32_MAX), glm::uvec2(UINT32_MAX)}, hi{glm::uvec2(0), glm::uvec2(0)};
    const auto grow = [&](int side, uint32_t texel) {
      const glm::uvec2 p(texel % atlas.width, texel / atlas.width);
      lo[side] = glm::min(lo[side], p), hi[side] = glm::max(hi[side], p);
    };
    for (const TexelCopy& copy : cut.copies) grow(0, copy.a), grow(1, copy.b);
    for (const TexelMidpoint& m : cut.midpoints) grow(1, m.texel);
    for (int side = 0; side < 2; ++side) {
      if (lo[side].x > hi[side].x) continue;
      const uint32_t ex = hi[side].x - lo[side].x, ey = hi[side].y - lo[side].y;
      cutAxis[c][side] = ex > ey ? 0 : ey > ex ? 1 : -1;
    }
  }

  // Triangles a renderer can show: not degenerate in 3D (twice the area above 1e-8 of the longest
  // edge squared, as core/param's slivers).
  std::vector<uint8_t> visible(atlas.triangleCount());
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const glm::vec3 &p0 = atlas.positions[atlas.triangles[t][0]], &p1 = atlas.positions[atlas.triangles[t][1]],
                    &p2 = atlas.positions[atlas.triangles[t][2]];
    const float l = std::max({glm::length(p1 - p0), glm::length(p2 - p1), glm::length(p0 - p2)});
    visible[t] = glm::length(glm::cross(p1 - p0, p2 - p0)) > 1e-8f * l * l;
  }
  // Joined through the mesh: triangles linked by their own edges (same vertices) with the same UVs.
  const auto endsOf = [&](const EdgeSide& x) {
    return std::pair{atlas.triangles[x.cornerLo / 3][x.cornerLo % 3], atlas.triangles[x.cornerHi / 3][x.cornerHi % 3]};
  };
  core::UnionFind joined(atlas.triangleCount());
  for (size_t s = 0; s < sides.size();) {
    size_t e = s;
    while (e < sides.size() && sides[e].lo == sides[s].lo && sides[e].hi == sides[s].hi) ++e;
    for (size_t x = s; x < e; ++x)
      for (size_t y = x + 1; y < e; ++y)
        if (endsOf(sides[x]) == endsOf(sides[y]) && sameUvs(atlas, sides[x], sides[y]))
          joined.unite(sides[x].triangle, sides[y].triangle);
    s = e;
  }

  std::vector<SeamEdge> edges;
  for (size_t s = 0; s < sides.size();) {
    size_t e = s;
    while (e < sides.size() && sides[e].lo == sides[s].lo && sides[e].hi == sides[s].hi) ++e;
    if (e - s >= 2) {
      // The mesh's own edges among the sides: a side's vertex ids (not welded) at its lo and hi.
      const auto ends = [&](const EdgeSide& x) {
        return std::pair{atlas.triangles[x.cornerLo / 3][x.cornerLo % 3], atlas.triangles[x.cornerHi / 3][x.cornerHi % 3]};
      };
      // Which sides are compared. Each mesh edge (two sides on the same vertices) whose UVs differ
      // is one seam edge: a cut of the mesh itself, also where coincident sheets of the input lie
      // on the same position (duplicate faces on their own vertices, or unwelded copies of a
      // vertex stitched by degenerate faces) and must not hide it (fg_a4f_tanker: 42 x1 cuts were
      // on no seam edge when only the first two sides of a welded edge were compared). With no
      // such pair, the first two sides of triangles that are not degenerate in 3D (else the first
      // two), which may be a crack (below).
      std::vector<size_t> order(e - s);
      std::iota(order.begin(), order.end(), s);
      std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return ends(sides[x]) < ends(sides[y]); });
      std::vector<std::pair<size_t, size_t>> pairs;
      bool meshEdges = false;
      for (size_t k = 0; k < order.size();) {
        size_t m = k + 1;
        while (m < order.size() && ends(sides[order[m]]) == ends(sides[order[k]])) ++m;
        for (size_t j = k + 1; j < m; ++j) {
          meshEdges = true;
          if (!sameUvs(atlas, sides[order[k]], sides[order[j]])) pairs.push_back({order[k], order[j]});
        }
        k = m;
      }
      const bool meshEdgeSeams = !pairs.empty();
      if (!meshEdgeSeams) {
        std::vector<size_t> shown;
        for (size_t x = s; x < e && shown.size() < 2; ++x)
          if (visible[sides[x].triangle]) shown.push_back(x);
        pairs.push_back(shown.size() == 2 ? std::pair{shown[0], shown[1]} : std::pair{s, s + 1});
      }
      for (const std::pair<size_t, size_t>& pair : pairs) {
        const size_t ia = pair.first, ib = pair.second;
        const EdgeSide& A = sides[ia];
        const EdgeSide& B = sides[ib];
        SeamEdge edge;
        edge.v0 = A.lo, edge.v1 = A.hi;
        edge.triangleA = A.triangle, edge.triangleB = B.triangle;
        edge.uvA0 = atlas.cornerUvs[A.cornerLo], edge.uvA1 = atlas.cornerUvs[A.cornerHi];
        edge.uvB0 = atlas.cornerUvs[B.cornerLo], edge.uvB1 = atlas.cornerUvs[B.cornerHi];
        // A crack across degenerate faces: the two sides are on different vertices of one position,
        // joined through the mesh (above), and each continues, on its own vertices and with the
        // same UVs, into another triangle of this welded edge (fg_a4f_tanker: input triangles with
        // two coincident corners join two unwelded copies of a vertex; their refined quads have
        // zero area in 3D, positive in UV). The sides are joined inside their patch, not across a
        // cut, whatever texels they share with one: visible, reported (SeamEdge::crack).
        const auto continued = [&](size_t x) {
          for (size_t y = s; y < e; ++y)
            if (y != x && ends(sides[y]) == ends(sides[x]) && sameUvs(atlas, sides[x], sides[y])) return true;
          return false;
        };
        edge.crack = !meshEdgeSeams && meshEdges && ends(A) != ends(B) &&
                     joined.find(A.triangle) == joined.find(B.triangle) && continued(ia) && continued(ib);
        // Two coincident sheets on the same vertices (duplicate faces of the input in two
        // patches), each continuing over the edge with its own UVs: the edge is inside both
        // charts, no cut between them (fg_a4f_tanker's edge 36862-36863, the diagonal of a quad
        // in patches 2077 and 2087, lay on x1 cut 3025's texels and failed it by 3.6 codes).
        // Visible and reported as a crack, like the crack above.
        edge.crack = edge.crack || (meshEdgeSeams && ends(A) == ends(B) && continued(ia) && continued(ib));
        if (!sameUvs(atlas, A, B)) {
          edge.length3d = glm::length(atlas.positions[edge.v1] - atlas.positions[edge.v0]);
          edge.texelsA = glm::length(edge.uvA1 - edge.uvA0);
          edge.texelsB = glm::length(edge.uvB1 - edge.uvB0);
          const uint32_t pa = atlas.trianglePatch[A.triangle], pb = atlas.trianglePatch[B.triangle];
          const auto found = cutsOf.find(std::minmax(pa, pb));
          if (found != cutsOf.end() && !edge.crack) {
            // Points inside the edge, not its end points: at l >= 1 the texels at a patch corner
            // belong to no relation (bake/atlas_bake.h).
            Bracket bracketA[3], bracketB[3];
            const glm::vec2 dA = edge.uvA1 - edge.uvA0, dB = edge.uvB1 - edge.uvB0;
            const int axisA = std::abs(dA.x) >= std::abs(dA.y) ? 0 : 1;
            const int axisB = std::abs(dB.x) >= std::abs(dB.y) ? 0 : 1;
            for (int q = 0; q < 3; ++q) {
              const float t = 0.25f * float(q + 1);
              const glm::vec2 a = glm::mix(edge.uvA0, edge.uvA1, t), b = glm::mix(edge.uvB0, edge.uvB1, t);
              bracketA[q] = bracketTexels(atlas, a, axisA);
              bracketB[q] = bracketTexels(atlas, b, axisB);
            }
            // Votes out of 12: per point and side, 1 for each of the two texels bracketing it along
            // the edge that is in the cut's relations. An edge on a cut has both (12); a short edge
            // beside a cut's end has its nearest texels in the cut but not the far bracket, and of
            // two cuts that share a node's texels the one the edge runs along has more.
            // Of the cuts with enough votes, one whose texels run along the edge on both patches
            // wins over one across it: at a node where two cuts of the same two patches meet
            // (fg_a4f_tanker's patches 1460 and 1463, cuts 1931 and 1932 at node 6813), the first
            // edge of one lies on texels of both, and the other's padding strip, continued past
            // the node, can give it as many votes or more (12 against 11 there).
            const auto along = [&](uint32_t c) {
              const Cut& cut = atlas.cuts[c];
              if (cut.patchA == cut.patchB) return true;
              const int onA = cutAxis[c][cut.patchA == pa ? 0 : 1], onB = cutAxis[c][cut.patchA == pa ? 1 : 0];
              return (onA < 0 || onA == axisA) && (onB < 0 || onB == axisB);
            };
            int bestScore = -1, best = -1, bestAlongScore = -1, bestAlong = -1;
            for (uint32_t c : found->second) {
              const auto inCut = [&](const std::vector<uint32_t>& texels) {
                for (uint32_t t : texels)
                  if (std::binary_search(cutTexels[c].begin(), cutTexels[c].end(), t)) return true;
                return false;
              };
              int score = 0;
              for (int q = 0; q < 3; ++q)
                for (int k = 0; k < 2; ++k)
                  score += (inCut(bracketA[q].texels[k]) ? 1 : 0) + (inCut(bracketB[q].texels[k]) ? 1 : 0);
              if (score > bestScore) bestScore = score, best = int32_t(c);
              if (along(c) && score > bestAlongScore) bestAlongScore = score, bestAlong = int32_t(c);
            }
            if (bestAlongScore >= 8) bestScore = bestAlongScore, best = bestAlong;
            // The texels decide, even for the only cut between two patches: two patches can also
            // meet along a crack of the input (coincident but unwelded vertices: a boundary of the
            // layout, so no relation), and such an edge is not on the cut they share elsewhere.
            // Only an invisible cut with no relation at all (nothing to vote with, itself a defect)
            // takes the edges between its two patches.
            const bool onlyEmptyCut = pa != pb && found->second.size() == 1 && cutTexels[size_t(best)].empty();
            if (bestScore >= 8 || onlyEmptyCut) {
              edge.cut = best;
              edge.kind = atlas.cuts[size_t(best)].kind;
            }
          }
          edges.push_back(edge);
        }
      }
    }
    s = e;
  }
  return edges;
}

namespace {

struct Worst {
  double value = -1;
  size_t edge = 0;
  double t = 0;
};

DifferenceFigures figures(std::vector<double>& values) {
  DifferenceFigures f;
  f.samples = values.size();
  if (values.empty()) return f;
  f.max = *std::max_element(values.begin(), values.end());
  const size_t rank = size_t(std::ceil(0.99 * double(values.size())));  // nearest rank, 1-based
  std::nth_element(values.begin(), values.begin() + (std::max<size_t>(rank, 1) - 1), values.end());
  f.p99 = values[std::max<size_t>(rank, 1) - 1];
  return f;
}

}  // namespace

namespace {

// Of the cuts `candidates`, which lie on triangle sides of zero 3D length (seam_check.h "Cuts of
// zero 3D length"): per cut, bit 0 when a side of a triangle of patch A does, bit 1 for patch B.
// A side of zero length is skipped by sortedSides (its two corners weld to one vertex); here its
// points at 1/4, 1/2 and 3/4 vote as a seam edge's do on one side (bracketTexels: 6 votes, 4
// needed, the 8 of 12 of a seam edge).
std::vector<uint8_t> zeroLengthSides(const BakeAtlas& atlas, const std::vector<uint32_t>& candidates) {
  std::vector<uint8_t> bits(atlas.cuts.size(), 0);
  std::map<uint32_t, std::vector<uint32_t>> cutsOfPatch;
  std::vector<std::vector<uint32_t>> cutTexels(atlas.cuts.size());
  for (uint32_t c : candidates) {
    const Cut& cut = atlas.cuts[c];
    cutsOfPatch[cut.patchA].push_back(c);
    if (cut.patchB != cut.patchA) cutsOfPatch[cut.patchB].push_back(c);
    cutTexels[c] = relationTexels(cut);
  }
  const std::vector<uint32_t> weld = weldedVertices(atlas);
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const auto found = cutsOfPatch.find(atlas.trianglePatch[t]);
    if (found == cutsOfPatch.end()) continue;
    for (uint32_t k = 0; k < 3; ++k) {
      if (weld[atlas.triangles[t][k]] != weld[atlas.triangles[t][(k + 1) % 3]]) continue;
      const glm::vec2 u0 = atlas.cornerUvs[3 * t + k], u1 = atlas.cornerUvs[3 * t + (k + 1) % 3];
      if (glm::length(u1 - u0) <= kSameUv) continue;
      const int axis = std::abs(u1.x - u0.x) >= std::abs(u1.y - u0.y) ? 0 : 1;
      Bracket brackets[3];
      for (int q = 0; q < 3; ++q) brackets[q] = bracketTexels(atlas, glm::mix(u0, u1, 0.25f * float(q + 1)), axis);
      for (uint32_t c : found->second) {
        int score = 0;
        for (const Bracket& b : brackets)
          for (const std::vector<uint32_t>& texels : b.texels)
            for (uint32_t x : texels)
              if (std::binary_search(cutTexels[c].begin(), cutTexels[c].end(), x)) {
                ++score;
                break;
              }
        if (score < 4) continue;
        const Cut& cut = atlas.cuts[c];
        if (cut.patchA == atlas.trianglePatch[t]) bits[c] |= 1u;
        if (cut.patchB == atlas.trianglePatch[t]) bits[c] |= 2u;
      }
    }
  }
  return bits;
}

}  // namespace

SeamCheckReport checkSeams(const BakeAtlas& atlas, const StoredTexels& texels, const SeamCheckOptions& options) {
  if (texels.width != atlas.width || texels.height != atlas.height || texels.channels == 0 ||
      texels.codes.size() != size_t(texels.width) * texels.height * texels.channels) {
    std::ostringstream s;
    s << "seam check: the map is " << texels.width << " x " << texels.height << " with " << texels.channels
      << " channels, the atlas " << atlas.width << " x " << atlas.height;
    throw core::InvalidInput(s.str());
  }
  SeamCheckReport report;
  report.edges = findSeamEdges(atlas);
  const std::vector<StoredTexels> chain = mipChain8(texels, options.mipLevel + 1);
  report.levels = uint32_t(chain.size());
  const uint32_t perTexel = std::max(1u, options.samplesPerTexel);

  // values[kind][level]: the difference of every sample, codes (max over channels).
  std::array<std::vector<std::vector<double>>, 3> values;
  std::array<std::vector<Worst>, 3> worst;
  for (size_t k = 0; k < 3; ++k) {
    values[k].resize(chain.size());
    worst[k].resize(chain.size());
  }
  std::array<std::vector<double>, 3> corners;  // samples in a corner footprint (excludeCorners)
  std::vector<double> crackValues;             // samples of crack edges (also in their kind)
  // Cut ends: seam vertices with other than two seam edges of the same cut (or kind, for no cut).
  std::map<std::pair<uint32_t, int64_t>, uint32_t> sameCutEdges;
  const auto cutKey = [](const SeamEdge& e) { return e.cut >= 0 ? int64_t(e.cut) : -1 - int64_t(e.kind); };
  for (const SeamEdge& e : report.edges) ++sameCutEdges[{e.v0, cutKey(e)}], ++sameCutEdges[{e.v1, cutKey(e)}];
  // The ends of each cut (cut >= 0) in texture space, per patch: a sample's distance to its cut's
  // end is measured along the cut, not along its own edge (an edge whose next edge reaches the
  // node is no end itself: qf_armadillo_10k's x1 cut 101, seam edge 604-9239, 3.9 level-0 texels
  // from the node at level 2, where a lookup reads the node's level-2 texel).
  struct CutEnd {
    uint32_t patch = 0;
    glm::dvec2 uv{0.0};
  };
  std::vector<std::vector<CutEnd>> cutEnds(atlas.cuts.size());
  // Ends at a node with a NodeRelation (atlas_bake.h "Padding at nodes": every level exact there)
  // keep their samples gated (gateRelatedNodes): one of the four level-0 texels around the end's
  // UV is a texel of the relation.
  std::vector<uint32_t> nodeTexels;
  if (options.gateRelatedNodes)
    for (const NodeRelation& node : atlas.nodes)
      for (const NodeTexel& t : node.texels) nodeTexels.push_back(t.texel);
  std::sort(nodeTexels.begin(), nodeTexels.end());
  const auto related = [&](glm::dvec2 uv) {
    const double x0 = std::floor(uv.x), y0 = std::floor(uv.y);
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double x = x0 + dx, y = y0 + dy;
        if (x < 0 || y < 0 || x >= atlas.width || y >= atlas.height) continue;
        if (std::binary_search(nodeTexels.begin(), nodeTexels.end(), atlas.texelIndex(uint32_t(x), uint32_t(y))))
          return true;
      }
    return false;
  };
  const auto addEnd = [&](int32_t cut, uint32_t patch, glm::dvec2 uv) {
    if (related(uv)) {
      ++report.relatedCutEnds;
      return;
    }
    cutEnds[size_t(cut)].push_back({patch, uv});
  };
  for (const SeamEdge& e : report.edges) {
    if (e.cut < 0) continue;
    const uint32_t pa = atlas.trianglePatch[e.triangleA], pb = atlas.trianglePatch[e.triangleB];
    if (sameCutEdges[{e.v0, cutKey(e)}] != 2) addEnd(e.cut, pa, glm::dvec2(e.uvA0)), addEnd(e.cut, pb, glm::dvec2(e.uvB0));
    if (sameCutEdges[{e.v1, cutKey(e)}] != 2) addEnd(e.cut, pa, glm::dvec2(e.uvA1)), addEnd(e.cut, pb, glm::dvec2(e.uvB1));
  }
  const auto nearEnd = [&](int32_t cut, uint32_t patch, glm::dvec2 uv, double reach) {
    for (const CutEnd& end : cutEnds[size_t(cut)])
      if (end.patch == patch && glm::length(uv - end.uv) < reach) return true;
    return false;
  };
  std::vector<uint32_t> cutEdges(atlas.cuts.size(), 0);
  for (size_t e = 0; e < report.edges.size(); ++e) {
    const SeamEdge& edge = report.edges[e];
    const size_t kind = size_t(edge.kind);
    ++report.kinds[kind].edges;
    if (edge.crack) ++report.crackEdges;
    if (edge.cut >= 0) ++cutEdges[size_t(edge.cut)];
    const double texelsAlong = std::max(edge.texelsA, edge.texelsB);
    const uint32_t n = std::max(1u, uint32_t(std::ceil(double(perTexel) * texelsAlong)));
    const bool end0 = sameCutEdges[{edge.v0, cutKey(edge)}] != 2, end1 = sameCutEdges[{edge.v1, cutKey(edge)}] != 2;
    for (uint32_t s = 0; s < n; ++s) {
      const double t = (s + 0.5) / n;
      const glm::dvec2 a = glm::dvec2(edge.uvA0) + t * (glm::dvec2(edge.uvA1) - glm::dvec2(edge.uvA0));
      const glm::dvec2 b = glm::dvec2(edge.uvB0) + t * (glm::dvec2(edge.uvB1) - glm::dvec2(edge.uvB0));
      for (uint32_t level = 0; level < chain.size(); ++level) {
        double d = 0;
        for (uint32_t c = 0; c < texels.channels; ++c)
          d = std::max(d, std::abs(sampleBilinearCode(chain[level], atlas.width, atlas.height, a, c,
                                                      options.subTexelBits) -
                                   sampleBilinearCode(chain[level], atlas.width, atlas.height, b, c,
                                                      options.subTexelBits)));
        const double reach = std::ldexp(2.0, int(level));  // level-0 texels
        const bool inCorner =
            edge.cut >= 0 ? nearEnd(edge.cut, atlas.trianglePatch[edge.triangleA], a, reach) ||
                                nearEnd(edge.cut, atlas.trianglePatch[edge.triangleB], b, reach)
                          : (end0 && t * texelsAlong < reach) || (end1 && (1.0 - t) * texelsAlong < reach);
        if (options.excludeCorners && inCorner) {
          corners[kind].push_back(d);
          continue;
        }
        values[kind][level].push_back(d);
        if (edge.crack) crackValues.push_back(d);
        if (d > worst[kind][level].value) worst[kind][level] = {d, e, t};
      }
    }
  }

  for (size_t k = 0; k < 3; ++k) {
    KindCheck& check = report.kinds[k];
    std::vector<double> all;
    for (uint32_t level = 0; level < chain.size(); ++level) {
      all.insert(all.end(), values[k][level].begin(), values[k][level].end());
      check.levels.push_back(figures(values[k][level]));
      if (CutKind(k) == CutKind::kVisible) continue;
      const double base = CutKind(k) == CutKind::kInvisibleX1 ? kExactTolerance : 0.5 + kExactTolerance;
      const double tolerance = base + (level > 0 ? options.levelTolerance : 0.0);
      if (check.levels.back().max > tolerance) {
        check.passed = false;
        if (report.firstFailure.empty()) {
          const Worst& w = worst[k][level];
          const SeamEdge& edge = report.edges[w.edge];
          std::ostringstream s;
          s << toString(CutKind(k)) << " cut " << edge.cut << ": MIP level " << level << ", seam edge " << edge.v0
            << "-" << edge.v1 << " at t = " << w.t << " (uv (" << edge.uvA0.x << ", " << edge.uvA0.y << ") -> ("
            << edge.uvA1.x << ", " << edge.uvA1.y << ") against (" << edge.uvB0.x << ", " << edge.uvB0.y
            << ") -> (" << edge.uvB1.x << ", " << edge.uvB1.y << ")): the two sides differ by " << w.value
            << " codes, allowed " << tolerance;
          report.firstFailure = s.str();
        }
      }
    }
    check.all = figures(all);
    check.corners = figures(corners[k]);
  }
  report.cracks = figures(crackValues);
  std::vector<uint32_t> onNoEdge;
  for (uint32_t c = 0; c < atlas.cuts.size(); ++c)
    if (atlas.cuts[c].kind != CutKind::kVisible && cutEdges[c] == 0) onNoEdge.push_back(c);
  if (!onNoEdge.empty()) {
    const std::vector<uint8_t> zero = zeroLengthSides(atlas, onNoEdge);
    for (uint32_t c : onNoEdge) (zero[c] == 3u ? report.zeroLengthCuts : report.unmatchedCuts).push_back(c);
  }
  if (!report.unmatchedCuts.empty() && report.firstFailure.empty()) {
    std::ostringstream s;
    s << toString(atlas.cuts[report.unmatchedCuts[0]].kind) << " cut " << report.unmatchedCuts[0]
      << " lies on no seam edge between patches " << atlas.cuts[report.unmatchedCuts[0]].patchA << " and "
      << atlas.cuts[report.unmatchedCuts[0]].patchB;
    report.firstFailure = s.str();
  }
  report.passed = report.kinds[0].passed && report.kinds[1].passed && report.unmatchedCuts.empty();
  return report;
}

}  // namespace rectatlas::bake
