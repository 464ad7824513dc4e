// `rectatlas verify MESH [--atlas atlas.json] [--maps DIR] -o DIR` (issue 6; DESIGN.md
// "Verification of seam invisibility"; paper §4.3, §5, Fig. 13): bakes the analytic signal
// (render/analytic.h, the function the shader evaluates) into the atlas at 8 bits, runs the
// texture-space seam check (bake/seam_check.h) on it and on the maps of --maps, and renders cameras
// placed on seams of every kind (invisible x1, x2, visible, T-nodes) at 32, 256 and 1024 pixels per
// texel at every MIP level 0..l, plus one whole-object view at free MIP level, comparing the
// textured lookup with the analytic reference in a 2-pixel band around cuts and inside patches.
// Each kind's band measures only its own cuts: a band pixel whose nearest cut in texture space is
// of another kind (a visible cut beside an x1 camera's cut) is left out and counted
// (band_other_kind, render/verify_band.h).
//
// Invisible means band p99 <= interior p99 + 1/255 (render/seam_errors.h), chart by chart
// (render::judgeCharts): the band of chart c beside chart d against the larger of the two charts'
// interiors, each from the first of the camera's frames at the same level (this one, then lower
// magnifications) with 256 interior pixels of that chart that reach the band's texel phase (frame
// key "charts", per-chart figures "chart_figures"). A chart without one uses the larger of its
// triangles' render::bilinearErrorBound at the camera's point (keys chart_bound, other_bound: the
// error the bake's own filtering can make there, a sliver fan's stretched texels) and the frame's
// reference: its interior, or with fewer than 256 interior pixels of its own the smaller of the interior p99
// of the same camera's frame at the same level and the next lower magnification that has one (the
// same neighbourhood of the surface) and the median interior p99 of the frames at the same
// magnification and level (render::deferredReference; camera_reference_frames and
// pooled_reference_frames count which was smaller, ungated_frames the frames with neither;
// chart_reference_charts and frame_reference_charts which reference each verdict used).
// A camera that does not see its cut (a level-0 frame with no band: another sheet of the surface
// in front, assimp_yxa_axe_cage's x1 cuts at 32 px per texel) is moved (edgePlacements: a near
// plane just in front of the point, each face's normal, other edges of the same cut), per
// magnification, until one placement sees it; frames that no placement sees are "unseen": counted
// (kinds.*.unseen_frames, unseen_cameras), not judged and in no reference; moved_frames,
// moved_cameras and placements_retried count the moves, frames[].placement names the one used.
// Cuts come from the atlas
// description (--atlas, bake/atlas_json.h; its mesh entry is ignored: MESH is the mesh verified,
// and UVs that leave their patch rectangle are a failure, exit 2, not bad input); without it the whole image is one patch,
// seams are the mesh's UV discontinuities, and a seam counts as invisible x1 only when its two sides
// have equal texel length along texel-centre lines (then its texels are paired as copies), else as
// visible. Exit 0 when every invisible cut passes, 2 when one fails, 1 on bad input.
#include "cli/cmd_verify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>

#include "cli/commands.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"
#include "rectatlas/render/analytic.h"
#include "rectatlas/render/camera.h"
#include "rectatlas/render/context.h"
#include "rectatlas/render/image_diff.h"
#include "rectatlas/render/renderer.h"
#include "rectatlas/render/resources.h"
#include "rectatlas/render/seam_errors.h"
#include "rectatlas/render/texture.h"
#include "rectatlas/render/verify_band.h"
#include "rectatlas/render/vk_check.h"

namespace rectatlas::cli {

glm::vec3 analyticWave(const bake::BakeAtlas& atlas, float texelsPerPeriod) {
  std::vector<float> sizes;
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const std::array<uint32_t, 3>& v = atlas.triangles[t];
    const glm::vec2 a = atlas.cornerUvs[3 * t], b = atlas.cornerUvs[3 * t + 1], c = atlas.cornerUvs[3 * t + 2];
    const float uvArea = std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    const float area = glm::length(glm::cross(atlas.positions[v[1]] - atlas.positions[v[0]],
                                              atlas.positions[v[2]] - atlas.positions[v[0]]));
    if (uvArea > 0 && area > 0) sizes.push_back(std::sqrt(area / uvArea));
  }
  float texel = 1.0f;
  if (!sizes.empty()) {
    std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
    texel = sizes[sizes.size() / 2];
  }
  return glm::normalize(glm::vec3(1.0f, 0.8f, 0.6f)) * (6.2831853f / (std::max(texelsPerPeriod, 1e-3f) * texel));
}

bake::Image bakeAnalytic(const bake::BakeAtlas& atlas, const bake::TexelSamples& samples, glm::vec3 wave) {
  return bake::bakeSurfaceFunction(atlas, samples, 3, [wave](const glm::vec3& p, const glm::vec3&, float* out) {
    const glm::vec4 v = render::analyticSignal(p, wave);
    out[0] = v.x, out[1] = v.y, out[2] = v.z;
  });
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void parseSize(const std::string& text, uint32_t* w, uint32_t* h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') || a == 0 || b == 0 ||
      a > 32768 || b > 32768)
    throw core::InvalidInput("verify: --size '" + text + "' is not WxH with 1 <= W, H <= 32768");
  *w = a, *h = b;
}

// Triangles whose UVs leave their patch rectangle (a patch moved against the description): the
// rectangle is grown over them so the bake can go on, and the defect fails the verification.
uint32_t growPatchesOverTheirUvs(bake::BakeAtlas& atlas, std::string* first) {
  constexpr float kSlack = 1e-3f;
  uint32_t outside = 0;
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const uint32_t p = atlas.trianglePatch[t];
    if (p == bake::kNoPatch) continue;
    bake::PatchRect& r = atlas.patches[p];
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (int k = 0; k < 3; ++k) lo = glm::min(lo, atlas.cornerUvs[3 * t + k]), hi = glm::max(hi, atlas.cornerUvs[3 * t + k]);
    if (lo.x >= float(r.x) - kSlack && hi.x <= float(r.x + r.w - 1) + kSlack && lo.y >= float(r.y) - kSlack &&
        hi.y <= float(r.y + r.h - 1) + kSlack)
      continue;
    if (outside++ == 0 && first) {
      std::ostringstream s;
      s << "triangle " << t << " has UVs (" << lo.x << ", " << lo.y << ") .. (" << hi.x << ", " << hi.y
        << ") outside patch " << p << " (" << r.x << ", " << r.y << ", " << r.w << " x " << r.h << ")";
      *first = s.str();
    }
    const int64_t x0 = std::clamp<int64_t>(int64_t(std::floor(lo.x)), 0, atlas.width - 1);
    const int64_t y0 = std::clamp<int64_t>(int64_t(std::floor(lo.y)), 0, atlas.height - 1);
    const int64_t x1 = std::clamp<int64_t>(int64_t(std::ceil(hi.x)), 0, atlas.width - 1);
    const int64_t y1 = std::clamp<int64_t>(int64_t(std::ceil(hi.y)), 0, atlas.height - 1);
    const int64_t nx0 = std::min<int64_t>(r.x, x0), ny0 = std::min<int64_t>(r.y, y0);
    const int64_t nx1 = std::max<int64_t>(r.x + r.w - 1, x1), ny1 = std::max<int64_t>(r.y + r.h - 1, y1);
    r = {uint32_t(nx0), uint32_t(ny0), uint32_t(nx1 - nx0 + 1), uint32_t(ny1 - ny0 + 1)};
  }
  return outside;
}

