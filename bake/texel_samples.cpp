// Texel sample points by point location in each patch's UV triangulation (texel_samples.h). Each
// triangle is rasterized over the integer texel centres of its UV bounding box clipped to its patch
// rectangle: that is a uniform grid over the triangles with one cell per texel, so the cost is the
// patch area plus the triangle count, and every texel centre is tested against exactly the
// triangles that can hold it. Barycentrics are computed in double.
#include "rectatlas/bake/texel_samples.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rectatlas/bake/five_turn_nodes.h"
#include "rectatlas/core/check.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::bake {

namespace {

// UV (texel units) to 3D Jacobian of triangle t: columns d/du, d/dv.
bool jacobianOf(const BakeAtlas& atlas, uint32_t t, glm::dvec3& du, glm::dvec3& dv) {
  const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
  const auto& tri = atlas.triangles[t];
  const glm::dvec3 p0(atlas.positions[tri[0]]), p1(atlas.positions[tri[1]]), p2(atlas.positions[tri[2]]);
  const glm::dvec2 e1 = b - a, e2 = c - a;
  const double det = e1.x * e2.y - e1.y * e2.x;
  if (std::abs(det) < 1e-12) return false;
  const glm::dvec3 d1 = p1 - p0, d2 = p2 - p0;
  du = (d1 * e2.y - d2 * e1.y) / det;
  dv = (d2 * e1.x - d1 * e2.x) / det;
  return true;
}

}  // namespace

TexelSamples computeTexelSamples(const BakeAtlas& atlas) {
  RA_CHECK_EQ(atlas.validate(), std::string());
  const uint32_t n = atlas.texelCount();
  TexelSamples s;
  s.width = atlas.width;
  s.height = atlas.height;
  s.role.assign(n, TexelRole::kEmpty);
  s.source.resize(n);
  std::iota(s.source.begin(), s.source.end(), 0u);
  s.triangle.assign(n, kNoTriangle);
  s.barycentric.assign(n, glm::vec3(0));
  s.position.assign(n, glm::vec3(0));
  s.normal.assign(n, glm::vec3(0));

  // A centre this far (in texels) outside a triangle still counts as on it: UVs of patch
  // boundaries are integers, but computed ones carry rounding.
  constexpr double kInside = 1e-4;
  std::vector<double> depth(n, -1e300);  // min barycentric x 2 area / edge scale of the best hit
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const uint32_t p = atlas.trianglePatch[t];
    if (p == kNoPatch) continue;
    const PatchRect& r = atlas.patches[p];
    const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
    const double area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (std::abs(area2) < 1e-12) continue;  // degenerate in UV: holds no texel centre
    const double lo[2] = {std::max(double(r.x), std::ceil(std::min({a.x, b.x, c.x}) - kInside)),
                          std::max(double(r.y), std::ceil(std::min({a.y, b.y, c.y}) - kInside))};
    const double hi[2] = {std::min(double(r.x + r.w - 1), std::floor(std::max({a.x, b.x, c.x}) + kInside)),
                          std::min(double(r.y + r.h - 1), std::floor(std::max({a.y, b.y, c.y}) + kInside))};
    // Edge lengths turn barycentrics into distances in texels for the tolerance.
    const double la = glm::length(c - b), lb = glm::length(a - c), lc = glm::length(b - a);
    for (double y = lo[1]; y <= hi[1]; y += 1) {
      for (double x = lo[0]; x <= hi[0]; x += 1) {
        const glm::dvec2 q(x, y);
        const double wa = ((b.x - q.x) * (c.y - q.y) - (c.x - q.x) * (b.y - q.y)) / area2;
        const double wb = ((c.x - q.x) * (a.y - q.y) - (a.x - q.x) * (c.y - q.y)) / area2;
        const double wc = 1.0 - wa - wb;
        // Signed distance to each edge, in texels: w * 2 area / edge length.
        const double d = std::min({wa * std::abs(area2) / la, wb * std::abs(area2) / lb,
                                   wc * std::abs(area2) / lc});
        if (d < -kInside) continue;
        const uint32_t texel = atlas.texelIndex(uint32_t(x), uint32_t(y));
        if (d <= depth[texel]) continue;
        depth[texel] = d;
        s.triangle[texel] = t;
        s.barycentric[texel] = glm::vec3(float(wa), float(wb), float(wc));
      }
    }
  }

  for (uint32_t texel = 0; texel < n; ++texel) {
    const uint32_t t = s.triangle[texel];
    if (t == kNoTriangle) continue;
    const glm::dvec3 w(s.barycentric[texel]);
    const auto& tri = atlas.triangles[t];
    const glm::dvec3 pos = w.x * glm::dvec3(atlas.positions[tri[0]]) + w.y * glm::dvec3(atlas.positions[tri[1]]) +
                           w.z * glm::dvec3(atlas.positions[tri[2]]);
    const glm::dvec3 nrm = w.x * glm::dvec3(atlas.cornerNormals[3 * t]) +
                           w.y * glm::dvec3(atlas.cornerNormals[3 * t + 1]) +
                           w.z * glm::dvec3(atlas.cornerNormals[3 * t + 2]);
    const double len = glm::length(nrm);
    s.position[texel] = glm::vec3(pos);
    s.normal[texel] = len > 0 ? glm::vec3(nrm / len) : glm::vec3(atlas.cornerNormals[3 * t]);
  }
  markTexelRelations(atlas, s);
  return s;
}

