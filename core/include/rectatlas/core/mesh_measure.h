// Lengths and areas of a HalfedgeMesh's elements in 3D, as the sizing stage measures them
// (paper §4.1: target lengths from internal paths, patch areas for the texel scale).
// faceArea is the unsigned area of the face's triangle fan from its first corner, the area a
// planar polygon has; core/layout's fenced regions use the norm of the vector area instead.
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

}  // namespace rectatlas::core
