// BakeAtlas: validation, cut builders and the builders for meshes whose UVs come from elsewhere
// (texel_grid.h states the conventions; DESIGN.md "Texels sit on the patch grid").
#include "rectatlas/bake/texel_grid.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {

const char* toString(CutKind kind) {
  switch (kind) {
    case CutKind::kInvisibleX1: return "invisible x1";
    case CutKind::kInvisibleX2: return "invisible x2";
    case CutKind::kVisible: return "visible";
  }
  return "?";
}

namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::vector<uint32_t> runTexels(const BakeAtlas& atlas, const TexelRun& run) {
  std::vector<uint32_t> texels;
  for (uint32_t k = 0; k < run.count; ++k) {
    const int64_t i = int64_t(run.x0) + int64_t(run.dx) * k;
    const int64_t j = int64_t(run.y0) + int64_t(run.dy) * k;
    RA_CHECK(i >= 0 && j >= 0 && i < int64_t(atlas.width) && j < int64_t(atlas.height));
    texels.push_back(atlas.texelIndex(uint32_t(i), uint32_t(j)));
  }
  return texels;
}

}  // namespace

std::string BakeAtlas::validate() const {
  std::ostringstream s;
  const uint32_t nt = triangleCount();
  if (width == 0 || height == 0) return "atlas size is zero";
  if (cornerNormals.size() != 3 * size_t(nt) || cornerUvs.size() != 3 * size_t(nt) ||
      trianglePatch.size() != nt)
    return "per-corner or per-triangle arrays do not have 3 entries (1 for patches) per triangle";
  for (uint32_t v = 0; v < positions.size(); ++v)
    if (!finite(positions[v])) return (s << "vertex " << v << " is not finite", s.str());
  for (uint32_t p = 0; p < patches.size(); ++p) {
    const PatchRect& r = patches[p];
    if (r.w == 0 || r.h == 0 || uint64_t(r.x) + r.w > width || uint64_t(r.y) + r.h > height)
      return (s << "patch " << p << " rectangle is empty or leaves the image", s.str());
  }
  constexpr float kSlack = 1e-3f;
  for (uint32_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      if (triangles[t][k] >= positions.size())
        return (s << "triangle " << t << " corner " << k << " vertex index out of range", s.str());
      const glm::vec3 n = cornerNormals[3 * t + k];
      if (!finite(n) || std::abs(glm::length(n) - 1.0f) > 1e-3f)
        return (s << "triangle " << t << " corner " << k << " normal is not unit length", s.str());
    }
    const uint32_t p = trianglePatch[t];
    if (p == kNoPatch) continue;
    if (p >= patches.size()) return (s << "triangle " << t << " patch id out of range", s.str());
    const PatchRect& r = patches[p];
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = cornerUvs[3 * t + k];
      if (!(uv.x >= float(r.x) - kSlack && uv.x <= float(r.x + r.w - 1) + kSlack &&
            uv.y >= float(r.y) - kSlack && uv.y <= float(r.y + r.h - 1) + kSlack))
        return (s << "triangle " << t << " corner " << k << " uv (" << uv.x << ", " << uv.y
                  << ") is outside patch " << p << "'s texel centres",
                s.str());
    }
  }
  const auto inPatch = [&](uint32_t texel, uint32_t p) {
    return p < patches.size() && texel < texelCount() &&
           patches[p].contains(texel % width, texel / width);
  };
  const auto adjacent = [&](uint32_t a, uint32_t b) {
    const int64_t di = int64_t(a % width) - int64_t(b % width);
    const int64_t dj = int64_t(a / width) - int64_t(b / width);
    return std::abs(di) + std::abs(dj) == 1;
  };
  for (uint32_t c = 0; c < cuts.size(); ++c) {
    const Cut& cut = cuts[c];
    for (const TexelCopy& copy : cut.copies)
      if (!inPatch(copy.a, cut.patchA) || !inPatch(copy.b, cut.patchB))
        return (s << "cut " << c << " copy (" << copy.a << ", " << copy.b
                  << ") is not inside its patches",
                s.str());
    for (const TexelMidpoint& m : cut.midpoints)
      if (!inPatch(m.texel, cut.patchB) || !adjacent(m.texel, m.a) || !adjacent(m.texel, m.b) ||
          m.a == m.b)
        return (s << "cut " << c << " midpoint texel " << m.texel
                  << " is not between two adjacent texels of the fine patch",
                s.str());
    if (!cut.pads.empty()) {
      const size_t unit = mipLevel == 0 ? 0 : size_t(1) << (2 * (mipLevel - 1));
      if (cut.kind != CutKind::kInvisibleX1 || unit == 0 || cut.pads.size() % unit != 0)
        return (s << "cut " << c << " lists pads but is not a x1 cut at MIP level >= 1 with whole units of 4^(l-1)",
                s.str());
      for (const TexelPad& pad : cut.pads)
        if (!inPatch(pad.padA, cut.patchA) || !inPatch(pad.inA, cut.patchA) || !inPatch(pad.padB, cut.patchB) ||
            !inPatch(pad.inB, cut.patchB))
          return (s << "cut " << c << " pad (" << pad.padA << ", " << pad.inB << ", " << pad.padB << ", " << pad.inA
                    << ") is not inside its patches",
                  s.str());
    }
    if (cut.kind != CutKind::kInvisibleX2 && !cut.midpoints.empty())
      return (s << "cut " << c << " has midpoints but is not a x2 cut", s.str());
  }
  const size_t unit = mipLevel == 0 ? 0 : size_t(1) << (2 * (mipLevel - 1));
  for (uint32_t k = 0; k < nodes.size(); ++k) {
    const NodeRelation& node = nodes[k];
    if (unit == 0) return (s << "node relation " << k << " at MIP level 0", s.str());
    if (node.coefficients.size() != size_t(node.slots) * node.fields || node.texels.size() != node.slots * unit ||
        node.summed.size() != node.slots)
      return (s << "node relation " << k << " does not have slots x fields coefficients and slots x 4^(l-1) texels",
              s.str());
    for (const int8_t c : node.coefficients)
      if (c < -4 || c > 4) return (s << "node relation " << k << " has a coefficient outside -4..4", s.str());
    for (const NodeTexel& t : node.texels)
      if (t.texel >= texelCount() || t.base >= texelCount() || t.from >= texelCount() || t.texel == t.base)
        return (s << "node relation " << k << " texel (" << t.texel << ", " << t.base << ", " << t.from
                  << ") is outside the image or its own base",
                s.str());
  }
  for (uint32_t k = 0; k < fiveTurnSites.size(); ++k) {
    const FiveTurnSite& site = fiveTurnSites[k];
    if (unit == 0 || !fiveTurnListed) return (s << "five-turn node " << k << " at MIP level 0 or not listed", s.str());
    if (site.corner >= patches.size()) return (s << "five-turn node " << k << " corner patch outside the patches", s.str());
    for (uint32_t i = 0; i < 3; ++i)
      if (site.cuts[i] >= cuts.size() || cuts[site.cuts[i]].kind != CutKind::kInvisibleX1 || (i > 0 && site.cuts[i - 1] >= site.cuts[i]))
        return (s << "five-turn node " << k << " cuts are not three ascending x1 cuts", s.str());
  }
  return "";
}

