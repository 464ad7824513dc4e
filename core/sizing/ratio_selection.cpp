// Paper §4.4: the ratio rule's arc constraint drops chosen by one LP (least total 3D length of
// violated constraints, reweighted L1) so that every length can stay within [t/r, t r]. See
// ratio_selection.h.
#include "rectatlas/core/sizing/ratio_selection.h"

#include <coin/OsiClpSolverInterface.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rectatlas/core/errors.h"

namespace rectatlas::core::sizing {

RatioSelection selectRatioDrops(const SizingProblem& P, const std::vector<uint8_t>& active,
                                const RatioSelectionOptions& o) {
  if (!(o.bound >= 1) || !std::isfinite(o.bound))
    throw InvalidInput("ratio selection bound " + std::to_string(o.bound) + ": must be at least 1");
  RatioSelection S;
  const int n = int(P.halfArcCount());
  std::vector<uint32_t> cons;
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c)
    if (active[c]) cons.push_back(c);
  if (cons.empty()) {
    S.solved = true;
    return S;
  }
  const int rectRows = int(2 * P.patches.size());
  const int rows = rectRows + int(cons.size());
  const int cols = n + 2 * int(cons.size());

  // Column-major matrix: per half-arc its rectangle rows (+1 on sides 0/1, -1 on sides 2/3) and
  // its arc constraint rows; per constraint its two slacks.
  std::vector<std::vector<std::pair<int, double>>> col(static_cast<size_t>(cols));
  for (uint32_t p = 0; p < P.patches.size(); ++p)
    for (uint32_t s = 0; s < 4; ++s)
      for (uint32_t i = 0; i < P.patches[p].sideCount[s]; ++i) {
        const uint32_t h = P.sideHalfArcs[P.patches[p].sideFirst[s] + i];
        col[h].push_back({int(2 * p + s % 2), s < 2 ? 1.0 : -1.0});
      }
  for (uint32_t k = 0; k < cons.size(); ++k) {
    const ArcConstraint& a = P.arcConstraints[cons[k]];
    const int r = rectRows + int(k);
    col[a.a].push_back({r, double(a.multiplier)});
    col[a.b].push_back({r, -1.0});
    col[size_t(n) + 2 * k].push_back({r, -1.0});     // s+
    col[size_t(n) + 2 * k + 1].push_back({r, 1.0});  // s-
  }
  std::vector<int> start = {0}, index;
  std::vector<double> value;
  for (auto& c : col) {
    std::sort(c.begin(), c.end());
    // A half-arc twice on one side pair cannot occur (validate), but merge duplicates anyway.
    for (size_t i = 0; i < c.size(); ++i) {
      if (!index.empty() && int(index.size()) > start.back() && index.back() == c[i].first)
        value.back() += c[i].second;
      else
        index.push_back(c[i].first), value.push_back(c[i].second);
    }
    start.push_back(int(index.size()));
  }
  std::vector<double> colLo(size_t(cols), 0), colHi(size_t(cols), std::numeric_limits<double>::max());
  std::vector<double> obj(size_t(cols), 0);
  for (int h = 0; h < n; ++h) {
    const double t = P.target[h];
    if (t >= o.minTarget) {
      colLo[h] = std::max(1.0, t / o.bound);
      colHi[h] = t * o.bound;
    } else {
      colLo[h] = 1.0;
      colHi[h] = o.bound * o.minTarget;
    }
  }
  for (uint32_t k = 0; k < cons.size(); ++k) {
    // A tiny constant keeps zero-length arcs from being free (as the feasibility relaxation).
    const double w = P.arcConstraints[cons[k]].length + 1e-6;
    obj[size_t(n) + 2 * k] = obj[size_t(n) + 2 * k + 1] = w;
  }
  std::vector<double> rowLo(size_t(rows), 0), rowHi(size_t(rows), 0);

  OsiClpSolverInterface solver;
  solver.messageHandler()->setLogLevel(0);
  solver.loadProblem(cols, rows, start.data(), index.data(), value.data(), colLo.data(), colHi.data(),
                     obj.data(), rowLo.data(), rowHi.data());
  solver.setHintParam(OsiDoDualInInitial, true, OsiHintDo);
  solver.initialSolve();
  ++S.lps;
  if (!solver.isProvenOptimal()) return S;
  for (uint32_t pass = 0; pass < o.reweights; ++pass) {
    const double* x = solver.getColSolution();
    for (uint32_t k = 0; k < cons.size(); ++k) {
      const double v = x[size_t(n) + 2 * k] + x[size_t(n) + 2 * k + 1];
      const double w = (P.arcConstraints[cons[k]].length + 1e-6) / (v + o.delta);
      solver.setObjCoeff(n + 2 * int(k), w);
      solver.setObjCoeff(n + 2 * int(k) + 1, w);
    }
    solver.resolve();
    ++S.lps;
    if (!solver.isProvenOptimal()) return S;
  }
  const double* x = solver.getColSolution();
  for (uint32_t k = 0; k < cons.size(); ++k)
    if (x[size_t(n) + 2 * k] + x[size_t(n) + 2 * k + 1] > o.tolerance) S.dropped.push_back(cons[k]);
  S.solved = true;
  return S;
}

}  // namespace rectatlas::core::sizing
