// Lengths and areas of a HalfedgeMesh's elements in 3D, as the sizing stage measures them
// (paper §4.1: target lengths from internal paths, patch areas for the texel scale).
// faceArea is the unsigned area of the face's triangle fan from its first corner, the area a
// planar polygon has; core/layout's fenced regions use the norm of the vector area instead.
// mapJacobian is the Jacobian of a triangle's affine map from 3D to the plane (UV or texels),
// from which the atlas statistics, the parametrization and bench_param take MIPS (DESIGN.md).
#pragma once

#include "rectatlas/core/halfedge_mesh.h"

namespace rectatlas::core {

inline double edgeLength(const HalfedgeMesh& m, HalfedgeId h) {
  return norm(m.position(m.head(h)) - m.position(m.tail(h)));
}

inline double faceArea(const HalfedgeMesh& m, FaceId f) {
  const HalfedgeId h0 = m.halfedge(f);
  const Vec3d& p0 = m.position(m.tail(h0));
  double area = 0;
  for (HalfedgeId h = m.next(h0); m.next(h) != h0; h = m.next(h))
    area += 0.5 * norm(cross(m.position(m.tail(h)) - p0, m.position(m.head(h)) - p0));
  return area;
}

// Jacobian J of the affine map taking a 3D triangle with edges e1, e2 (from its first corner) to
// a 2D triangle with edges u1, u2, in the 3D triangle's orthonormal frame (x along e1, y in the
// plane towards e2). valid is false when the 3D triangle has no area (J is then all zero).
// MIPS = frobenius2 / |det| (2 for a similarity); det < 0 means the map flips the triangle.
struct MapJacobian {
  double j00 = 0, j01 = 0, j10 = 0, j11 = 0;
  bool valid = false;
  double det() const { return j00 * j11 - j01 * j10; }
  double frobenius2() const { return j00 * j00 + j01 * j01 + j10 * j10 + j11 * j11; }
};

inline MapJacobian mapJacobian(const Vec3d& e1, const Vec3d& e2, const Vec2d& u1, const Vec2d& u2) {
  const double l1 = norm(e1), nn = norm(cross(e1, e2));
  MapJacobian J;
  if (!(l1 > 0) || !(nn > 0)) return J;
  const double qx = dot(e2, e1) / l1, qy = nn / l1;  // e2 in the frame: (qx, qy)
  J.j00 = u1.x / l1, J.j10 = u1.y / l1;
  J.j01 = (-u1.x * qx / l1 + u2.x) / qy, J.j11 = (-u1.y * qx / l1 + u2.y) / qy;
  J.valid = true;
  return J;
}

}  // namespace rectatlas::core