// Without a description: seams with equal texel length on both sides whose end points sit on
// texel centres along one row or column are invisible x1 cuts, their texels paired as copies.
void inferX1Cuts(bake::BakeAtlas& atlas) {
  const std::vector<bake::SeamEdge> edges = bake::findSeamEdges(atlas);
  bake::Cut cut{bake::CutKind::kInvisibleX1, 0, 0, {}, {}, {}};
  std::set<std::pair<uint32_t, uint32_t>> seen;
  const auto onCentre = [](glm::vec2 uv) {
    return std::abs(uv.x - std::round(uv.x)) < 1e-3f && std::abs(uv.y - std::round(uv.y)) < 1e-3f;
  };
  for (const bake::SeamEdge& e : edges) {
    if (std::abs(e.texelsA - e.texelsB) > 1e-3f || !onCentre(e.uvA0) || !onCentre(e.uvA1) || !onCentre(e.uvB0) ||
        !onCentre(e.uvB1))
      continue;
    const glm::ivec2 a0(glm::round(e.uvA0)), a1(glm::round(e.uvA1)), b0(glm::round(e.uvB0)), b1(glm::round(e.uvB1));
    const glm::ivec2 da = a1 - a0, db = b1 - b0;
    if ((da.x != 0 && da.y != 0) || (db.x != 0 && db.y != 0)) continue;  // not along a row or column
    const int n = std::max(std::abs(da.x), std::abs(da.y));
    if (n != std::max(std::abs(db.x), std::abs(db.y)) || n == 0) continue;
    const glm::ivec2 sa = da / n, sb = db / n;
    for (int k = 0; k <= n; ++k) {
      const glm::ivec2 ta = a0 + k * sa, tb = b0 + k * sb;
      if (ta.x < 0 || ta.y < 0 || tb.x < 0 || tb.y < 0 || ta.x >= int(atlas.width) || tb.x >= int(atlas.width) ||
          ta.y >= int(atlas.height) || tb.y >= int(atlas.height))
        continue;
      const uint32_t ia = atlas.texelIndex(uint32_t(ta.x), uint32_t(ta.y));
      const uint32_t ib = atlas.texelIndex(uint32_t(tb.x), uint32_t(tb.y));
      if (ia != ib && seen.insert(std::minmax(ia, ib)).second) cut.copies.push_back({ia, ib});
    }
  }
  if (!cut.copies.empty()) atlas.cuts.push_back(std::move(cut));
}

// ---- cameras (issue 6 item 3) ----

enum class CameraKind : uint8_t { kX1, kX2, kVisible, kTNode, kWhole };
constexpr const char* kKindNames[] = {"x1", "x2", "visible", "t_node", "whole"};

render::BandCutKind bandKind(bake::CutKind k) {
  switch (k) {
    case bake::CutKind::kInvisibleX1: return render::BandCutKind::kX1;
    case bake::CutKind::kInvisibleX2: return render::BandCutKind::kX2;
    case bake::CutKind::kVisible: return render::BandCutKind::kVisible;
  }
  return render::BandCutKind::kVisible;
}

CameraKind cameraKind(bake::CutKind k) {
  switch (k) {
    case bake::CutKind::kInvisibleX1: return CameraKind::kX1;
    case bake::CutKind::kInvisibleX2: return CameraKind::kX2;
    case bake::CutKind::kVisible: return CameraKind::kVisible;
  }
  return CameraKind::kVisible;
}

// Where a camera looks from: an orthographic view of the point along -normal whose near plane
// lies nearMargin half-views in front of the point (the eye at twice that, the far plane 8
// half-views behind the point). A camera has one or more placements, tried in order per
// magnification until one sees its cut (cameraPlacements).
struct Placement {
  std::string name;
  glm::vec3 point{0.0f}, normal{0.0f, 0.0f, 1.0f}, up{0.0f, 1.0f, 0.0f};
  float nearMargin = 8.0f;
};

struct SeamPoint {
  CameraKind kind = CameraKind::kVisible;
  bool gated = false;        // an invisible cut (or a T-node of invisible cuts only)
  std::string name;
  glm::vec3 point{0.0f}, normal{0.0f, 0.0f, 1.0f}, up{0.0f, 1.0f, 0.0f};
  std::vector<Placement> placements;  // [0]: point, normal, up above; then the fallbacks
  // A T-node camera at MIP level l >= 1: the node's UV on each of its charts, whose footprint
  // (2^(j+1) level-0 texels at level j) is left out of the band (BandOptions::corners).
  std::vector<std::pair<uint32_t, glm::vec2>> nodeUvs;
  float texelWorld = 0.0f;   // world length of one level-0 texel (the finer side)
  std::vector<uint32_t> charts;  // the charts whose cuts the camera is about (the band's)
  std::vector<uint32_t> triangles;  // at the point (its edge's two, the node's): the charts' error bounds
  uint32_t bandKinds = render::kAllBandKinds;  // the band keeps pixels whose nearest cut is of these kinds
  nlohmann::json where;      // edge or vertex, for the report
};

glm::vec3 triangleNormal(const bake::BakeAtlas& atlas, uint32_t t) {
  const glm::vec3 a = atlas.positions[atlas.triangles[t][0]], b = atlas.positions[atlas.triangles[t][1]],
                  c = atlas.positions[atlas.triangles[t][2]];
  return glm::cross(b - a, c - a);  // length = 2 x area
}

// World length of a texel: sqrt(3D area / UV area) of the triangle (its UV Jacobian's scale).
float texelWorldSize(const bake::BakeAtlas& atlas, uint32_t t) {
  const glm::vec2 a = atlas.cornerUvs[3 * t], b = atlas.cornerUvs[3 * t + 1], c = atlas.cornerUvs[3 * t + 2];
  const float uvArea = std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
  const float area = glm::length(triangleNormal(atlas, t));
  return uvArea > 0 ? std::sqrt(area / uvArea) : 0.0f;
}

glm::vec3 perpendicularUp(glm::vec3 normal, glm::vec3 along) {
  glm::vec3 up = along - glm::dot(along, normal) * normal;
  if (glm::length(up) < 1e-6f) up = std::abs(normal.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  up -= glm::dot(up, normal) * normal;
  return glm::normalize(up);
}

// A unit normal of the seam edge: the mean of its two faces' unit normals (faceA / faceB: that
// face's alone); false when it is undefined (a degenerate face, two opposite faces).
bool edgeNormal(const bake::BakeAtlas& atlas, const bake::SeamEdge& edge, int which, glm::vec3* out) {
  const glm::vec3 na = triangleNormal(atlas, edge.triangleA), nb = triangleNormal(atlas, edge.triangleB);
  if (!(glm::length(na) > 0.0f) || !(glm::length(nb) > 0.0f)) {
    const glm::vec3 n = glm::length(na) > 0.0f ? na : nb;
    if (which != 0 || !(glm::length(n) > 0.0f)) return false;
    *out = glm::normalize(n);
    return true;
  }
  const glm::vec3 n = which == 0 ? glm::normalize(na) + glm::normalize(nb) : which == 1 ? na : nb;
  if (glm::length(n) < 1e-6f) return false;
  *out = glm::normalize(n);
  return true;
}

// The placements of a camera on seam edge `e` (issue 7), in the order they are tried:
//  0 "mid": the edge's midpoint along the mean normal of its two faces, near plane 8 half-views in
//    front (what every camera had before; most see their cut from there);
//  1 "near": the same view with the near plane 2 half-views in front of the point, so that a
//    surface farther in front no longer occludes it (assimp_yxa_axe_cage's x1 cuts at 32 px per
//    texel, where the eye 16 half-views out sat behind another sheet of the cage);
//  2, 3 "face_a", "face_b": along one face's normal, near as 1, when the other face is front-facing
//    from there too (a fold whose mean normal grazes one side);
//  4, 5 "edge V0-V1": the midpoints of the two longest other edges of the same cut, mean normal,
//    near as 1 (another neighbourhood when the first one is hidden whatever the direction).
// The orthographic view does not depend on the eye's distance, only what the near plane clips.
std::vector<Placement> edgePlacements(const bake::BakeAtlas& atlas, const std::vector<bake::SeamEdge>& edges,
                                      const std::vector<size_t>& sameKindByLength, size_t e) {
  std::vector<Placement> out;
  const auto add = [&](const bake::SeamEdge& edge, int which, const std::string& name, float margin) {
    glm::vec3 n;
    if (!edgeNormal(atlas, edge, which, &n)) return;
    if (which != 0) {  // back-face aware: both faces must face the eye; not the mean's view again
      const glm::vec3 na = glm::normalize(triangleNormal(atlas, edge.triangleA));
      const glm::vec3 nb = glm::normalize(triangleNormal(atlas, edge.triangleB));
      if (glm::dot(na, n) < 0.1f || glm::dot(nb, n) < 0.1f || glm::dot(na, nb) > 0.999f) return;
    }
    const glm::vec3 a = atlas.positions[edge.v0], b = atlas.positions[edge.v1];
    out.push_back({name, 0.5f * (a + b), n, perpendicularUp(n, b - a), margin});
  };
  const bake::SeamEdge& edge = edges[e];
  add(edge, 0, "mid", 8.0f);
  if (out.empty()) {  // no normal at all: the first face's plane, as before
    glm::vec3 n = triangleNormal(atlas, edge.triangleA);
    n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0.0f, 0.0f, 1.0f);
    const glm::vec3 a = atlas.positions[edge.v0], b = atlas.positions[edge.v1];
    out.push_back({"mid", 0.5f * (a + b), n, perpendicularUp(n, b - a), 8.0f});
  }
  add(edge, 0, "near", 2.0f);
  add(edge, 1, "face_a", 2.0f);
  add(edge, 2, "face_b", 2.0f);
  if (edge.cut >= 0) {
    int others = 0;
    for (size_t f : sameKindByLength) {
      if (others == 2) break;
      if (f == e || edges[f].cut != edge.cut) continue;
      ++others;
      add(edges[f], 0, "edge " + std::to_string(edges[f].v0) + "-" + std::to_string(edges[f].v1), 2.0f);
    }
  }
  return out;
}

