// Paper §5, "Parametrization": SLIM on the symmetric Dirichlet energy with a flip-preventing line
// search (see symmetric_dirichlet.h).
#include "rectatlas/core/param/symmetric_dirichlet.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace rectatlas::core::param {

namespace {

struct Tri {
  uint32_t v[3];
  double g[2][3];  // gradient operator: grad f = g * (f0, f1, f2), in the scaled 3D frame
  double area = 0;  // scaled 3D area
  bool active = false;  // counts in the energy (not degenerate in 3D)
};

double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// Smallest t > 0 where c0 + c1 t + c2 t^2 (c0 > 0) reaches 0; +inf if none.
double firstRoot(double c0, double c1, double c2) {
  const double inf = std::numeric_limits<double>::infinity();
  const double scale = std::max({std::abs(c0), std::abs(c1), std::abs(c2)});
  if (std::abs(c2) <= 1e-14 * scale) return c1 < 0 ? -c0 / c1 : inf;
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (disc < 0) return inf;
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  double best = inf;
  for (double r : {q / c2, q != 0 ? c0 / q : inf})
    if (r > 0 && r < best) best = r;
  return best;
}

}  // namespace

DistortionResult minimizeSymmetricDirichlet(const std::vector<std::array<uint32_t, 3>>& tris,
                                            uint32_t firstTri, uint32_t triCount,
                                            uint32_t firstVertex, uint32_t vertexCount,
                                            const std::vector<Vec3d>& pos,
                                            const std::vector<uint8_t>& fixed,
                                            std::vector<Vec2d>& uv,
                                            const DistortionOptions& options) {
  DistortionResult out;
  // Unknowns: u of vertex i at index[2 i], v at index[2 i + 1] (-1: kept).
  std::vector<int32_t> index(2 * size_t(vertexCount), -1);
  int32_t n = 0;
  for (uint32_t i = 0; i < vertexCount; ++i)
    for (int a = 0; a < 2; ++a)
      if (!(fixed[i] & (1 << a))) index[2 * i + a] = n++;

  // Triangles touching a free vertex (the others cannot change).
  std::vector<Tri> T;
  T.reserve(triCount);
  double maxArea = 0;
  for (uint32_t t = firstTri; t < firstTri + triCount; ++t) {
    Tri tri;
    bool touches = false;
    for (int c = 0; c < 3; ++c) {
      tri.v[c] = tris[t][c] - firstVertex;
      touches |= (fixed[tri.v[c]] & 3) != 3;
    }
    if (!touches) continue;
    const Vec3d e1 = pos[tri.v[1]] - pos[tri.v[0]], e2 = pos[tri.v[2]] - pos[tri.v[0]];
    tri.area = 0.5 * norm(cross(e1, e2));
    maxArea = std::max(maxArea, tri.area);
    T.push_back(tri);
  }
  if (n == 0 || T.empty()) {
    out.converged = true;
    return out;
  }
  std::vector<Vec2d> x(uv.begin() + firstVertex, uv.begin() + firstVertex + vertexCount);
  auto signedUv = [&](const Tri& t, const std::vector<Vec2d>& p) {
    const Vec2d &a = p[t.v[0]], &b = p[t.v[1]], &c = p[t.v[2]];
    return cross2(b.x - a.x, b.y - a.y, c.x - a.x, c.y - a.y);
  };
  double area3 = 0, areaUv = 0;
  for (Tri& t : T) {
    if (!(signedUv(t, x) > 0)) {
      out.skipped = true;
      return out;
    }
    const Vec3d e1 = pos[t.v[1]] - pos[t.v[0]], e2 = pos[t.v[2]] - pos[t.v[0]];
    const double l1 = norm(e1);
    t.active = t.area > 1e-12 * maxArea && l1 > 0;
    if (!t.active) continue;
    const double qx = dot(e1, e2) / l1, qy = 2 * t.area / l1;
    t.g[0][0] = -1 / l1, t.g[0][1] = 1 / l1, t.g[0][2] = 0;
    t.g[1][0] = (qx - l1) / (l1 * qy), t.g[1][1] = -qx / (l1 * qy), t.g[1][2] = 1 / qy;
    area3 += t.area;
    areaUv += 0.5 * signedUv(t, x);
  }
  if (!(area3 > 0)) {
    out.converged = true;
    return out;
  }
  // Scale the 3D frame to the texel area: gradients by 1 / s, areas by s^2.
  const double s = options.texelsPerUnit > 0 ? options.texelsPerUnit : std::sqrt(areaUv / area3);
  const double s2 = s * s;
  for (Tri& t : T) {
    if (!t.active) continue;
    t.area *= s2;
    for (auto& row : t.g)
      for (double& g : row) g /= s;
  }
  const double totalArea = area3 * s2;

  auto jacobian = [](const Tri& t, const std::vector<Vec2d>& p) {
    Eigen::Matrix2d J;
    for (int c = 0; c < 2; ++c) {
      J(0, c) = t.g[c][0] * p[t.v[0]].x + t.g[c][1] * p[t.v[1]].x + t.g[c][2] * p[t.v[2]].x;
      J(1, c) = t.g[c][0] * p[t.v[0]].y + t.g[c][1] * p[t.v[1]].y + t.g[c][2] * p[t.v[2]].y;
    }
    return J;
  };
  const double inf = std::numeric_limits<double>::infinity();
  auto energy = [&](const std::vector<Vec2d>& p) {
    double e = 0;
    for (const Tri& t : T) {
      if (!(signedUv(t, p) > 0)) return inf;
      if (!t.active) continue;
      const Eigen::Matrix2d J = jacobian(t, p);
      const double det = J.determinant();
      if (!(det > 0)) return inf;
      const double fro = J.squaredNorm();
      e += t.area * (fro + fro / (det * det));
    }
    return e / totalArea;
  };

  double E = energy(x);
  out.initialEnergy = out.finalEnergy = E;
  if (!std::isfinite(E)) {
    out.skipped = true;
    out.initialEnergy = out.finalEnergy = 0;
    return out;
  }
  // The normal equations' entries, in the same order every iteration (the pattern does not
  // change): the first iteration builds the matrix from triplets and records where each entry
  // lands (slot) and whether it is the first of its slot; the others write the values straight
  // into it, summing duplicates in the same order as setFromTriplets (the same numbers).
  std::vector<double> values;
  values.reserve(T.size() * 36 + size_t(n));
  std::vector<std::pair<int32_t, int32_t>> at0;  // first iteration: (row, col) per entry
  std::vector<int32_t> slot;
  std::vector<uint8_t> firstOfSlot;
  Eigen::SparseMatrix<double> H(n, n);
  Eigen::VectorXd b(n), current(n);
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> solver;
  std::vector<Vec2d> trial(x.size());
  for (uint32_t iter = 0; iter < options.maxIterations; ++iter) {
    // Local step and assembly of the global step's normal equations.
    values.clear();
    b.setZero();
    auto add = [&](int32_t r, int32_t c, double v) {
      if (iter == 0) at0.emplace_back(r, c);
      values.push_back(v);
    };
    double diagonal = 0;
    for (const Tri& t : T) {
      if (!t.active) continue;
      const Eigen::Matrix2d J = jacobian(t, x);
      Eigen::JacobiSVD<Eigen::Matrix2d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::Vector2d sv = svd.singularValues();
      const Eigen::Matrix2d U = svd.matrixU();
      const Eigen::Matrix2d R = U * svd.matrixV().transpose();
      Eigen::Vector2d w;
      for (int i = 0; i < 2; ++i) {
        const double si = std::max(sv[i], 1e-8);
        w[i] = std::sqrt((si + 1) * (si * si + 1) / (si * si * si));
      }
      const Eigen::Matrix2d W = U * w.asDiagonal() * U.transpose();
      const Eigen::Matrix2d WR = W * R;
      // The triangle's 6 x 6 block of the normal equations, summed over its four rows.
      double block[6][6] = {};
      double rhsBlock[6] = {};
      int32_t at[6];
      for (int j = 0; j < 3; ++j) at[2 * j] = index[2 * t.v[j]], at[2 * j + 1] = index[2 * t.v[j] + 1];
      for (int k = 0; k < 2; ++k)
        for (int c = 0; c < 2; ++c) {
          // Row: sum_j W(k,0) g[c][j] u_j + W(k,1) g[c][j] v_j = WR(k,c).
          double coef[6];
          double rhs = WR(k, c);
          for (int j = 0; j < 3; ++j) {
            coef[2 * j] = W(k, 0) * t.g[c][j];
            coef[2 * j + 1] = W(k, 1) * t.g[c][j];
            if (at[2 * j] < 0) rhs -= coef[2 * j] * x[t.v[j]].x;
            if (at[2 * j + 1] < 0) rhs -= coef[2 * j + 1] * x[t.v[j]].y;
          }
          for (int p = 0; p < 6; ++p) {
            if (at[p] < 0) continue;
            rhsBlock[p] += coef[p] * rhs;
            for (int q = 0; q < 6; ++q) block[p][q] += coef[p] * coef[q];
          }
        }
      for (int p = 0; p < 6; ++p) {
        if (at[p] < 0) continue;
        b[at[p]] += t.area * rhsBlock[p];
        diagonal += t.area * block[p][p];
        for (int q = 0; q < 6; ++q)
          if (at[q] >= 0) add(at[p], at[q], t.area * block[p][q]);
      }
    }
    // A small proximal term keeps vertices with only degenerate triangles where they are.
    const double mu = 1e-9 * std::max(diagonal / n, 1e-300);
    for (uint32_t i = 0; i < vertexCount; ++i) {
      if (index[2 * i] >= 0) current[index[2 * i]] = x[i].x;
      if (index[2 * i + 1] >= 0) current[index[2 * i + 1]] = x[i].y;
    }
    for (int32_t i = 0; i < n; ++i) {
      add(i, i, mu);
      b[i] += mu * current[i];
    }
    if (iter == 0) {
      std::vector<Eigen::Triplet<double>> entries;
      entries.reserve(values.size());
      for (size_t k = 0; k < values.size(); ++k)
        entries.emplace_back(at0[k].first, at0[k].second, values[k]);
      H.setFromTriplets(entries.begin(), entries.end());
      H.makeCompressed();
      slot.resize(values.size());
      firstOfSlot.resize(values.size());
      std::vector<uint8_t> seen(size_t(H.nonZeros()), 0);
      for (size_t k = 0; k < values.size(); ++k) {
        const int32_t col = at0[k].second;
        const int32_t* begin = H.innerIndexPtr() + H.outerIndexPtr()[col];
        const int32_t* end = H.innerIndexPtr() + H.outerIndexPtr()[col + 1];
        slot[k] = int32_t(std::lower_bound(begin, end, at0[k].first) - H.innerIndexPtr());
        firstOfSlot[k] = !seen[size_t(slot[k])];
        seen[size_t(slot[k])] = 1;
      }
      solver.analyzePattern(H);  // the pattern is the same every iteration
    } else {
      double* v = H.valuePtr();
      for (size_t k = 0; k < values.size(); ++k)
        v[slot[k]] = firstOfSlot[k] ? values[k] : v[slot[k]] + values[k];
    }
    solver.factorize(H);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd target = solver.solve(b);
    if (solver.info() != Eigen::Success || !target.allFinite()) break;
    const Eigen::VectorXd d = target - current;

    // Flip-preventing line search.
    auto dir = [&](uint32_t v) {
      const int32_t u = index[2 * v], w = index[2 * v + 1];
      return Vec2d{u < 0 ? 0.0 : d[u], w < 0 ? 0.0 : d[w]};
    };
    double tmax = inf;
    bool tmaxActive = false;  // the first root is an active triangle's
    for (const Tri& t : T) {
      const Vec2d &p0 = x[t.v[0]], &p1 = x[t.v[1]], &p2 = x[t.v[2]];
      const Vec2d d0 = dir(t.v[0]), d1 = dir(t.v[1]), d2 = dir(t.v[2]);
      const double e1x = p1.x - p0.x, e1y = p1.y - p0.y, e2x = p2.x - p0.x, e2y = p2.y - p0.y;
      const double f1x = d1.x - d0.x, f1y = d1.y - d0.y, f2x = d2.x - d0.x, f2y = d2.y - d0.y;
      const double c0 = cross2(e1x, e1y, e2x, e2y);
      const double c1 = cross2(e1x, e1y, f2x, f2y) + cross2(f1x, f1y, e2x, e2y);
      const double c2 = cross2(f1x, f1y, f2x, f2y);
      const double root = firstRoot(c0, c1, c2);
      if (root < tmax) tmax = root, tmaxActive = t.active;
    }
    // A step the flip barrier capped at an active triangle says nothing about convergence: the
    // triangle near its flip holds the whole patch back, and the next local step (new weights, a
    // new direction) may free it; its own energy keeps it off zero area. Such a step's drop is
    // not judged against the tolerance. A cap at an inactive triangle (degenerate in 3D, not in
    // the energy) is judged as before: each capped step takes ~0.9 of its area, and iterating
    // on took one of fg_cg57_hd_86k's to -8e-16 (patch 16598, flipped).
    const bool capped = 0.9 * tmax < 1.0 && tmaxActive;
    double step = std::min(1.0, 0.9 * tmax);
    double trialEnergy = inf;
    for (int halving = 0; halving < 40; ++halving, step *= 0.5) {
      for (uint32_t i = 0; i < vertexCount; ++i) {
        const Vec2d di = dir(i);
        trial[i] = {x[i].x + step * di.x, x[i].y + step * di.y};
      }
      trialEnergy = energy(trial);
      if (trialEnergy < E) break;
    }
    ++out.iterations;
    if (!(trialEnergy < E)) {
      out.converged = true;  // no descent left along the SLIM direction
      break;
    }
    x.swap(trial);
    const double drop = E - trialEnergy;
    E = trialEnergy;
    if (!capped && drop < options.relativeTolerance * E) {
      out.converged = true;
      break;
    }
  }
  out.finalEnergy = E;
  std::copy(x.begin(), x.end(), uv.begin() + firstVertex);
  return out;
}

}  // namespace rectatlas::core::param
