// Tiny meshes built in code for tests (pmp-library style): exact answers are derived by hand.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "rectatlas/core/polygon_soup.h"

namespace rectatlas::test {

using core::PolygonSoup;
using core::Vec3d;

// An nx x ny grid of unit quads in the z = 0 plane, counter-clockwise seen from +z.
// Vertex (i, j) has index j * (nx + 1) + i.
inline PolygonSoup grid(uint32_t nx, uint32_t ny) {
  PolygonSoup m;
  for (uint32_t j = 0; j <= ny; ++j)
    for (uint32_t i = 0; i <= nx; ++i) m.positions.push_back({double(i), double(j), 0});
  auto id = [nx](uint32_t i, uint32_t j) { return j * (nx + 1) + i; };
  for (uint32_t j = 0; j < ny; ++j)
    for (uint32_t i = 0; i < nx; ++i)
      m.addFace({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

// The surface of the cube [0, n]^3 with every face split into n x n quads, outward oriented.
// V = 6n^2 + 2, E = 12n^2, F = 6n^2; the 8 corners have valence 3, every other vertex 4.
inline PolygonSoup subdividedCube(uint32_t n) {
  PolygonSoup m;
  std::vector<int64_t> index((n + 1) * (n + 1) * (n + 1), -1);
  auto vertex = [&](uint32_t x, uint32_t y, uint32_t z) {
    int64_t& slot = index[(z * (n + 1) + y) * (n + 1) + x];
    if (slot < 0) {
      slot = m.positions.size();
      m.positions.push_back({double(x), double(y), double(z)});
    }
    return uint32_t(slot);
  };
  // For each axis and side, walk (u, v) over the face so that u x v points outward.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (uint32_t a = 0; a < n; ++a)
        for (uint32_t b = 0; b < n; ++b) {
          auto at = [&](uint32_t u, uint32_t v) {
            uint32_t c[3];
            const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
            c[axis] = side ? n : 0;
            c[ua] = side ? u : v;  // swapping u and v flips the orientation on side 0
            c[va] = side ? v : u;
            return vertex(c[0], c[1], c[2]);
          };
          m.addFace({at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)});
        }
  return m;
}

// A torus grid of nu x nv quads (every vertex valence 4, no boundary, Euler characteristic 0).
inline PolygonSoup torus(uint32_t nu, uint32_t nv, double R = 3, double r = 1) {
  PolygonSoup m;
  const double kPi = 3.14159265358979323846;
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) {
      const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
      m.positions.push_back(
          {(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](uint32_t i, uint32_t j) { return (j % nv) * nu + (i % nu); };
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) m.addFace({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

}  // namespace rectatlas::test