// Whether one of the four level-0 texels around the node's UV on one of its triangles is a texel
// of a NodeRelation (atlas_bake.h "Padding at nodes": every level exact there; as the seam check's
// gateRelatedNodes decides it, bake/seam_check.cpp).
bool atNodeRelation(const bake::BakeAtlas& atlas, const std::vector<uint32_t>& weld, uint32_t v,
                    const std::vector<uint32_t>& triangles) {
  if (atlas.nodes.empty()) return false;
  std::set<uint32_t> nodeTexels;
  for (const bake::NodeRelation& node : atlas.nodes)
    for (const bake::NodeTexel& t : node.texels) nodeTexels.insert(t.texel);
  for (uint32_t t : triangles)
    for (int k = 0; k < 3; ++k) {
      if (weld[atlas.triangles[t][k]] != v) continue;
      const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
      const float x0 = std::floor(uv.x), y0 = std::floor(uv.y);
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const float x = x0 + float(dx), y = y0 + float(dy);
          if (x < 0 || y < 0 || x >= float(atlas.width) || y >= float(atlas.height)) continue;
          if (nodeTexels.count(atlas.texelIndex(uint32_t(x), uint32_t(y)))) return true;
        }
    }
  return false;
}

std::vector<SeamPoint> placeCameras(const bake::BakeAtlas& atlas, const std::vector<bake::SeamEdge>& edges,
                                    const std::vector<uint32_t>& charts, uint32_t perKind, uint32_t mipLevel) {
  std::vector<SeamPoint> points;
  // Edges: the longest of each kind, distinct cuts first.
  for (bake::CutKind kind : {bake::CutKind::kInvisibleX1, bake::CutKind::kInvisibleX2, bake::CutKind::kVisible}) {
    std::vector<size_t> order;
    for (size_t e = 0; e < edges.size(); ++e)
      if (edges[e].kind == kind) order.push_back(e);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return edges[a].length3d > edges[b].length3d; });
    std::vector<size_t> chosen;
    std::set<int32_t> cutsUsed;
    for (size_t e : order)
      if (chosen.size() < perKind && (edges[e].cut < 0 || cutsUsed.insert(edges[e].cut).second)) chosen.push_back(e);
    for (size_t e : order)
      if (chosen.size() < perKind && std::find(chosen.begin(), chosen.end(), e) == chosen.end()) chosen.push_back(e);
    for (size_t e : chosen) {
      const bake::SeamEdge& edge = edges[e];
      SeamPoint p;
      p.kind = cameraKind(kind);
      p.gated = kind != bake::CutKind::kVisible;
      p.bandKinds = render::bandKindBit(bandKind(kind));  // its own kind's cuts only (issue 6)
      p.name = std::string(kKindNames[size_t(p.kind)]) + "_" + std::to_string(points.size());
      p.placements = edgePlacements(atlas, edges, order, e);
      p.point = p.placements[0].point, p.normal = p.placements[0].normal, p.up = p.placements[0].up;
      const float sa = texelWorldSize(atlas, edge.triangleA), sb = texelWorldSize(atlas, edge.triangleB);
      p.texelWorld = sa > 0 && sb > 0 ? std::min(sa, sb) : std::max(sa, sb);
      p.charts = {charts[edge.triangleA], charts[edge.triangleB]};
      p.triangles = {edge.triangleA, edge.triangleB};
      p.where = {{"edge", {edge.v0, edge.v1}}, {"cut", edge.cut}, {"length", edge.length3d},
                 {"texels_a", edge.texelsA}, {"texels_b", edge.texelsB}};
      if (p.texelWorld > 0) points.push_back(p);
    }
  }
  // T-nodes: seam vertices where three or more charts meet; most charts first, then vertex id.
  std::map<std::array<float, 3>, uint32_t> weldOf;
  std::vector<uint32_t> weld(atlas.positions.size());
  for (uint32_t v = 0; v < atlas.positions.size(); ++v) {
    const glm::vec3 q = atlas.positions[v];
    weld[v] = weldOf.emplace(std::array<float, 3>{q.x, q.y, q.z}, v).first->second;
  }
  std::map<uint32_t, std::set<uint32_t>> chartsAt;  // seam vertex -> charts
  std::map<uint32_t, bool> allInvisible;
  for (const bake::SeamEdge& e : edges)
    for (uint32_t v : {e.v0, e.v1}) {
      chartsAt[v];
      auto [it, fresh] = allInvisible.emplace(v, true);
      (void)fresh;
      it->second = it->second && e.kind != bake::CutKind::kVisible;
    }
  std::map<uint32_t, std::vector<uint32_t>> trianglesAt;
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t)
    for (uint32_t v : atlas.triangles[t]) {
      const auto it = chartsAt.find(weld[v]);
      if (it == chartsAt.end()) continue;
      it->second.insert(charts[t]);
      trianglesAt[weld[v]].push_back(t);
    }
  // A non-manifold edge (three or more triangles on one welded edge) of two or more charts: the
  // seam check pairs only the triangles of one mesh edge (bake::findSeamEdges), so the seams to the others
  // have no kind; like every seam without relations they count as visible, and a node on one is
  // not known to be of invisible cuts only (osd_catmark_nonman_edges' vertex 205, where a fin's
  // chart meets an x1 cut, was gated as one).
  {
    std::map<std::pair<uint32_t, uint32_t>, std::set<uint32_t>> chartsOnEdge;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> trianglesOnEdge;
    for (uint32_t t = 0; t < atlas.triangleCount(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::pair<uint32_t, uint32_t> e =
            std::minmax(weld[atlas.triangles[t][k]], weld[atlas.triangles[t][(k + 1) % 3]]);
        ++trianglesOnEdge[e];
        chartsOnEdge[e].insert(charts[t]);
      }
    for (const auto& [e, count] : trianglesOnEdge)
      if (count >= 3 && chartsOnEdge[e].size() >= 2)
        for (uint32_t v : {e.first, e.second})
          if (const auto it = allInvisible.find(v); it != allInvisible.end()) it->second = false;
  }
  std::vector<std::pair<size_t, uint32_t>> nodes;  // (charts, vertex)
  for (const auto& [v, cs] : chartsAt)
    if (cs.size() >= 3) nodes.push_back({cs.size(), v});
  std::stable_sort(nodes.begin(), nodes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t k = 0; k < nodes.size() && k < perKind; ++k) {
    const uint32_t v = nodes[k].second;
    SeamPoint p;
    p.kind = CameraKind::kTNode;
    p.gated = allInvisible[v];
    // A node of invisible cuts only: the band of its invisible cuts (a visible cut in view is not its).
    if (allInvisible[v]) p.bandKinds = render::bandKindBit(render::BandCutKind::kX1) | render::bandKindBit(render::BandCutKind::kX2);
    p.name = "t_node_" + std::to_string(points.size());
    p.point = atlas.positions[v];
    glm::vec3 n(0.0f);
    float texel = 0;
    for (uint32_t t : trianglesAt[v]) {
      const glm::vec3 tn = triangleNormal(atlas, t);
      if (glm::length(tn) > 0) n += glm::normalize(tn);
      const float s = texelWorldSize(atlas, t);
      if (s > 0) texel = texel > 0 ? std::min(texel, s) : s;
    }
    if (glm::length(n) < 1e-6f || texel <= 0) continue;
    p.normal = glm::normalize(n);
    p.up = perpendicularUp(p.normal, glm::vec3(0, 1, 0));
    // The node along the mean normal of its faces, then the same view with the near plane 2
    // half-views in front (edgePlacements' "near").
    p.placements = {{"mid", p.point, p.normal, p.up, 8.0f}, {"near", p.point, p.normal, p.up, 2.0f}};
    p.texelWorld = texel;
    p.charts.assign(chartsAt[v].begin(), chartsAt[v].end());
    p.triangles = trianglesAt[v];
    if (mipLevel >= 1) {
      std::set<std::tuple<uint32_t, float, float>> seen;
      for (uint32_t t : trianglesAt[v])
        for (int c = 0; c < 3; ++c)
          if (weld[atlas.triangles[t][c]] == v) {
            const glm::vec2 uv = atlas.cornerUvs[3 * t + c];
            if (seen.insert({charts[t], uv.x, uv.y}).second) p.nodeUvs.push_back({charts[t], uv});
          }
    }
    p.where = {{"vertex", v}, {"charts", nodes[k].first}, {"invisible_cuts_only", allInvisible[v]},
               {"node_relation", atNodeRelation(atlas, weld, v, trianglesAt[v])}};
    points.push_back(p);
  }
  return points;
}

