// The GMCG atlas as the bake's input: triangles, normals, level-0 texel-centre UVs, patch
// rectangles and the texel copies of every kept arc (atlas_bake.h; paper §4.2-4.3, §5, Fig. 13).
#include "rectatlas/bake/atlas_bake.h"

#include <algorithm>
#include <cmath>

#include "rectatlas/core/check.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::bake {

namespace {

// One half-arc as its patch sees it: side `side` of patch `patch`, the interval
// [offset, offset + length] of that side (level-l texels, side order).
struct HalfArc {
  uint32_t patch = 0, side = 0;
  int32_t offset = 0, length = 0;
  bool reversed = false;  // the side runs against the arc's direction
  uint32_t firstHalfedge = 0, edges = 0;  // its loop halfedges (PatchLayout::loopHalfedges)
};

// Side-vertex positions along kept arcs are snapped to multiples of the float spacing at the
// image's largest coordinate, 2^(e - 23) level-0 texels for a side below 2^e (atlas_bake.h).
double snapStep0(uint32_t width, uint32_t height) {
  int e = 0;
  while ((1u << e) < std::max(width, height)) ++e;
  return std::ldexp(1.0, e - 23);
}

class AtlasTexels {
 public:
  explicit AtlasTexels(const core::AtlasResult& A)
      : A_(A), scale_(double(A.levelScale())), width_(A.width()), height_(A.height()) {}

  // The level-0 texel at patch coordinates (s, t) of patch p (level-l units, before rotation);
  // (s, t) must be a level-0 texel centre inside the patch's rectangle.
  uint32_t texel(uint32_t p, double s, double t) const {
    const glm::dvec2 q = point(p, s, t);
    const double i = std::round(q.x), j = std::round(q.y);
    RA_CHECK(std::abs(q.x - i) < 1e-6 && std::abs(q.y - j) < 1e-6);
    RA_CHECK(i >= 0 && j >= 0 && i < width_ && j < height_);
    return uint32_t(j) * width_ + uint32_t(i);
  }

  // Level-0 texel-centre coordinates (row 0 at the top) of patch coordinates (s, t).
  glm::dvec2 point(uint32_t p, double s, double t) const {
    const core::pack::Placement& at = A_.packing.placements[p];
    const core::param::PatchMap& P = A_.maps.patches[p];
    const double s2 = at.rotated ? double(P.n) - t : s, t2 = at.rotated ? s : t;
    const double x = scale_ * (at.x + 0.5 + s2) - 0.5, y = scale_ * (at.y + 0.5 + t2) - 0.5;
    return {x, double(height_) - 1 - y};
  }

  PatchRect rect(uint32_t p) const {
    const core::AtlasRect r = A_.patchRect0(p);  // lower-left texel, y up
    return {r.x, height_ - r.y - r.h, r.w, r.h};
  }

 private:
  const core::AtlasResult& A_;
  double scale_;
  uint32_t width_, height_;
};

}  // namespace

