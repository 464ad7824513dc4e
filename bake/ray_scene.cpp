// RayScene: one Embree 3 device and scene holding one triangle geometry (ray_scene.h).
#include "rectatlas/bake/ray_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <string>

#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {

namespace {

const char* errorName(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_?";
}

// The device's last message, kept by the error callback (one device per RayScene).
struct ErrorLog {
  std::string message;
};

void onEmbreeError(void* user, RTCError, const char* str) {
  static_cast<ErrorLog*>(user)->message = str ? str : "";
}

[[noreturn]] void embreeFailed(const char* file, int line, const char* call, RTCError e,
                               const std::string& message) {
  if (e == RTC_ERROR_OUT_OF_MEMORY) throw std::bad_alloc();
  core::detail::checkFailed(file, line,
                            std::string("Embree ") + call + " failed: " + errorName(e) +
                                (message.empty() ? "" : " (" + message + ")"));
}

}  // namespace

// Checks the device error after an Embree call and names it.
#define RA_EMBREE_CHECK(embree, call)                                                   \
  do {                                                                                  \
    const RTCError raErr_ = rtcGetDeviceError((embree).device);                          \
    if (raErr_ != RTC_ERROR_NONE)                                                       \
      embreeFailed(__FILE__, __LINE__, call, raErr_, (embree).log.message);              \
  } while (0)

struct RayScene::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ErrorLog log;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayScene::RayScene(TriangleMesh mesh) : embree_(std::make_unique<Embree>()), mesh_(std::move(mesh)) {
  if (mesh_.triangles.empty()) throw core::InvalidInput("ray scene: the mesh has no triangle");
  for (const auto& t : mesh_.triangles)
    for (uint32_t v : t)
      if (v >= mesh_.positions.size()) throw core::InvalidInput("ray scene: vertex index out of range");
  if (mesh_.normals.empty()) mesh_.normals = vertexNormals(mesh_.positions, mesh_.triangles);
  RA_CHECK_EQ(mesh_.normals.size(), mesh_.positions.size());

  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec3& p : mesh_.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    maxAbs_ = std::max({maxAbs_, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  }
  diagonal_ = glm::length(hi - lo);

  Embree& e = *embree_;
  e.device = rtcNewDevice(nullptr);
  if (!e.device) embreeFailed(__FILE__, __LINE__, "rtcNewDevice", rtcGetDeviceError(nullptr), "");
  rtcSetDeviceErrorFunction(e.device, onEmbreeError, &e.log);
  e.scene = rtcNewScene(e.device);
  RA_EMBREE_CHECK(e, "rtcNewScene");
  // Robust traversal: no ray slips between two triangles sharing an edge (AO leaks otherwise).
  rtcSetSceneFlags(e.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  RA_EMBREE_CHECK(e, "rtcNewGeometry");
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh_.positions.size()));
  RA_EMBREE_CHECK(e, "rtcSetNewGeometryBuffer(vertex)");
  auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), mesh_.triangles.size()));
  RA_EMBREE_CHECK(e, "rtcSetNewGeometryBuffer(index)");
  for (size_t v = 0; v < mesh_.positions.size(); ++v)
    for (int k = 0; k < 3; ++k) vertices[3 * v + k] = mesh_.positions[v][k];
  for (size_t t = 0; t < mesh_.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = mesh_.triangles[t][k];
  rtcCommitGeometry(geometry);
  RA_EMBREE_CHECK(e, "rtcCommitGeometry");
  rtcAttachGeometry(e.scene, geometry);
  RA_EMBREE_CHECK(e, "rtcAttachGeometry");
  rtcReleaseGeometry(geometry);
  rtcCommitScene(e.scene);
  RA_EMBREE_CHECK(e, "rtcCommitScene");
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

namespace {

void setRay(RTCRay& ray, const glm::vec3& o, const glm::vec3& d, float tnear, float tfar) {
  ray.org_x = o.x, ray.org_y = o.y, ray.org_z = o.z;
  ray.dir_x = d.x, ray.dir_y = d.y, ray.dir_z = d.z;
  ray.tnear = tnear, ray.tfar = tfar;
  ray.time = 0;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
}

}  // namespace

bool RayScene::occluded(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  setRay(ray, origin, dir, tnear, tfar);
  rtcOccluded1(embree_->scene, &context, &ray);
  return ray.tfar < 0 && std::isinf(ray.tfar);
}

namespace {

template <int N, typename RayN, typename Trace>
void occludedN(Trace trace, RTCScene scene, const glm::vec3* origin, const glm::vec3* dir, const int* valid,
               float tnear, float tfar, bool* result) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(64) RayN rays;
  alignas(64) int mask[N];
  for (int k = 0; k < N; ++k) {
    mask[k] = valid[k] ? -1 : 0;
    const glm::vec3 o = valid[k] ? origin[k] : glm::vec3(0), d = valid[k] ? dir[k] : glm::vec3(0, 0, 1);
    rays.org_x[k] = o.x, rays.org_y[k] = o.y, rays.org_z[k] = o.z;
    rays.dir_x[k] = d.x, rays.dir_y[k] = d.y, rays.dir_z[k] = d.z;
    rays.tnear[k] = tnear, rays.tfar[k] = tfar, rays.time[k] = 0;
    rays.mask[k] = 0xffffffffu, rays.id[k] = unsigned(k), rays.flags[k] = 0;
  }
  trace(mask, scene, &context, &rays);
  for (int k = 0; k < N; ++k) result[k] = valid[k] && rays.tfar[k] < 0 && std::isinf(rays.tfar[k]);
}

}  // namespace