void markTexelRelations(const BakeAtlas& atlas, TexelSamples& s) {
  const uint32_t n = atlas.texelCount();
  RA_CHECK(s.width == atlas.width && s.height == atlas.height && s.triangle.size() == n && s.role.size() == n &&
           s.source.size() == n);
  s.covered = 0;
  s.bakeList.clear();
  s.midpoints.clear();
  for (uint32_t texel = 0; texel < n; ++texel) {
    s.source[texel] = texel;
    s.role[texel] = s.triangle[texel] == kNoTriangle ? TexelRole::kEmpty : TexelRole::kBaked;
    s.covered += s.role[texel] == TexelRole::kBaked;
  }

  // Copies: one value per group of copies, computed at its smallest covered texel.
  core::UnionFind sets(n);
  for (const Cut& cut : atlas.cuts)
    for (const TexelCopy& copy : cut.copies) sets.unite(copy.a, copy.b);
  std::vector<uint32_t> groupSource(n, kNoTriangle);
  for (uint32_t texel = 0; texel < n; ++texel) {
    const uint32_t root = sets.find(texel);
    if (s.role[texel] != TexelRole::kEmpty && groupSource[root] == kNoTriangle) groupSource[root] = texel;
  }
  for (uint32_t texel = 0; texel < n; ++texel) {
    const uint32_t src = groupSource[sets.find(texel)];
    if (src == kNoTriangle || src == texel) continue;
    s.source[texel] = src;
    if (s.role[texel] == TexelRole::kEmpty) ++s.covered;  // a copy of a covered point is covered
    s.role[texel] = TexelRole::kCopy;
  }
  for (const Cut& cut : atlas.cuts)
    for (const TexelMidpoint& m : cut.midpoints) {
      if (s.role[m.texel] == TexelRole::kEmpty) ++s.covered;
      s.role[m.texel] = TexelRole::kMidpoint;
      s.midpoints.push_back(m);
    }
  for (uint32_t texel = 0; texel < n; ++texel)
    if (s.role[texel] == TexelRole::kBaked) s.bakeList.push_back(texel);

  // Pads: the continued points (texel_samples.h).
  s.padUnit = atlas.mipLevel == 0 ? 0 : 1u << (2 * (atlas.mipLevel - 1));
  s.pads.clear();
  s.padTriangle.clear(), s.padPosition.clear(), s.padNormal.clear();
  for (const Cut& cut : atlas.cuts) s.pads.insert(s.pads.end(), cut.pads.begin(), cut.pads.end());
  s.nodes = atlas.nodes;
  s.nodeTriangle.clear(), s.nodePosition.clear(), s.nodeNormal.clear();
  s.fiveTurn.clear(), s.fiveTurnSkipped = 0, s.fiveTurnUnlisted = 0;
  if (s.pads.empty() && s.nodes.empty()) return;
  const auto centre = [&](uint32_t texel) { return glm::dvec2(texel % atlas.width, texel / atlas.width); };
  s.padTriangle.assign(2 * s.pads.size(), kNoTriangle);
  s.padPosition.assign(2 * s.pads.size(), glm::vec3(0));
  s.padNormal.assign(2 * s.pads.size(), glm::vec3(0));
  // The continued point of `pad`: its own patch's map extended affinely across the cut, from the
  // triangle that holds the foot of the pair on the cut (the midpoint of pad and `inside`, the
  // texel of the same arc position and layer inside the patch): the triangle beside the cut there,
  // whose lookups read the pad. The triangle holding `inside` itself can be another one near a node
  // (osd_catmark_nonman_edges' cut 0 beside its valence-3 node 413: the last column's inside
  // texels lie in the next triangles of the fan, whose maps continued across the cut missed the
  // other side's texels by 2 texels, 11 to 34 codes; the lookups on the cut there, in the
  // triangle beside it, were 3 codes off). The foot is searched among the triangles of inside's
  // patch around inside's triangle (two rings of vertices); not found: inside's triangle (counted
  // in padFeetMissed).
  std::vector<std::vector<uint32_t>> trianglesAt(atlas.positions.size());
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t)
    for (const uint32_t v : atlas.triangles[t]) trianglesAt[v].push_back(t);
  s.padFeetMissed = 0;
  std::vector<uint32_t> near;
  const auto holding = [&](uint32_t t, glm::dvec2 q, glm::dvec3& w) {
    const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
    const double area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (std::abs(area2) < 1e-12) return -1e300;
    w.x = ((b.x - q.x) * (c.y - q.y) - (c.x - q.x) * (b.y - q.y)) / area2;
    w.y = ((c.x - q.x) * (a.y - q.y) - (a.x - q.x) * (c.y - q.y)) / area2;
    w.z = 1.0 - w.x - w.y;
    // Signed distance to the nearest edge, in texels (as the texel location's tolerance).
    return std::min({w.x * std::abs(area2) / glm::length(c - b), w.y * std::abs(area2) / glm::length(a - c),
                     w.z * std::abs(area2) / glm::length(b - a)});
  };
  const auto continued = [&](uint32_t pad, uint32_t inside, size_t slot) {
    const uint32_t t0 = s.triangle[inside];
    if (t0 == kNoTriangle) return;
    const uint32_t patch = atlas.trianglePatch[t0];
    const glm::dvec2 foot = 0.5 * (centre(pad) + centre(inside));
    uint32_t t = t0;
    glm::dvec3 w(0.0);
    double best = holding(t0, foot, w);
    glm::dvec3 bestW = w;
    if (best < -1e-4) {
      near.assign(1, t0);
      for (int ring = 0; ring < 2 && best < -1e-4; ++ring) {
        const std::vector<uint32_t> from = near;
        for (const uint32_t f : from)
          for (const uint32_t v : atlas.triangles[f])
            for (const uint32_t g : trianglesAt[v])
              if (atlas.trianglePatch[g] == patch && std::find(near.begin(), near.end(), g) == near.end()) {
                near.push_back(g);
                const double d = holding(g, foot, w);
                if (d > best) best = d, t = g, bestW = w;
              }
      }
    }
    glm::dvec3 du, dv;
    glm::dvec3 from(0.0);
    glm::dvec2 at = foot;
    if (best < -1e-4 || !jacobianOf(atlas, t, du, dv)) {
      ++s.padFeetMissed;
      t = t0;
      if (!jacobianOf(atlas, t, du, dv)) return;
      from = glm::dvec3(s.position[inside]);
      at = centre(inside);
    } else {
      const auto& tri = atlas.triangles[t];
      from = bestW.x * glm::dvec3(atlas.positions[tri[0]]) + bestW.y * glm::dvec3(atlas.positions[tri[1]]) +
             bestW.z * glm::dvec3(atlas.positions[tri[2]]);
    }
    const glm::dvec2 off = centre(pad) - at;
    s.padTriangle[slot] = t;
    s.padPosition[slot] = glm::vec3(from + du * off.x + dv * off.y);
    s.padNormal[slot] = s.normal[inside];
  };
  size_t p = 0;
  for (const Cut& cut : atlas.cuts)
    for (const TexelPad& pad : cut.pads) {
      continued(pad.padA, pad.inA, 2 * p);
      continued(pad.padB, pad.inB, 2 * p + 1);
      ++p;
    }
  // Node texels: the same continuation, from the node texel's `from` texel (atlas_bake.h).
  size_t count = 0;
  for (const NodeRelation& node : s.nodes) count += node.texels.size();
  s.nodeTriangle.assign(count, kNoTriangle);
  s.nodePosition.assign(count, glm::vec3(0));
  s.nodeNormal.assign(count, glm::vec3(0));
  size_t k = 0;
  for (const NodeRelation& node : s.nodes)
    for (const NodeTexel& t : node.texels) {
      const uint32_t tri = s.triangle[t.from];
      glm::dvec3 du, dv;
      if (tri != kNoTriangle && jacobianOf(atlas, tri, du, dv)) {
        const glm::dvec2 off = centre(t.texel) - centre(t.from);
        s.nodeTriangle[k] = tri;
        s.nodePosition[k] = glm::vec3(glm::dvec3(s.position[t.from]) + du * off.x + dv * off.y);
        s.nodeNormal[k] = s.normal[t.from];
      }
      ++k;
    }
  // Nodes of five quarter turns (five_turn_nodes.h): their pads are set above, their texels located.
  s.fiveTurn = findFiveTurnNodes(atlas, s, &s.fiveTurnSkipped, &s.fiveTurnUnlisted);
}

}  // namespace rectatlas::bake
