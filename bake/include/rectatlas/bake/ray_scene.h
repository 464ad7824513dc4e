// Embree 3 ray tracing of one triangle mesh (bake/): the occluders of an ambient-occlusion bake or
// the high mesh of a normal bake. Owns its RTCDevice and RTCScene (created, committed, released
// here); the Embree types stay out of this header so that users of bake/ need no Embree include.
//
// A failing Embree call is reported with the name of its RTCError and the device's message:
// RTC_ERROR_OUT_OF_MEMORY throws std::bad_alloc, anything else is a bug (RA_CHECK-style abort),
// because rectatlas only ever passes valid arguments.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

namespace rectatlas::bake {

struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<glm::vec3> normals;  // per vertex, unit; empty: area-weighted vertex normals
};

struct RayHit {
  bool hit = false;
  float t = 0;                // distance along the unit direction
  uint32_t triangle = 0;
  glm::vec3 barycentric{0};   // of the triangle's corners 0, 1, 2
};

// Counts of rays per result, summed by the bakes into their reports.
class RayScene {
 public:
  // Builds and commits the scene. Embree's own threads run inside the TBB arena of the caller, so
  // tbb::global_control limits them too.
  // \throw core::InvalidInput when the mesh has no triangle or a vertex index is out of range.
  explicit RayScene(TriangleMesh mesh);
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // True when a ray from origin along dir (unit) hits anything with tnear <= t <= tfar.
  bool occluded(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) const;
  // A packet of size = 4, 8 or 16 rays through rtcOccluded4 / 8 / 16 (the arrays hold size
  // entries): valid[k] != 0 selects ray k, result[k] = occluded (false for invalid rays). Same
  // answers as occluded() ray by ray: Embree's packet kernels run the same watertight test.
  static constexpr uint32_t kMaxPacket = 16;
  void occludedPacket(uint32_t size, const glm::vec3* origin, const glm::vec3* dir, const int* valid,
                      float tnear, float tfar, bool* result) const;
  // The nearest hit with tnear <= t <= tfar.
  RayHit intersect(const glm::vec3& origin, const glm::vec3& dir, float tnear, float tfar) const;
  // The nearer of the hits along +dir and -dir within `reach` (two rays; +dir wins a tie): the
  // surface point a cage bake reads for a texel at `origin` with normal `dir`.
  RayHit intersectEitherWay(const glm::vec3& origin, const glm::vec3& dir, float reach) const;

  // The point of the mesh nearest to p within maxRadius (rtcPointQuery over the BVH, exact
  // point-triangle distance per candidate): hit = false when no triangle is that close. t is the
  // distance; among triangles at the same distance the smallest index wins, so the answer does not
  // depend on the traversal order.
  RayHit closestPoint(const glm::vec3& p, float maxRadius) const;

  // The unit vertex normal interpolated at a hit.
  glm::vec3 normalAt(const RayHit& hit) const;

  const TriangleMesh& mesh() const { return mesh_; }
  // Diagonal of the axis-aligned bounding box and the largest absolute coordinate.
  float boundsDiagonal() const { return diagonal_; }
  float maxAbsCoordinate() const { return maxAbs_; }

 private:
  struct Embree;  // RTCDevice + RTCScene
  std::unique_ptr<Embree> embree_;
  TriangleMesh mesh_;
  float diagonal_ = 0, maxAbs_ = 0;
};

// Offset of a ray origin along the surface normal that makes a ray leave its own surface: Embree's
// triangle test is accurate to a few ulps of the coordinates involved, so the offset scales with
// the floating-point magnitude of the point (and of the scene, whose BVH nodes round similarly).
// 2^-16 ~ 1.5e-5 relative: 128 ulps of a float, far above the test's error, far below any texel.
float selfIntersectionOffset(const glm::vec3& point, float sceneMaxAbs);

}  // namespace rectatlas::bake