Cut makeX1Cut(const BakeAtlas& atlas, uint32_t patchA, TexelRun a, uint32_t patchB, TexelRun b) {
  RA_CHECK_EQ(a.count, b.count);
  const std::vector<uint32_t> ta = runTexels(atlas, a), tb = runTexels(atlas, b);
  Cut cut{CutKind::kInvisibleX1, patchA, patchB, {}, {}, {}};
  for (uint32_t k = 0; k < a.count; ++k) cut.copies.push_back({ta[k], tb[k]});
  return cut;
}

Cut makeX2Cut(const BakeAtlas& atlas, uint32_t coarsePatch, TexelRun coarse, uint32_t finePatch,
              TexelRun fine) {
  RA_CHECK_GE(coarse.count, 2u);
  RA_CHECK_EQ(fine.count, 2 * coarse.count - 1);
  const std::vector<uint32_t> tc = runTexels(atlas, coarse), tf = runTexels(atlas, fine);
  Cut cut{CutKind::kInvisibleX2, coarsePatch, finePatch, {}, {}, {}};
  for (uint32_t k = 0; k < coarse.count; ++k) cut.copies.push_back({tc[k], tf[2 * k]});
  for (uint32_t k = 0; k + 1 < coarse.count; ++k)
    cut.midpoints.push_back({tf[2 * k + 1], tf[2 * k], tf[2 * k + 2]});
  return cut;
}

std::vector<glm::vec3> vertexNormals(const std::vector<glm::vec3>& positions,
                                     const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
  for (const auto& t : triangles) {
    const glm::dvec3 p0(positions[t[0]]), p1(positions[t[1]]), p2(positions[t[2]]);
    const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);  // length = 2 x area: area weighting
    for (uint32_t v : t) sum[v] += n;
  }
  std::vector<glm::vec3> normals(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    const double len = glm::length(sum[v]);
    normals[v] = len > 0 ? glm::vec3(sum[v] / len) : glm::vec3(0, 0, 1);
  }
  return normals;
}