// The world step of one level-0 texel along u and v on triangle t (its affine map's Jacobian
// columns); false for a triangle of no UV area.
bool texelAxes(const bake::BakeAtlas& atlas, uint32_t t, glm::vec3* a, glm::vec3* b) {
  const glm::vec2 u0 = atlas.cornerUvs[3 * t], u1 = atlas.cornerUvs[3 * t + 1], u2 = atlas.cornerUvs[3 * t + 2];
  const glm::vec3 p0 = atlas.positions[atlas.triangles[t][0]], p1 = atlas.positions[atlas.triangles[t][1]],
                  p2 = atlas.positions[atlas.triangles[t][2]];
  const glm::vec2 d1 = u1 - u0, d2 = u2 - u0;
  const float det = d1.x * d2.y - d1.y * d2.x;
  if (!(std::abs(det) > 0.0f)) return false;
  const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
  // [e1 e2] = J [d1 d2], so J = [e1 e2] [d1 d2]^-1.
  *a = (e1 * d2.y - e2 * d1.y) / det;
  *b = (e2 * d1.x - e1 * d2.x) / det;
  return true;
}

// (chart, the largest render::bilinearErrorBound of its triangles at the point) at `level`.
std::vector<std::pair<uint32_t, double>> chartBounds(const bake::BakeAtlas& atlas, const std::vector<uint32_t>& charts,
                                                     const std::vector<uint32_t>& triangles, glm::vec3 wave,
                                                     uint32_t level) {
  std::map<uint32_t, double> byChart;
  for (uint32_t t : triangles) {
    glm::vec3 a, b;
    if (!texelAxes(atlas, t, &a, &b)) continue;
    double& bound = byChart.emplace(charts[t], 0.0).first->second;
    bound = std::max(bound, render::bilinearErrorBound(wave, a, b, level));
  }
  return {byChart.begin(), byChart.end()};
}

// ---- frame figures (render/verify_band.h) ----

using FrameFigures = render::BandFigures;

nlohmann::json statsJson(const render::ErrorStats& s) {
  return {{"count", s.count}, {"p99", s.p99}, {"max", s.max}, {"mean", s.mean}};
}

// Per-kind running maxima of the frame figures.
struct KindSummary {
  size_t cameras = 0, frames = 0, framesWithBand = 0, failedFrames = 0;
  size_t pooledFrames = 0, ungatedFrames = 0;  // frames without an interior of their own (below)
  size_t cameraReferenceFrames = 0;            // those whose camera's lower magnification was the smaller reference
  size_t chartReferenceCharts = 0;  // chart verdicts against the chart's own interior (render::judgeCharts)
  size_t frameReferenceCharts = 0;  // chart verdicts against the frame's reference (the chart has none)
  size_t bandOtherKind = 0;  // band pixels left out, their nearest cut of another kind (verify_band.h)
  size_t bandSameChart = 0;  // band pixels beside a seam inside one chart only (verify_band.h)
  // Placements (edgePlacements): frames seen from a fallback placement, cameras with such a frame,
  // level-0 renders that did not see the cut and led to the next placement, frames that no
  // placement saw (not judged) and cameras with such a frame.
  size_t movedFrames = 0, movedCameras = 0, placementsRetried = 0, unseenFrames = 0, unseenCameras = 0;
  size_t bandCorner = 0;    // band pixels left out in a node's footprint (T-nodes at l >= 1)
  size_t cornerFrames = 0;  // frames whose whole band lies there: not judged
  bool gated = false;
  double bandP99 = 0, bandMax = 0, interiorP99 = 0, interiorMax = 0, jumpP99 = 0, jumpMax = 0;
  double interiorDiffP99 = 0, interiorDiffMax = 0, seconds = 0;
  void add(const FrameFigures& f) {
    ++frames;
    if (f.band.count > 0) ++framesWithBand;
    bandOtherKind += f.bandOtherKind;
    bandSameChart += f.bandSameChart;
    bandCorner += f.bandCorner;
    bandP99 = std::max(bandP99, f.band.p99), bandMax = std::max(bandMax, f.band.max);
    interiorP99 = std::max(interiorP99, f.interior.p99), interiorMax = std::max(interiorMax, f.interior.max);
    jumpP99 = std::max(jumpP99, f.jump.p99), jumpMax = std::max(jumpMax, f.jump.max);
    interiorDiffP99 = std::max(interiorDiffP99, f.interiorDifference.p99);
    interiorDiffMax = std::max(interiorDiffMax, f.interiorDifference.max);
  }
};

nlohmann::json textureSpaceJson(const bake::KindCheck& k) {
  nlohmann::json levels = nlohmann::json::array();
  for (size_t l = 0; l < k.levels.size(); ++l)
    levels.push_back({{"level", l}, {"max", k.levels[l].max}, {"p99", k.levels[l].p99}, {"samples", k.levels[l].samples}});
  return {{"edges", k.edges}, {"samples", k.all.samples}, {"max", k.all.max}, {"p99", k.all.p99},
          {"unit", "8-bit codes"}, {"levels", levels}, {"passed", k.passed},
          {"corners", {{"samples", k.corners.samples}, {"max", k.corners.max}, {"p99", k.corners.p99}}}};
}