void RayScene::occludedPacket(uint32_t size, const glm::vec3* origin, const glm::vec3* dir, const int* valid,
                              float tnear, float tfar, bool* result) const {
  RTCScene scene = embree_->scene;
  switch (size) {
    case 4:
      occludedN<4, RTCRay4>(rtcOccluded4, scene, origin, dir, valid, tnear, tfar, result);
      return;
    case 8:
      occludedN<8, RTCRay8>(rtcOccluded8, scene, origin, dir, valid, tnear, tfar, result);
      return;
    case 16:
      occludedN<16, RTCRay16>(rtcOccluded16, scene, origin, dir, valid, tnear, tfar, result);
      return;
    default:
      RA_CHECK(size == 4 || size == 8 || size == 16);
  }
}

RayHit RayScene::intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  setRay(rh.ray, origin, dir, tnear, tfar);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->scene, &context, &rh);
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.triangle = rh.hit.primID;
  hit.barycentric = glm::vec3(1.0f - rh.hit.u - rh.hit.v, rh.hit.u, rh.hit.v);
  return hit;
}

RayHit RayScene::intersectEitherWay(const glm::vec3& origin, const glm::vec3& dir, float reach) const {
  const RayHit forward = intersect(origin, dir, 0.0f, reach);
  const RayHit backward = intersect(origin, -dir, 0.0f, reach);
  return !forward.hit || (backward.hit && backward.t < forward.t) ? backward : forward;
}

namespace {

// The point of triangle abc nearest to p, as barycentrics (Ericson, Real-Time Collision Detection,
// 5.1.5: Voronoi regions of the vertices, then the edges, then the face).
glm::vec3 closestBarycentric(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const float denom = va + vb + vc;
  if (!(denom > 0)) return {1, 0, 0};  // degenerate triangle: its first corner
  const float v = vb / denom, w = vc / denom;
  return {1 - v - w, v, w};
}

struct ClosestQuery {
  const TriangleMesh* mesh = nullptr;
  glm::vec3 p{0};
  RayHit best;
};

bool closestCallback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const auto& tri = q->mesh->triangles[args->primID];
  const glm::vec3& a = q->mesh->positions[tri[0]];
  const glm::vec3& b = q->mesh->positions[tri[1]];
  const glm::vec3& c = q->mesh->positions[tri[2]];
  const glm::vec3 w = closestBarycentric(q->p, a, b, c);
  const float d = glm::length(q->p - (w.x * a + w.y * b + w.z * c));
  if (d > args->query->radius) return false;
  if (q->best.hit && (d > q->best.t || (d == q->best.t && args->primID > q->best.triangle))) return false;
  q->best.hit = true;
  q->best.t = d;
  q->best.triangle = args->primID;
  q->best.barycentric = w;
  if (d < args->query->radius) {
    args->query->radius = d;
    return true;
  }
  return false;
}

}  // namespace

RayHit RayScene::closestPoint(const glm::vec3& p, float maxRadius) const {
  RTCPointQuery query;
  query.x = p.x, query.y = p.y, query.z = p.z;
  query.time = 0;
  query.radius = maxRadius;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  ClosestQuery q;
  q.mesh = &mesh_;
  q.p = p;
  rtcPointQuery(embree_->scene, &query, &context, closestCallback, &q);
  return q.best;
}

glm::vec3 RayScene::normalAt(const RayHit& hit) const {
  const auto& t = mesh_.triangles[hit.triangle];
  const glm::vec3 n = hit.barycentric.x * mesh_.normals[t[0]] + hit.barycentric.y * mesh_.normals[t[1]] +
                      hit.barycentric.z * mesh_.normals[t[2]];
  const float len = glm::length(n);
  if (len > 0) return n / len;
  const glm::vec3 face = glm::cross(mesh_.positions[t[1]] - mesh_.positions[t[0]],
                                    mesh_.positions[t[2]] - mesh_.positions[t[0]]);
  return glm::normalize(face);
}

float selfIntersectionOffset(const glm::vec3& point, float sceneMaxAbs) {
  const float magnitude = std::max({std::abs(point.x), std::abs(point.y), std::abs(point.z),
                                    1e-3f * sceneMaxAbs, 1e-30f});
  return std::ldexp(magnitude, -16);
}

}  // namespace rectatlas::bake