namespace {

// Triangulated soup with positions and smooth or given normals; uvOf(face, k) gives corner k's UV.
template <typename UvOf>
BakeAtlas triangulate(const core::PolygonSoup& soup, UvOf uvOf) {
  BakeAtlas atlas;
  atlas.positions.reserve(soup.positions.size());
  for (const core::Vec3d& p : soup.positions)
    atlas.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  std::vector<uint32_t> cornerOf;  // soup corner of each atlas corner
  for (uint32_t f = 0; f < soup.faceCount(); ++f) {
    const uint32_t first = soup.faceStart[f];
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k) {
      atlas.triangles.push_back({soup.corners[first], soup.corners[first + k], soup.corners[first + k + 1]});
      for (uint32_t c : {0u, k, k + 1}) {
        cornerOf.push_back(first + c);
        atlas.cornerUvs.push_back(uvOf(f, c));
      }
      atlas.trianglePatch.push_back(kNoPatch);
    }
  }
  const bool haveNormals = !soup.cornerNormals.empty();
  const std::vector<glm::vec3> smooth =
      haveNormals ? std::vector<glm::vec3>{} : vertexNormals(atlas.positions, atlas.triangles);
  atlas.cornerNormals.reserve(cornerOf.size());
  for (size_t c = 0; c < cornerOf.size(); ++c) {
    if (haveNormals) {
      const core::Vec3d n = soup.normals[soup.cornerNormals[cornerOf[c]]];
      const double len = core::norm(n);
      atlas.cornerNormals.push_back(len > 0 ? glm::vec3(float(n.x / len), float(n.y / len), float(n.z / len))
                                            : glm::vec3(0, 0, 1));
    } else {
      atlas.cornerNormals.push_back(smooth[atlas.triangles[c / 3][c % 3]]);
    }
  }
  return atlas;
}

}  // namespace

BakeAtlas atlasFromSoup(const core::PolygonSoup& soup, const AtlasDescription& description) {
  if (soup.cornerTexcoords.empty())
    throw core::InvalidInput(soup.source + ": the mesh has no texture coordinates to bake into");
  if (description.width == 0 || description.height == 0)
    throw core::InvalidInput(soup.source + ": atlas size is zero");
  const double w = description.width, h = description.height;
  BakeAtlas atlas = triangulate(soup, [&](uint32_t f, uint32_t k) {
    const core::Vec2d t = soup.texcoords[soup.cornerTexcoords[soup.faceStart[f] + k]];
    return glm::vec2(float(t.x * w - 0.5), float((1.0 - t.y) * h - 0.5));
  });
  atlas.width = description.width;
  atlas.height = description.height;
  atlas.patches = description.patches;
  if (atlas.patches.empty()) atlas.patches.push_back({0, 0, atlas.width, atlas.height});
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const glm::vec2 c = (atlas.cornerUvs[3 * t] + atlas.cornerUvs[3 * t + 1] + atlas.cornerUvs[3 * t + 2]) / 3.0f;
    for (uint32_t p = 0; p < atlas.patches.size(); ++p) {
      const PatchRect& r = atlas.patches[p];
      if (c.x >= float(r.x) - 0.5f && c.x <= float(r.x + r.w) - 0.5f && c.y >= float(r.y) - 0.5f &&
          c.y <= float(r.y + r.h) - 0.5f) {
        atlas.trianglePatch[t] = p;
        break;
      }
    }
  }
  atlas.cuts = description.cuts;
  atlas.mipLevel = description.mipLevel;
  atlas.nodes = description.nodes;
  atlas.fiveTurnSites = description.fiveTurnSites;
  atlas.fiveTurnListed = description.fiveTurnListed;
  return atlas;
}

BakeAtlas facePatchAtlas(const core::PolygonSoup& soup, uint32_t texelsPerSide) {
  if (texelsPerSide < 2) throw core::InvalidInput("face atlas: at least 2 texels per patch side");
  const uint32_t faces = soup.faceCount();
  const uint32_t columns = std::max(1u, uint32_t(std::ceil(std::sqrt(double(faces)))));
  const uint32_t rows = std::max(1u, (faces + columns - 1) / columns);
  const float m = float(texelsPerSide - 1);
  BakeAtlas atlas = triangulate(soup, [&](uint32_t f, uint32_t k) {
    const glm::vec2 origin(float((f % columns) * texelsPerSide), float((f / columns) * texelsPerSide));
    const uint32_t n = soup.degree(f);
    glm::vec2 local;
    if (n == 4) {
      // Corners 0..3 to the rectangle's corners counter-clockwise with v up (row down).
      constexpr float kQuad[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
      local = {kQuad[k][0], kQuad[k][1]};
    } else if (n == 3) {
      constexpr float kTri[3][2] = {{0, 1}, {1, 1}, {0, 0}};
      local = {kTri[k][0], kTri[k][1]};
    } else {
      const double a = 2.0 * std::numbers::pi * k / n - std::numbers::pi / 2;
      local = {float(0.5 + 0.5 * std::cos(a)), float(0.5 - 0.5 * std::sin(a))};
    }
    return origin + local * m;
  });
  atlas.width = columns * texelsPerSide;
  atlas.height = rows * texelsPerSide;
  for (uint32_t f = 0; f < faces; ++f)
    atlas.patches.push_back({(f % columns) * texelsPerSide, (f / columns) * texelsPerSide,
                             texelsPerSide, texelsPerSide});
  uint32_t t = 0;
  for (uint32_t f = 0; f < faces; ++f)
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k) atlas.trianglePatch[t++] = f;
  return atlas;
}

}  // namespace rectatlas::bake