nlohmann::json seamCheckJson(const bake::SeamCheckReport& r) {
  return {{"passed", r.passed},
          {"levels", r.levels},
          {"first_failure", r.firstFailure},
          {"unmatched_cuts", r.unmatchedCuts},
          {"zero_length_cuts", r.zeroLengthCuts},
          {"crack_edges", r.crackEdges},
          {"cracks", {{"samples", r.cracks.samples}, {"max", r.cracks.max}, {"p99", r.cracks.p99}, {"unit", "8-bit codes"}}},
          {"x1", textureSpaceJson(r.kind(bake::CutKind::kInvisibleX1))},
          {"x2", textureSpaceJson(r.kind(bake::CutKind::kInvisibleX2))},
          {"visible", textureSpaceJson(r.kind(bake::CutKind::kVisible))}};
}

render::HostImage onBackground(const render::HostImage& image, const render::HostImage& patch) {
  render::HostImage out(image.width, image.height);
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x)
      out.set(x, y, patch.at(x, y).w > 0.5f ? glm::vec4(glm::vec3(image.at(x, y)), 1.0f) : glm::vec4(0.18f, 0.18f, 0.18f, 1.0f));
  return out;
}

bake::StoredTexels storedFrom(const std::vector<uint16_t>& codes, uint32_t w, uint32_t h, uint32_t channels) {
  bake::StoredTexels t{w, h, channels, {}};
  t.codes.reserve(codes.size());
  for (uint16_t c : codes) t.codes.push_back(uint8_t(std::min<uint16_t>(c, 255)));
  return t;
}

}  // namespace