BakeAtlas bakeAtlasOf(const core::LayoutResult& input, const core::AtlasResult& A,
                      AtlasBakeReport* report) {
  const core::LayoutResult& layout = A.layoutOf(input);  // the split layout (§4.5), if any
  const uint32_t mipLevel = A.mipLevel;
  RA_CHECK_LT(mipLevel, 16u);
  const core::HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  const core::layout::PatchLayout& L = layout.patches;
  const core::param::RectangleMaps& maps = A.maps;
  RA_CHECK_EQ(maps.patches.size(), L.patches.size());
  RA_CHECK_EQ(A.packing.placements.size(), L.patches.size());
  const uint32_t S = 1u << mipLevel;
  BakeAtlas atlas;
  atlas.mipLevel = mipLevel;
  atlas.width = A.width();
  atlas.height = A.height();
  const AtlasTexels texels(A);

  // Triangles, positions, smooth normals, UVs.
  atlas.positions.reserve(mesh.vertexCount());
  for (const core::Vec3d& p : mesh.positions())
    atlas.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  atlas.triangles.reserve(maps.triangles.size());
  for (const auto& tri : maps.triangles)
    atlas.triangles.push_back({maps.vertexOf[tri[0]], maps.vertexOf[tri[1]], maps.vertexOf[tri[2]]});
  const std::vector<glm::vec3> normals = vertexNormals(atlas.positions, atlas.triangles);
  atlas.trianglePatch.assign(maps.triangles.size(), kNoPatch);
  for (uint32_t p = 0; p < maps.patches.size(); ++p) {
    const core::param::PatchMap& P = maps.patches[p];
    for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) atlas.trianglePatch[t] = p;
    atlas.patches.push_back(texels.rect(p));
  }
  // UVs from the patch coordinates (the same point as the atlas's normalized UVs, but exact for
  // corners and T-nodes, whose patch coordinates are integers).
  std::vector<glm::vec2> localUv(maps.uv.size());
  for (uint32_t p = 0; p < maps.patches.size(); ++p) {
    const core::param::PatchMap& P = maps.patches[p];
    for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i)
      localUv[i] = glm::vec2(texels.point(p, maps.uv[i].x, maps.uv[i].y));
  }

  AtlasBakeReport R;
  // Half-arcs by side and arc.
  std::vector<HalfArc> halfArcs(L.sideArcs.size());
  std::vector<std::vector<uint32_t>> arcHalfArcs(L.arcs.size());
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    const core::layout::Patch& patch = L.patches[p];
    for (uint32_t s = 0; s < patch.sideCount; ++s) {
      const core::layout::PatchSide& side = L.sides[patch.firstSide + s];
      int32_t offset = 0;
      uint32_t k = side.first;
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
        const uint32_t edges = L.arcs[L.sideArcs[i] / 2].count;
        halfArcs[i] = {p, s, offset, A.sizes.length[i], (L.sideArcs[i] & 1u) != 0, k, edges};
        offset += A.sizes.length[i];
        k += edges;
        arcHalfArcs[L.sideArcs[i] / 2].push_back(i);
      }
    }
  }
  std::vector<uint8_t> kept(L.arcs.size(), 0);
  for (size_t c = 0; c < A.problem.arcConstraints.size(); ++c) {
    const core::sizing::ArcConstraint& constraint = A.problem.arcConstraints[c];
    if (constraint.arc < kept.size() && constraint.multiplier == 1 &&
        A.sizes.drop[c] == core::sizing::ArcDrop::Kept)
      kept[constraint.arc] = 1;
  }

  // Patch coordinates of a point at side parameter q and inward distance e (level-l units).
  const auto patchPoint = [&](const HalfArc& h, double q, double e, double& s, double& t) {
    const core::param::PatchMap& P = maps.patches[h.patch];
    const double cornerS[4] = {0, double(P.m), double(P.m), 0};
    const double cornerT[4] = {0, 0, double(P.n), double(P.n)};
    const int dirS[4] = {1, 0, -1, 0}, dirT[4] = {0, 1, 0, -1};
    // Inward = the side direction turned by +90 degrees (the patch is on the side's left).
    s = cornerS[h.side] + dirS[h.side] * q - dirT[h.side] * e;
    t = cornerT[h.side] + dirT[h.side] * q + dirS[h.side] * e;
  };
  // The texel of half-arc h at arc position a (of n positions) and inward offset e.
  // a may lie up to S / 2 positions beyond either end (node extensions, l >= 1).
  const auto texelOn = [&](const HalfArc& h, int32_t a, uint32_t n, double e) {
    const int32_t k = h.reversed ? int32_t(n) - 1 - a : a;
    const double q = mipLevel == 0 ? double(h.offset + k) : h.offset + (k + 0.5) / S;
    double s = 0, t = 0;
    patchPoint(h, q, e, s, t);
    return texels.texel(h.patch, s, t);
  };

  // The local vertex at the tail of loop halfedge k (the patch's face is on its left).
  const auto localOfTail = [&](uint32_t k) {
    const core::HalfedgeId h(L.loopHalfedges[k]);
    const core::FaceId f = mesh.face(h);
    uint32_t c = 0;
    for (core::HalfedgeId g = mesh.halfedge(f); g != h; g = mesh.next(g)) ++c;
    RA_CHECK_LT(c, 4u);
    return maps.faceCornerVertex[f.idx][c];
  };
  // Side parameter of patch coordinates on side `side` of a m x n patch.
  const auto sideParam = [&](const HalfArc& h, core::Vec2d st) {
    const core::param::PatchMap& P = maps.patches[h.patch];
    const double q[4] = {st.x, st.y, P.m - st.x, P.n - st.y};
    return q[h.side];
  };
  // Kept arc: the vertices inside it get positions along it that are exact mirror images on the
  // two sides (odd multiples of the float spacing, atlas_bake.h), so a lookup at one 3D point of
  // the cut reads the same sub-texel position on both sides.
  const double step = snapStep0(atlas.width, atlas.height) / S;  // level-l units
  const auto mirrorArcVertices = [&](const HalfArc& ha, const HalfArc& hb) {
    for (uint32_t j = 1; j < ha.edges; ++j) {
      const uint32_t va = localOfTail(ha.firstHalfedge + j);
      const uint32_t vb = localOfTail(hb.firstHalfedge + hb.edges - j);
      RA_CHECK_EQ(maps.vertexOf[va], maps.vertexOf[vb]);
      const double r = sideParam(ha, maps.uv[va]) - ha.offset;
      // The nearest ODD multiple of the step: strictly inside the arc, and with a node at one end
      // of an edge no lookup at the edge's sample points (t = (i + 1/2) / n) is a sub-texel tie.
      const double snapped = (2 * std::round((r / step - 1) / 2) + 1) * step;
      RA_CHECK(snapped > 0 && snapped < ha.length);
      double s = 0, t = 0;
      patchPoint(ha, ha.offset + snapped, 0, s, t);
      localUv[va] = glm::vec2(texels.point(ha.patch, s, t));
      patchPoint(hb, hb.offset + (ha.length - snapped), 0, s, t);
      localUv[vb] = glm::vec2(texels.point(hb.patch, s, t));
      ++R.snappedVertices;
    }
  };

  // Nodes at l >= 1 (atlas_bake.h "Corners and T-nodes"): per vertex, the rectangle corners at it
  // (patch, side starting there), quarter turns of the patches around it, and whether a
  // non-rectangular patch or the mesh boundary touches it.
  struct NodeCorner {
    uint32_t patch = 0, side = 0;
  };
  struct Nodes {
    std::vector<std::vector<NodeCorner>> corners;
    std::vector<uint32_t> turns;
    std::vector<uint8_t> bad;
    // Flat: four quarter turns around an interior vertex (an X-node of four corners or a T-node
    // of two corners and one straight side).
    bool flat(uint32_t v) const { return !bad[v] && turns[v] == 4; }
  } nodes;
  if (mipLevel > 0) {
    nodes.corners.resize(mesh.vertexCount());
    nodes.turns.assign(mesh.vertexCount(), 0);
    nodes.bad.assign(mesh.vertexCount(), 0);
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v) nodes.bad[v] = mesh.isBoundary(core::VertexId(v));
    for (uint32_t p = 0; p < L.patches.size(); ++p) {
      const core::layout::Patch& patch = L.patches[p];
      const bool rectangle = maps.patches[p].kind == core::param::PatchMapKind::Rectangle && patch.sideCount == 4;
      for (uint32_t l = patch.firstLoop; l < patch.firstLoop + patch.loopCount; ++l)
        for (uint32_t k = L.loops[l].first; k < L.loops[l].first + L.loops[l].count; ++k)
          if (!rectangle) nodes.bad[mesh.tail(core::HalfedgeId(L.loopHalfedges[k])).idx] = 1;
      if (!rectangle) continue;
      for (uint32_t sd = 0; sd < 4; ++sd) {
        const core::layout::PatchSide& side = L.sides[patch.firstSide + sd];
        for (uint32_t k = side.first; k < side.first + side.count; ++k) {
          const uint32_t v = mesh.tail(core::HalfedgeId(L.loopHalfedges[k])).idx;
          if (k == side.first) {
            nodes.corners[v].push_back({p, sd});
            nodes.turns[v] += 1;
          } else {
            nodes.turns[v] += 2;
          }
        }
      }
    }
  }
  std::vector<int32_t> arcCut(L.arcs.size(), -1);  // x1 cut of each arc

  for (uint32_t arc = 0; arc < L.arcs.size(); ++arc) {
    const core::layout::Arc& a = L.arcs[arc];
    if (a.count == 0) continue;
    if (mesh.isBoundary(core::HalfedgeMesh::edge(core::HalfedgeId(L.arcHalfedges[a.first])))) continue;
    const std::vector<uint32_t>& halves = arcHalfArcs[arc];
    if (halves.size() != 2) {  // cannot happen on a valid layout; counted, visible
      ++R.unpairedArcs;
      if (!halves.empty()) {
        const uint32_t p = halfArcs[halves[0]].patch;
        atlas.cuts.push_back({CutKind::kVisible, p, p, {}, {}, {}});
      }
      continue;
    }
    const HalfArc& ha = halfArcs[halves[0]];
    const HalfArc& hb = halfArcs[halves[1]];
    Cut cut{CutKind::kVisible, ha.patch, hb.patch, {}, {}, {}};
    const bool rectangles = maps.patches[ha.patch].kind == core::param::PatchMapKind::Rectangle &&
                            maps.patches[hb.patch].kind == core::param::PatchMapKind::Rectangle &&
                            ha.side < 4 && hb.side < 4;
    if (kept[arc] && rectangles && ha.length != hb.length) ++R.lengthMismatches;
    if (kept[arc] && rectangles && ha.length == hb.length) {
      cut.kind = CutKind::kInvisibleX1;
      RA_CHECK_EQ(ha.edges, hb.edges);
      mirrorArcVertices(ha, hb);
      if (mipLevel == 0) {
        const uint32_t n = uint32_t(ha.length) + 1;
        for (uint32_t k = 0; k < n; ++k)
          cut.copies.push_back({texelOn(ha, int32_t(k), n, 0), texelOn(hb, int32_t(k), n, 0)});
      } else {
        const uint32_t n = uint32_t(ha.length) * S;
        for (uint32_t k = 0; k < n; ++k)
          for (uint32_t d = 0; d < S / 2; ++d) {
            const double e = (d + 0.5) / S;
            cut.copies.push_back({texelOn(ha, int32_t(k), n, -e), texelOn(hb, int32_t(k), n, e)});
            cut.copies.push_back({texelOn(ha, int32_t(k), n, e), texelOn(hb, int32_t(k), n, -e)});
          }
        // Pads (atlas_bake.h "Padding at the continued point"): every level-(l-1) padding texel
        // of the strip but the first and the last where their texels take part in a node relation
        // below (a flat node's extension or, possibly, a valence-3 node's corner squares), its
        // 4^(l-1) level-0 pads in Morton order (texel_grid.h).
        const core::HalfedgeId first(L.arcHalfedges[a.first]), last(L.arcHalfedges[a.first + a.count - 1]);
        const auto related = [&](uint32_t v) {
          return nodes.flat(v) || (!nodes.bad[v] && nodes.turns[v] == 3 && nodes.corners[v].size() == 3);
        };
        const uint32_t P = S / 2, units = n / P;
        const uint32_t u0 = related(mesh.tail(first).idx) ? 1 : 0, u1 = related(mesh.head(last).idx) ? units - 1 : units;
        for (uint32_t u = u0; u < u1; ++u)
          for (uint32_t i = 0; i < P * P; ++i) {
            uint32_t x = 0, y = 0;
            for (uint32_t b = 0; (1u << (2 * b)) < P * P; ++b) {
              x |= ((i >> (2 * b)) & 1u) << b;
              y |= ((i >> (2 * b + 1)) & 1u) << b;
            }
            const int32_t k = int32_t(u * P + x);
            const double e = (y + 0.5) / S;
            cut.pads.push_back({texelOn(ha, k, n, -e), texelOn(hb, k, n, e), texelOn(hb, k, n, -e), texelOn(ha, k, n, e)});
          }
        // Flat nodes: the relation continues P positions past the arc's end (atlas_bake.h).
        const bool ends[2] = {nodes.flat(mesh.tail(first).idx), nodes.flat(mesh.head(last).idx)};
        for (int end = 0; end < 2; ++end) {
          if (!ends[end]) continue;
          ++R.extendedEnds;
          for (uint32_t j = 0; j < S / 2; ++j) {
            const int32_t k = end == 0 ? -1 - int32_t(j) : int32_t(n + j);
            for (uint32_t d = 0; d < S / 2; ++d) {
              const double e = (d + 0.5) / S;
              cut.copies.push_back({texelOn(ha, k, n, -e), texelOn(hb, k, n, e)});
              cut.copies.push_back({texelOn(ha, k, n, e), texelOn(hb, k, n, -e)});
            }
          }
        }
      }
      ++R.x1Cuts;
      arcCut[arc] = int32_t(atlas.cuts.size());
    } else {
      ++R.visibleCuts;
    }
    atlas.cuts.push_back(std::move(cut));
  }
  // Nodes of five quarter turns (one corner, two straight sides, three arcs, all x1 cuts between
  // the three patches; five_turn_nodes.h): listed for the bake, which fits their padding.
  atlas.fiveTurnListed = mipLevel > 0;
  if (mipLevel > 0) {
    std::vector<std::vector<uint32_t>> arcsAt(mesh.vertexCount());
    for (uint32_t arc = 0; arc < L.arcs.size(); ++arc) {
      const core::layout::Arc& a = L.arcs[arc];
      if (a.count == 0) continue;
      arcsAt[mesh.tail(core::HalfedgeId(L.arcHalfedges[a.first])).idx].push_back(arc);
      arcsAt[mesh.head(core::HalfedgeId(L.arcHalfedges[a.first + a.count - 1])).idx].push_back(arc);
    }
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
      if (nodes.bad[v] || nodes.turns[v] != 5 || nodes.corners[v].size() != 1 || arcsAt[v].size() != 3) continue;
      FiveTurnSite site;
      site.corner = nodes.corners[v][0].patch;
      bool ok = true;
      uint32_t withCorner = 0;
      for (size_t k = 0; k < 3 && ok; ++k) {
        const int32_t cut = arcCut[arcsAt[v][k]];
        ok = cut >= 0 && atlas.cuts[size_t(cut)].patchA != atlas.cuts[size_t(cut)].patchB;
        if (!ok) break;
        site.cuts[k] = uint32_t(cut);
        withCorner += atlas.cuts[size_t(cut)].patchA == site.corner || atlas.cuts[size_t(cut)].patchB == site.corner;
      }
      if (!ok || withCorner != 2) continue;
      std::sort(site.cuts.begin(), site.cuts.end());
      if (site.cuts[0] == site.cuts[1] || site.cuts[1] == site.cuts[2]) continue;
      atlas.fiveTurnSites.push_back(site);
      ++R.fiveTurnNodes;
    }
  }
  // Valence-3 nodes (three corners, every arc at them x1): every corner square copies the same
  // texels, the inside corner square of the first of the three patches (atlas_bake.h).
  for (uint32_t v = 0; mipLevel > 0 && v < mesh.vertexCount(); ++v) {
    const std::vector<NodeCorner>& cs = nodes.corners[v];
    if (nodes.bad[v] || nodes.turns[v] != 3 || cs.size() != 3) continue;
    // The x1 cut between two of the corners' patches at v (via the arcs of the sides at v).
    const auto cutBetween = [&](uint32_t p, uint32_t q) -> int32_t {
      for (const NodeCorner& c : cs) {
        if (c.patch != p) continue;
        const core::layout::Patch& patch = L.patches[c.patch];
        const core::layout::PatchSide& next = L.sides[patch.firstSide + c.side];
        const core::layout::PatchSide& prev = L.sides[patch.firstSide + (c.side + 3) % 4];
        for (const uint32_t h : {next.firstArc, prev.firstArc + prev.arcCount - 1}) {
          const int32_t cut = arcCut[L.sideArcs[h] / 2];
          if (cut < 0) continue;
          const Cut& x = atlas.cuts[size_t(cut)];
          if ((x.patchA == p && x.patchB == q) || (x.patchA == q && x.patchB == p)) return cut;
        }
      }
      return -1;
    };
    if (cs[0].patch == cs[1].patch || cs[1].patch == cs[2].patch || cs[0].patch == cs[2].patch) continue;
    const int32_t c10 = cutBetween(cs[1].patch, cs[0].patch), c20 = cutBetween(cs[2].patch, cs[0].patch);
    const int32_t c01 = cutBetween(cs[0].patch, cs[1].patch);
    if (c10 < 0 || c20 < 0 || c01 < 0) continue;
    // Corner square texel (k, d) of corner c, or (inside) its inside corner square's.
    const auto cornerTexel = [&](const NodeCorner& c, uint32_t k, uint32_t d, bool inside) {
      const core::layout::PatchSide& side = L.sides[L.patches[c.patch].firstSide + c.side];
      const HalfArc& h = halfArcs[side.firstArc];
      const double sign = inside ? 1 : -1;
      double s = 0, t = 0;
      patchPoint(h, sign * (k + 0.5) / S, sign * (d + 0.5) / S, s, t);
      return texels.texel(c.patch, s, t);
    };
    const auto add = [&](int32_t cut, uint32_t patchOfFirst, uint32_t first, uint32_t second) {
      Cut& x = atlas.cuts[size_t(cut)];
      x.copies.push_back(x.patchA == patchOfFirst ? TexelCopy{first, second} : TexelCopy{second, first});
    };
    for (uint32_t k = 0; k < S / 2; ++k)
      for (uint32_t d = 0; d < S / 2; ++d) {
        const uint32_t x = cornerTexel(cs[0], k, d, true);
        add(c10, cs[1].patch, cornerTexel(cs[1], k, d, false), x);
        add(c20, cs[2].patch, cornerTexel(cs[2], k, d, false), x);
        add(c01, cs[0].patch, cornerTexel(cs[0], k, d, false), cornerTexel(cs[1], k, d, false));
      }
    ++R.valence3Nodes;
  }
  // Flat nodes whose arcs are all x1 cuts: one NodeRelation each (atlas_bake.h "Padding at nodes").
  if (mipLevel > 0) {
    // Half-arcs starting and ending at each vertex (in side direction).
    std::vector<std::vector<uint32_t>> starts(mesh.vertexCount()), endsAt(mesh.vertexCount());
    for (uint32_t i = 0; i < halfArcs.size(); ++i) {
      const HalfArc& h = halfArcs[i];
      if (h.edges == 0) continue;
      starts[mesh.tail(core::HalfedgeId(L.loopHalfedges[h.firstHalfedge])).idx].push_back(i);
      endsAt[mesh.head(core::HalfedgeId(L.loopHalfedges[h.firstHalfedge + h.edges - 1])).idx].push_back(i);
    }
    core::UnionFind groups(atlas.texelCount());
    for (const Cut& cut : atlas.cuts)
      for (const TexelCopy& copy : cut.copies) groups.unite(copy.a, copy.b);
    const uint32_t P = S / 2, unit = P * P;
    for (uint32_t v = 0; v < mesh.vertexCount(); ++v) {
      if (!nodes.flat(v) || starts[v].empty()) continue;  // no node (inside an arc) or not flat
      // The patches around v counter-clockwise: each enters through the half-arc starting at v (its
      // clockwise boundary ray) and leaves through the one ending at v, whose partner half-arc is
      // the next patch's start. A corner covers one quarter turn, a straight side two.
      struct Around {
        uint32_t start = 0, turns = 0, theta = 0;
      };
      std::vector<Around> around;
      bool ok = !starts[v].empty();
      std::vector<uint32_t> visited;
      uint32_t h = ok ? starts[v][0] : 0, theta = 0;
      while (ok) {
        const HalfArc& hs = halfArcs[h];
        if (std::find(visited.begin(), visited.end(), hs.patch) != visited.end()) {
          ok = h == starts[v][0] && theta == 4;
          break;
        }
        visited.push_back(hs.patch);
        const uint32_t turns = hs.offset == 0 ? 1 : 2;
        if (arcCut[L.sideArcs[h] / 2] < 0) ok = false;
        // The half-arc of the same patch ending at v.
        int32_t e = -1;
        for (const uint32_t k : endsAt[v])
          if (halfArcs[k].patch == hs.patch) e = e < 0 ? int32_t(k) : -2;
        if (!ok || e < 0 || arcCut[L.sideArcs[uint32_t(e)] / 2] < 0) {
          ok = false;
          break;
        }
        around.push_back({h, turns, theta});
        theta += turns;
        const std::vector<uint32_t>& pair = arcHalfArcs[L.sideArcs[uint32_t(e)] / 2];
        h = pair[0] == uint32_t(e) ? pair[1] : pair[0];
      }
      if (!ok || theta != 4) {
        ++R.nodeRelationsSkipped;
        continue;
      }
      const uint32_t m = uint32_t(around.size());
      // Owner of each quadrant q (cells whose centre angle is in [q, q + 1) quarter turns).
      uint32_t owner[4];
      for (uint32_t q = 0; q < 4; ++q)
        for (uint32_t x = 0; x < m; ++x)
          if (q >= around[x].theta && q < around[x].theta + around[x].turns) owner[q] = x;
      // The texel of patch x at the common cell (cx, cy) (centre, level-0 units from v).
      const auto texelAt = [&](uint32_t x, double cx, double cy) {
        const uint32_t r = around[x].theta % 4;
        const double i = r == 0 ? cx : r == 1 ? cy : r == 2 ? -cx : -cy;
        const double j = r == 0 ? cy : r == 1 ? -cx : r == 2 ? -cy : cx;
        const HalfArc& hs = halfArcs[around[x].start];
        double s = 0, t = 0;
        patchPoint(hs, hs.offset + i / S, j / S, s, t);
        return texels.texel(hs.patch, s, t);
      };
      const auto cellOf = [&](uint32_t q, uint32_t ax, uint32_t ay, double& cx, double& cy) {
        cx = (q == 0 || q == 3) ? ax + 0.5 : -(ax + 0.5);
        cy = (q == 0 || q == 1) ? ay + 0.5 : -(ay + 0.5);
      };
      // Slots: patch x's texels in quadrant q it does not own; corner squares first (they become
      // the derived unknowns of the elimination below).
      struct Slot {
        uint32_t x = 0, q = 0;
      };
      std::vector<Slot> slots;
      for (int diagonal = 1; diagonal >= 0; --diagonal)
        for (uint32_t x = 0; x < m; ++x)
          for (uint32_t q = 0; q < 4; ++q) {
            if (owner[q] == x) continue;
            const bool adjacent = owner[(q + 1) % 4] == x || owner[(q + 3) % 4] == x;
            if (adjacent != bool(diagonal)) slots.push_back({x, q});
          }
      const auto slotOf = [&](uint32_t x, uint32_t q) -> int {
        for (size_t k = 0; k < slots.size(); ++k)
          if (slots[k].x == x && slots[k].q == q) return int(k);
        return -1;  // owned: offset 0
      };
      // Continuity relations, per orbit (atlas_bake.h): rows over the slots.
      std::vector<std::vector<double>> rows;
      const auto addTerm = [&](std::vector<double>& row, uint32_t x, uint32_t q, double c) {
        const int k = slotOf(x, q);
        if (k >= 0) row[size_t(k)] += c;
      };
      for (uint32_t y = 0; y < m; ++y) {
        const uint32_t rho = around[y].theta, x = owner[(rho + 3) % 4];  // the cut ray between x and y
        std::vector<double> pad(slots.size(), 0.0), beyond(slots.size(), 0.0);
        addTerm(pad, x, rho, 1), addTerm(pad, y, (rho + 3) % 4, -1);
        for (const uint32_t q : {(rho + 1) % 4, (rho + 2) % 4}) addTerm(beyond, x, q, 1), addTerm(beyond, y, q, -1);
        rows.push_back(pad), rows.push_back(beyond);
      }
      for (uint32_t x = 1; x < m; ++x) {
        std::vector<double> sum(slots.size(), 0.0);
        for (uint32_t q = 0; q < 4; ++q) addTerm(sum, x, q, 1), addTerm(sum, 0, q, -1);
        rows.push_back(sum);
      }
      // Reduced row echelon form; the free columns' basis vectors are the fields.
      std::vector<int> pivotOf(slots.size(), -1);
      size_t rank = 0;
      for (size_t c = 0; c < slots.size() && rank < rows.size(); ++c) {
        size_t best = rank;
        for (size_t r = rank; r < rows.size(); ++r)
          if (std::abs(rows[r][c]) > std::abs(rows[best][c])) best = r;
        if (std::abs(rows[best][c]) < 1e-9) continue;
        std::swap(rows[rank], rows[best]);
        const double d = rows[rank][c];
        for (double& a : rows[rank]) a /= d;
        for (size_t r = 0; r < rows.size(); ++r) {
          if (r == rank || rows[r][c] == 0) continue;
          const double f = rows[r][c];
          for (size_t k = 0; k < slots.size(); ++k) rows[r][k] -= f * rows[rank][k];
        }
        pivotOf[c] = int(rank++);
      }
      NodeRelation node;
      node.slots = uint32_t(slots.size());
      std::vector<size_t> freeColumns;
      for (size_t c = 0; c < slots.size(); ++c)
        if (pivotOf[c] < 0) freeColumns.push_back(c);
      node.fields = uint32_t(freeColumns.size());
      node.coefficients.assign(size_t(node.slots) * node.fields, 0);
      bool integral = node.fields > 0;
      for (size_t f = 0; f < freeColumns.size(); ++f)
        for (size_t c = 0; c < slots.size(); ++c) {
          const double value = c == freeColumns[f] ? 1.0 : pivotOf[c] >= 0 ? -rows[size_t(pivotOf[c])][freeColumns[f]] : 0.0;
          const double rounded = std::round(value);
          if (std::abs(value - rounded) > 1e-9 || std::abs(rounded) > 4) integral = false;
          node.coefficients[c * node.fields + f] = int8_t(rounded);
        }
      // The pads of the end units must be plain fields (one coefficient 1): pointwise pairs.
      for (size_t k = 0; k < slots.size(); ++k) {
        const bool corner = owner[(slots[k].q + 1) % 4] != slots[k].x && owner[(slots[k].q + 3) % 4] != slots[k].x;
        node.summed.push_back(corner ? 1 : 0);
        if (corner) continue;
        int ones = 0, others = 0;
        for (size_t f = 0; f < node.fields; ++f) {
          const int8_t c = node.coefficients[k * node.fields + f];
          ones += c == 1, others += c != 0 && c != 1;
        }
        if (ones != 1 || others != 0) integral = false;
      }
      if (!integral) {
        ++R.nodeRelationsSkipped;
        continue;
      }
      for (const Slot& slot : slots) {
        // A covered texel of the slot's own patch to continue its map from: in the owned quadrant
        // next to q (mirror image across the cut), or the corner's own quadrant for a corner square.
        uint32_t fromQ = around[slot.x].theta;
        for (const uint32_t q : {(slot.q + 1) % 4, (slot.q + 3) % 4})
          if (owner[q] == slot.x) fromQ = q;
        for (uint32_t leaf = 0; leaf < unit; ++leaf) {
          uint32_t ax = 0, ay = 0;
          for (uint32_t b = 0; (1u << (2 * b)) < unit; ++b) {
            ax |= ((leaf >> (2 * b)) & 1u) << b;
            ay |= ((leaf >> (2 * b + 1)) & 1u) << b;
          }
          double cx = 0, cy = 0, fx = 0, fy = 0;
          cellOf(slot.q, ax, ay, cx, cy);
          cellOf(fromQ, ax, ay, fx, fy);
          const NodeTexel t{texelAt(slot.x, cx, cy), texelAt(owner[slot.q], cx, cy), texelAt(slot.x, fx, fy)};
          RA_CHECK_EQ(groups.find(t.texel), groups.find(t.base));  // the copies agree (atlas_bake.h)
          node.texels.push_back(t);
        }
      }
      atlas.nodes.push_back(std::move(node));
      ++R.nodeRelations;
    }
  }
  for (const Cut& cut : atlas.cuts) R.copies += uint32_t(cut.copies.size()), R.pads += uint32_t(cut.pads.size());

  atlas.cornerUvs.reserve(3 * maps.triangles.size());
  atlas.cornerNormals.reserve(3 * maps.triangles.size());
  for (uint32_t t = 0; t < maps.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      atlas.cornerUvs.push_back(localUv[maps.triangles[t][k]]);
      atlas.cornerNormals.push_back(normals[atlas.triangles[t][k]]);
    }
  if (report) *report = R;
  RA_CHECK_EQ(atlas.validate(), std::string());
  return atlas;
}


}  // namespace rectatlas::bake