int runVerify(const VerifyOptions& o) {
  using namespace render;
  if (o.outDir.empty()) throw core::InvalidInput("verify: give the output folder (-o DIR)");
  if (o.viewport < 16 || o.viewport > 4096) throw core::InvalidInput("verify: --viewport must be in 16..4096");
  if (o.pixelsPerTexel.empty()) throw core::InvalidInput("verify: --pixels-per-texel needs at least one value");
  for (uint32_t p : o.pixelsPerTexel)
    if (p == 0) throw core::InvalidInput("verify: --pixels-per-texel values must be positive");
  if (!(o.texelsPerPeriod >= 2.0f)) throw core::InvalidInput("verify: --texels-per-period must be at least 2");
  const auto tStart = Clock::now();

  // The atlas: the mesh's UVs plus the description (or the whole image as one patch).
  const core::PolygonSoup soup = core::readMesh(o.mesh);
  bake::AtlasDescription description;
  if (!o.atlas.empty()) {
    description = bake::readAtlasJson(o.atlas).description;
  } else {
    parseSize(o.size, &description.width, &description.height);
    description.mipLevel = o.mipLevel;
  }
  const uint32_t mipLevel = description.mipLevel;
  bake::BakeAtlas atlas = bake::atlasFromSoup(soup, description);
  std::string atlasProblem;
  const uint32_t outside = growPatchesOverTheirUvs(atlas, &atlasProblem);
  if (o.atlas.empty()) inferX1Cuts(atlas);
  if (const std::string problem = atlas.validate(); !problem.empty())
    throw core::InvalidInput(o.mesh + ": the atlas is not usable: " + problem);

  // Bake the analytic signal and store it at 8 bits, relations re-applied on the codes.
  const auto tBake = Clock::now();
  const bake::TexelSamples samples = bake::computeTexelSamples(atlas);
  const glm::vec3 wave = analyticWave(atlas, o.texelsPerPeriod);
  const bake::Image baked = bakeAnalytic(atlas, samples, wave);
  const bake::StoredTexels stored = storedFrom(bake::quantize(baked, 255, &samples), atlas.width, atlas.height, 3);
  const double bakeSeconds = secondsSince(tBake);

  // Texture space, on the analytic map and on every 8-bit PNG of --maps of the atlas's size.
  const auto tCheck = Clock::now();
  bake::SeamCheckOptions checkOptions;
  checkOptions.mipLevel = mipLevel;
  // At l >= 1 the padding square outside a patch corner has no partner (bake/atlas_bake.h): no
  // claim there, so corner footprints are reported apart, and a T-node camera's band leaves out
  // the same footprint around its node (BandOptions::corners; band_corner, corner_frames).
  checkOptions.excludeCorners = mipLevel >= 1;
  const bake::SeamCheckReport check = bake::checkSeams(atlas, stored, checkOptions);
  const double checkSeconds = secondsSince(tCheck);
  nlohmann::json report;
  report["mesh"] = o.mesh;
  report["atlas"] = o.atlas.empty() ? nlohmann::json() : nlohmann::json(o.atlas);
  report["width"] = atlas.width;
  report["height"] = atlas.height;
  report["mip_level"] = mipLevel;
  report["patches"] = atlas.patches.size();
  report["cuts"] = atlas.cuts.size();
  report["seam_edges"] = check.edges.size();
  report["uv_outside_patch_triangles"] = outside;
  if (outside > 0) report["atlas_problem"] = atlasProblem;
  report["analytic_wave"] = {wave.x, wave.y, wave.z};
  report["texture_space"] = seamCheckJson(check);
  bool passed = check.passed && outside == 0;
  std::string firstFailure = outside > 0 ? atlasProblem : check.firstFailure;
  if (!o.maps.empty()) {
    nlohmann::json maps = nlohmann::json::object();
    std::vector<std::filesystem::path> files;
    if (!std::filesystem::is_directory(o.maps)) throw core::InvalidInput("verify: --maps " + o.maps + " is not a folder");
    for (const auto& entry : std::filesystem::directory_iterator(o.maps))
      if (entry.path().extension() == ".png") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    // The bake's maps only (atlas.png is a picture of the layout). A tangent-space normal map
    // changes with the tangent frame across a cut: continuous after the shader's TBN, not as
    // texels, so it is checked only when the bake's report says object space.
    std::string normalSpace = "tangent";
    if (std::ifstream bakeReport(std::filesystem::path(o.maps) / "report.json"); bakeReport) {
      try {
        const nlohmann::json j = nlohmann::json::parse(bakeReport);
        if (j.contains("normal") && j["normal"].contains("space")) normalSpace = j["normal"]["space"].get<std::string>();
      } catch (const nlohmann::json::exception&) {
      }
    }
    for (const std::filesystem::path& file : files) {
      const std::string stem = file.stem().string();
      if (stem != "ao" && stem != "analytic" && stem != "normal") {
        maps[file.filename().string()] = {{"skipped", "not a baked map (ao, normal, analytic)"}};
        continue;
      }
      if (stem == "normal" && normalSpace != "object") {
        maps[file.filename().string()] = {{"skipped", "tangent-space normals differ across cuts by the frame"}};
        continue;
      }
      const bake::Image image = bake::readImage(file.string());
      if (image.width != atlas.width || image.height != atlas.height) {
        maps[file.filename().string()] = {{"skipped", "size differs from the atlas"}};
        continue;
      }
      std::vector<uint16_t> codes(image.pixels.size());
      for (size_t i = 0; i < codes.size(); ++i) codes[i] = uint16_t(std::lround(std::clamp(image.pixels[i], 0.0f, 1.0f) * 255.0f));
      const bake::SeamCheckReport r =
          bake::checkSeams(atlas, storedFrom(codes, image.width, image.height, image.channels), checkOptions);
      maps[file.filename().string()] = seamCheckJson(r);
      if (!r.passed && passed) firstFailure = file.filename().string() + ": " + r.firstFailure;
      passed = passed && r.passed;
    }
    report["maps"] = maps;
  }

  // Cameras.
  // UV charts numbered 0.. in triangle order: the patch ids of the renders.
  std::vector<uint32_t> charts = bake::uvCharts(atlas);
  {
    std::map<uint32_t, uint32_t> index;
    for (uint32_t& c : charts) c = index.emplace(c, uint32_t(index.size())).first->second;
  }
  const std::vector<SeamPoint> points = placeCameras(atlas, check.edges, charts, o.camerasPerKind, mipLevel);
  // Both sides of every classified seam edge in its chart's texture space: the kind of the cut
  // nearest to a band pixel (render/verify_band.h).
  render::CutSides cutSides(atlas.width, atlas.height);
  for (const bake::SeamEdge& e : check.edges) {
    cutSides.add(charts[e.triangleA], e.uvA0, e.uvA1, bandKind(e.kind));
    cutSides.add(charts[e.triangleB], e.uvB0, e.uvB1, bandKind(e.kind));
  }

  std::filesystem::create_directories(o.outDir);
  const std::filesystem::path dir(o.outDir);
  Context ctx;
  ContextOptions contextOptions;
  contextOptions.validation = o.validation;
  contextOptions.deviceName = o.device;
  std::string message;
  const Status status = createContext(ctx, contextOptions, &message);
  if (status != Status::Ok) {
    std::fprintf(stderr, "rectatlas: verify: %s\n", message.c_str());
    return kExitBadInput;
  }
  std::array<KindSummary, 5> kinds;
  nlohmann::json cameras = nlohmann::json::array();
  // A frame whose view is nearly all band (narrow patches around a T-node, high magnification)
  // has no interior of its own to compare with: once every camera has rendered, it is judged
  // against the smaller of its camera's next lower magnification at the same level (the same
  // neighbourhood) and the median interior p99 of the frames at the same magnification and level
  // (the bake's interior error elsewhere); render::deferredReference says why the smaller (a
  // stretched neighbourhood's interior let an artefact hide); with neither, ungated.
  constexpr size_t kMinInteriorPixels = 256;
  // Every camera frame, judged once all are rendered: chart by chart (render::judgeCharts) against
  // the interior of its own chart, the frame's reference for a chart without one.
  struct Judged {
    size_t camera = 0, frame = 0, kind = 0, point = 0;
    uint32_t ppt = 0, level = 0;
    bool gated = false;
    std::string name;
    FrameFigures figures;
  };
  std::vector<Judged> judged;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<double>> interiorByView;
  // (camera, level) -> (pixels per texel, interior p99) of its frames with an interior of their own.
  std::map<std::pair<size_t, uint32_t>, std::vector<std::pair<uint32_t, double>>> interiorOfCamera;
  double renderSeconds = 0;
  int exitCode = kExitOk;
  try {
    Renderer renderer = createRenderer(ctx);
    RenderTarget target = createRenderTarget(ctx, renderer, o.viewport, o.viewport);
    // The display mesh: one vertex per corner, texture-space UVs, the UV chart as the patch id.
    std::vector<MeshVertex> vertices;
    std::vector<uint32_t> indices;
    for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
      const uint32_t chart = charts[t];
      for (int k = 0; k < 3; ++k) {
        const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
        indices.push_back(uint32_t(vertices.size()));
        vertices.push_back({atlas.positions[atlas.triangles[t][k]],
                            glm::vec2((uv.x + 0.5f) / float(atlas.width), (uv.y + 0.5f) / float(atlas.height)), chart});
      }
    }
    GpuMesh mesh = uploadMesh(ctx, vertices, indices);
    // The stored texels and exactly the chain the texture-space check used (full, for free MIP).
    std::vector<HostImage> chain;
    for (const bake::StoredTexels& level : bake::mipChain8(stored, mipLevelCount(atlas.width, atlas.height))) {
      HostImage image(level.width, level.height, glm::vec4(1.0f));
      for (uint32_t j = 0; j < level.height; ++j)
        for (uint32_t i = 0; i < level.width; ++i)
          image.set(i, j, glm::vec4(level.at(i, j, 0) / 255.0f, level.at(i, j, 1) / 255.0f, level.at(i, j, 2) / 255.0f, 1.0f));
      chain.push_back(std::move(image));
    }
    Image texture = createTextureFromChain(ctx, chain, VK_FORMAT_R8G8B8A8_UNORM);
    const uint32_t levels = std::min<uint32_t>(mipLevel + 1, uint32_t(chain.size()));

    const auto renderOne = [&](const std::string& name, const DrawParams& params, const std::vector<uint32_t>& own,
                               float interiorFrom, uint32_t bandKinds, uint32_t level,
                               const std::vector<std::pair<uint32_t, glm::vec2>>& nodeUvs) {
      const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
      const auto t0 = Clock::now();
      ScalarImage error;
      BandOptions band;
      band.charts = own;
      band.bandPixels = 2.0f;
      band.interiorFrom = interiorFrom;
      band.sides = &cutSides;
      band.kinds = bandKinds;
      band.uvJumpTexels = 1.0f;  // a patch glued to itself (vox_bunny_9k's x1 cut 4859: column 310 to 251)
      band.level = level;
      // The node's footprint at this level (level-0 texels): the seam check's 2^(j+1), and at
      // least the reach of a level-j lookup that reads a texel of the node's P x P padding
      // (corner squares, end units; P = 2^(l-1)): P + 2^j.
      const float footprint = std::max(std::ldexp(2.0f, int(level)), std::ldexp(1.0f, int(mipLevel) - 1) +
                                                                         std::ldexp(1.0f, int(level)));
      for (const auto& [chart, uv] : nodeUvs) band.corners.push_back({chart, uv, footprint});
      FrameFigures f = analyseFrame(frame, band, &error);
      if (o.writeImages) {
        writePng((dir / (name + "_render.png")).string(), onBackground(frame.textured, frame.patch));
        writePng((dir / (name + "_reference.png")).string(), onBackground(frame.analytic, frame.patch));
        writePng((dir / (name + "_heat.png")).string(), heatMap(error, 4.0f / 255.0f));
      }
      f.seconds = frame.seconds + secondsSince(t0);
      return f;
    };

    for (const SeamPoint& p : points) {
      KindSummary& summary = kinds[size_t(p.kind)];
      summary.gated = summary.gated || p.gated;
      ++summary.cameras;
      nlohmann::json frames = nlohmann::json::array();
      double cameraSeconds = 0;
      std::set<size_t> placementsUsed;
      bool cameraUnseen = false;
      for (uint32_t ppt : o.pixelsPerTexel) {
        const float half = 0.5f * float(o.viewport) / float(ppt) * p.texelWorld;
        const auto paramsAt = [&](const Placement& at) {
          const float distance = 2.0f * at.nearMargin * half;
          const glm::vec3 eye = at.point + distance * at.normal;
          DrawParams params;
          params.viewProjection =
              orthographicViewProjection(-half, half, -half, half, at.nearMargin * half, distance + 8.0f * half) *
              glm::lookAtRH(eye, at.point, at.up);
          params.analyticK = wave;
          return params;
        };
        // The interior starts one texel from the cut, or a quarter of the view when a texel is larger.
        const float interiorFrom = std::min(float(ppt), 0.25f * float(o.viewport));
        // The first placement whose level-0 frame has a band (sees the camera's cut); with none,
        // the frames are unseen: reported, not judged, their interior in no reference.
        size_t placement = 0;
        FrameFigures first;
        for (; placement < p.placements.size(); ++placement) {
          DrawParams params = paramsAt(p.placements[placement]);
          params.mipLevel = 0.0f;
          first = renderOne(p.name + "_ppt" + std::to_string(ppt) + "_L0", params, p.charts, interiorFrom, p.bandKinds, 0,
                            p.nodeUvs);
          cameraSeconds += first.seconds;
          if (first.band.count + first.bandCorner > 0) break;
          if (placement + 1 < p.placements.size()) ++summary.placementsRetried;
        }
        const bool unseen = placement == p.placements.size();
        if (unseen) placement = p.placements.size() - 1, cameraUnseen = true;
        placementsUsed.insert(placement);
        DrawParams params = paramsAt(p.placements[placement]);
        for (uint32_t level = 0; level < levels; ++level) {
          params.mipLevel = float(level);
          const std::string name = p.name + "_ppt" + std::to_string(ppt) + "_L" + std::to_string(level);
          const FrameFigures f =
              level == 0 ? first : renderOne(name, params, p.charts, interiorFrom, p.bandKinds, level, p.nodeUvs);
          summary.add(f);
          if (unseen) ++summary.unseenFrames;
          else if (placement > 0) ++summary.movedFrames;
          if (!unseen && f.interior.count >= kMinInteriorPixels) {
            interiorByView[{ppt, level}].push_back(f.interior.p99);
            interiorOfCamera[{cameras.size(), level}].push_back({ppt, f.interior.p99});
          }
          judged.push_back({cameras.size(), frames.size(), size_t(p.kind), size_t(&p - points.data()), ppt, level,
                            p.gated, name, f});
          if (level > 0) cameraSeconds += f.seconds;
          // "invisible" is the verdict below; "view_invisible" the whole view's band against its interior.
          frames.push_back({{"name", name}, {"pixels_per_texel", ppt}, {"level", level},
                            {"placement", p.placements[placement].name}, {"unseen", unseen},
                            {"band", statsJson(f.band)},
                            {"interior", statsJson(f.interior)}, {"jump", statsJson(f.jump)},
                            {"interior_difference", statsJson(f.interiorDifference)}, {"invisible", false},
                            {"view_invisible", f.invisible}, {"band_other_kind", f.bandOtherKind},
                            {"band_same_chart", f.bandSameChart}, {"band_corner", f.bandCorner},
                            {"seconds", f.seconds}});
        }
      }
      if (cameraUnseen) ++summary.unseenCameras;
      if (placementsUsed.size() > 1 || !placementsUsed.count(0)) ++summary.movedCameras;
      nlohmann::json placementsJson = nlohmann::json::array();
      for (const Placement& at : p.placements)
        placementsJson.push_back({{"name", at.name}, {"point", {at.point.x, at.point.y, at.point.z}},
                                  {"normal", {at.normal.x, at.normal.y, at.normal.z}}, {"near_half_views", at.nearMargin}});
      summary.seconds += cameraSeconds;
      renderSeconds += cameraSeconds;
      cameras.push_back({{"name", p.name}, {"kind", kKindNames[size_t(p.kind)]}, {"gated", p.gated},
                         {"point", {p.point.x, p.point.y, p.point.z}}, {"normal", {p.normal.x, p.normal.y, p.normal.z}},
                         {"texel_world_size", p.texelWorld}, {"where", p.where}, {"placements", placementsJson},
                         {"unseen", cameraUnseen}, {"passed", true},  // judged below
                         {"seconds", cameraSeconds}, {"frames", frames}});
      if (o.verbose)
        std::fprintf(stderr, "verify: camera %s (%s) %.3f s\n", p.name.c_str(), kKindNames[size_t(p.kind)],
                     cameraSeconds);
    }
    // (camera, level) -> its frames' figures, for the charts' references.
    std::map<std::pair<size_t, uint32_t>, std::vector<std::pair<uint32_t, const FrameFigures*>>> framesOfCamera;
    for (const Judged& d : judged) framesOfCamera[{d.camera, d.level}].push_back({d.ppt, &d.figures});
    for (const Judged& d : judged) {
      KindSummary& summary = kinds[d.kind];
      nlohmann::json& frame = cameras[d.camera]["frames"][d.frame];
      const FrameFigures& f = d.figures;
      if (f.band.count == 0) {
        if (f.bandCorner > 0) ++summary.cornerFrames;
        continue;
      }
      // The frame's reference: its own interior, or (too few pixels) render::deferredReference.
      double frameReference = -1;
      std::string kindOfReference = "frame";
      InteriorReference ref;
      if (f.interior.count >= kMinInteriorPixels) {
        frameReference = f.interior.p99;
      } else {
        ref = deferredReference(d.ppt, interiorOfCamera[{d.camera, d.level}], interiorByView[{d.ppt, d.level}]);
        if (ref.source != InteriorReference::Source::kNone) {
          frameReference = ref.p99;
          kindOfReference = ref.source == InteriorReference::Source::kCamera ? "camera" : "pooled";
        }
        frame["reference"] = ref.source == InteriorReference::Source::kNone ? "none" : kindOfReference;
        if (ref.cameraP99 >= 0) {
          frame["reference_pixels_per_texel"] = ref.pixelsPerTexel;
          frame["reference_camera_p99"] = ref.cameraP99;
        }
        if (ref.pooledP99 >= 0) frame["reference_pooled_p99"] = ref.pooledP99;
        if (frameReference >= 0) frame["reference_interior_p99"] = frameReference;
      }
      const std::vector<ChartVerdict> verdicts =
          judgeCharts(f, d.ppt, framesOfCamera[{d.camera, d.level}], frameReference, kMinInteriorPixels,
                      chartBounds(atlas, charts, points[d.point].triangles, wave, d.level));
      bool invisible = true, judgedOne = false, frameUsed = false;
      const ChartVerdict* worst = nullptr;
      nlohmann::json chartsJson = nlohmann::json::array();
      for (const ChartVerdict& v : verdicts) {
        chartsJson.push_back({{"chart", v.chart}, {"other", v.other}, {"band_pixels", v.bandPixels},
                              {"band_p99", v.bandP99}, {"chart_reference_p99", v.chartP99},
                              {"chart_reference_pixels_per_texel", v.chartPixelsPerTexel},
                              {"other_reference_p99", v.otherP99},
                              {"other_reference_pixels_per_texel", v.otherPixelsPerTexel},
                              {"chart_bound", v.chartBound}, {"other_bound", v.otherBound},
                              {"reference_p99", v.referenceP99}, {"invisible", v.invisible}});
        if (v.referenceP99 < 0) continue;
        judgedOne = true;
        const bool fromFrame = (v.referenceP99 == v.chartP99 && v.chartPixelsPerTexel == 0) ||
                               (v.referenceP99 == v.otherP99 && v.otherPixelsPerTexel == 0);
        if (fromFrame) ++summary.frameReferenceCharts, frameUsed = true;
        else ++summary.chartReferenceCharts;
        if (!v.invisible && (!worst || v.bandP99 - v.referenceP99 > worst->bandP99 - worst->referenceP99)) worst = &v;
        invisible = invisible && v.invisible;
      }
      // A frame without chart figures (no cut sides): the whole view against the frame's reference.
      if (verdicts.empty() && frameReference >= 0) {
        judgedOne = true, frameUsed = true;
        invisible = f.band.p99 <= frameReference + render::kInvisibleTolerance;
      }
      frame["charts"] = chartsJson;  // the band by (chart, other) and its verdict
      nlohmann::json ownJson = nlohmann::json::array();
      for (const render::ChartFigures& c : f.charts)
        ownJson.push_back({{"chart", c.chart}, {"band", statsJson(c.band)}, {"band_phase", {c.bandPhase.x, c.bandPhase.y}},
                           {"interior", statsJson(c.interior)}, {"interior_phase", {c.interiorPhase.x, c.interiorPhase.y}}});
      frame["chart_figures"] = ownJson;
      frame["invisible"] = judgedOne && invisible;
      if (!judgedOne) {
        ++summary.ungatedFrames;
        continue;
      }
      if (frameUsed && ref.source == InteriorReference::Source::kCamera) ++summary.cameraReferenceFrames;
      if (frameUsed && ref.source == InteriorReference::Source::kPooled) ++summary.pooledFrames;
      if (d.gated && !invisible) {
        ++summary.failedFrames;
        cameras[d.camera]["passed"] = false;
        if (passed) {
          std::ostringstream s;
          if (worst)
            s << d.name << ": chart " << worst->chart << " beside chart " << worst->other << ": band p99 "
              << worst->bandP99 << " > interior p99 " << worst->referenceP99 << " (charts " << worst->chartP99
              << ", " << worst->otherP99 << ") + 1/255";
          else
            s << d.name << ": band p99 " << f.band.p99 << " > " << kindOfReference << " interior p99 " << frameReference
              << " + 1/255";
          firstFailure = s.str();
        }
        passed = false;
      }
    }
    {  // The whole object at free MIP level (reported, not gated).
      glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
      for (const glm::vec3& q : atlas.positions) lo = glm::min(lo, q), hi = glm::max(hi, q);
      const Camera camera = frameBoundingBox(lo, hi);
      float nearPlane = 0, farPlane = 0;
      clipPlanesFor(camera, lo, hi, &nearPlane, &farPlane);
      DrawParams params;
      params.viewProjection = perspectiveViewProjection(camera, 1.0f, nearPlane, farPlane);
      params.mipLevel = -1.0f;
      params.analyticK = wave;
      const FrameFigures f = renderOne("whole", params, {}, 2.0f, kAllBandKinds, 0, {});
      kinds[size_t(CameraKind::kWhole)].add(f);
      kinds[size_t(CameraKind::kWhole)].cameras = 1;
      kinds[size_t(CameraKind::kWhole)].seconds = f.seconds;
      renderSeconds += f.seconds;
      cameras.push_back({{"name", "whole"}, {"kind", "whole"}, {"gated", false}, {"seconds", f.seconds},
                         {"frames", {{{"name", "whole"}, {"level", "free"}, {"band", statsJson(f.band)},
                                      {"interior", statsJson(f.interior)}, {"jump", statsJson(f.jump)},
                                      {"interior_difference", statsJson(f.interiorDifference)},
                                      {"invisible", f.invisible}, {"seconds", f.seconds}}}}});
    }
    destroyImage(ctx, texture);
    destroyMesh(ctx, mesh);
    destroyRenderTarget(ctx, target);
    destroyRenderer(ctx, renderer);
    report["device"] = ctx.properties.deviceName;
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "rectatlas: verify: %s\n", e.what());
    exitCode = kExitBadInput;
  } catch (...) {
    destroyContext(ctx);
    throw;
  }
  destroyContext(ctx);
  if (exitCode != kExitOk) return exitCode;
  if (o.validation && validationMessageCount(ctx) > 0) {
    if (passed) firstFailure = std::to_string(validationMessageCount(ctx)) + " Vulkan validation messages";
    passed = false;
  }

  nlohmann::json kindsJson = nlohmann::json::object();
  const std::array<const bake::KindCheck*, 5> textureSpace = {
      &check.kind(bake::CutKind::kInvisibleX1), &check.kind(bake::CutKind::kInvisibleX2),
      &check.kind(bake::CutKind::kVisible), nullptr, nullptr};
  for (size_t k = 0; k < kinds.size(); ++k) {
    const KindSummary& s = kinds[k];
    nlohmann::json j = {{"cameras", s.cameras}, {"frames", s.frames}, {"frames_with_band", s.framesWithBand},
                        {"gated", s.gated}, {"failed_frames", s.failedFrames},
                        {"pooled_reference_frames", s.pooledFrames}, {"ungated_frames", s.ungatedFrames},
                        {"camera_reference_frames", s.cameraReferenceFrames},
                        {"chart_reference_charts", s.chartReferenceCharts},
                        {"frame_reference_charts", s.frameReferenceCharts},
                        {"band_other_kind_pixels", s.bandOtherKind}, {"band_same_chart_pixels", s.bandSameChart},
                        {"band_corner_pixels", s.bandCorner}, {"corner_frames", s.cornerFrames},
                        {"moved_frames", s.movedFrames}, {"moved_cameras", s.movedCameras},
                        {"placements_retried", s.placementsRetried}, {"unseen_frames", s.unseenFrames},
                        {"unseen_cameras", s.unseenCameras},
                        {"band_p99", s.bandP99}, {"band_max", s.bandMax},
                        {"interior_p99", s.interiorP99}, {"interior_max", s.interiorMax},
                        {"jump_p99", s.jumpP99}, {"jump_max", s.jumpMax},
                        {"interior_difference_p99", s.interiorDiffP99}, {"interior_difference_max", s.interiorDiffMax},
                        {"seconds", s.seconds}};
    bool kindPassed = s.failedFrames == 0;
    if (textureSpace[k]) {
      j["edges"] = textureSpace[k]->edges;
      j["texture_space_max"] = textureSpace[k]->all.max;
      j["texture_space_p99"] = textureSpace[k]->all.p99;
      j["texture_space_corner_max"] = textureSpace[k]->corners.max;  // excluded at l >= 1, reported
      j["texture_space_corner_samples"] = textureSpace[k]->corners.samples;
      kindPassed = kindPassed && textureSpace[k]->passed;
    }
    j["passed"] = kindPassed;
    kindsJson[kKindNames[k]] = j;
  }
  report["kinds"] = kindsJson;
  report["cameras"] = cameras;
  report["passed"] = passed;
  report["first_failure"] = firstFailure;
  report["seconds"] = {{"bake", bakeSeconds}, {"texture_space", checkSeconds}, {"render", renderSeconds},
                       {"total", secondsSince(tStart)}};
  std::ofstream out(dir / "report.json");
  out << report.dump(1) << "\n";
  if (!out) throw core::IoError((dir / "report.json").string() + ": cannot write the report");
  std::printf("verify: %s; %zu seam edges, %zu cameras, %.2f s%s%s\n", passed ? "passed" : "FAILED",
              check.edges.size(), points.size() + 1, secondsSince(tStart), passed ? "" : ": ", firstFailure.c_str());
  return passed ? kExitOk : kExitCheckFailed;
}

Command addVerifyCommand(CLI::App& app) {
  auto options = std::make_shared<VerifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Prove that invisible cuts cannot be seen: bakes a smooth analytic signal into the atlas at 8\n"
      "bits, checks both sides of every UV seam in texture space at MIP levels 0..l, and renders\n"
      "cameras on seams of each kind (x1, x2, visible, T-nodes) at 32, 256 and 1024 pixels per\n"
      "texel at every level 0..l plus a whole-object view, comparing the texture with the analytic\n"
      "reference in a 2-pixel band around cuts and inside patches (invisible: band p99 <= interior\n"
      "p99 + 1/255). Writes per camera the render, reference and heat map PNGs and DIR/report.json.\n"
      "Exit 0 when every invisible cut passes, 2 when one fails, 1 on bad input or no Vulkan device.");
  cmd->add_option("mesh", options->mesh, "OBJ with UVs (e.g. bake's DIR/mesh.obj)")->required();
  cmd->add_option("--atlas", options->atlas, "atlas description (atlas.json): size, MIP level, patches, cuts");
  cmd->add_option("--maps", options->maps,
                  "bake's output folder: ao.png, analytic.png (and normal.png in object space) checked in texture space too");
  cmd->add_option("-o,--output", options->outDir, "output folder")->required();
  cmd->add_option("--size", options->size, "atlas size WxH without --atlas (default 512x512)");
  cmd->add_option("--mip-level", options->mipLevel, "MIP level l without --atlas (default 0)");
  cmd->add_option("--viewport", options->viewport, "camera viewport side in pixels (default 256)");
  cmd->add_option("--cameras-per-kind", options->camerasPerKind, "seam points per cut kind (default 2)");
  cmd->add_option("--pixels-per-texel", options->pixelsPerTexel, "magnifications (default 32,256,1024)")->delimiter(',');
  cmd->add_option("--texels-per-period", options->texelsPerPeriod, "analytic signal period in texels (default 24)");
  cmd->add_option("--device", options->device, "Vulkan device name substring (default: the first)");
  cmd->add_flag("--validation", options->validation, "enable the Vulkan validation layer; messages fail (exit 2)");
  cmd->add_flag("--no-images", [options](int64_t) { options->writeImages = false; }, "write report.json only");
  cmd->add_flag("-v,--verbose", options->verbose, "print per-camera times to stderr");
  return {cmd, [options] { return runVerify(*options); }};
}

}  // namespace rectatlas::cli
