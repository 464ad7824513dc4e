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

namespace {

RatioSelection selectOnce(const SizingProblem& P, const std::vector<uint8_t>& active,
                          const RatioSelectionOptions& o, bool withPatchRows);

}  // namespace

RatioSelection selectRatioDrops(const SizingProblem& P, const std::vector<uint8_t>& active,
                                const RatioSelectionOptions& o) {
  if (!(o.bound >= 1) || !std::isfinite(o.bound))
    throw InvalidInput("ratio selection bound " + std::to_string(o.bound) + ": must be at least 1");
  if (!std::isfinite(o.patchBound) || o.patchBound < 0 || (o.patchBound > 0 && o.patchBound < 1))
    throw InvalidInput("patch bound " + std::to_string(o.patchBound) + ": must be 0 (off) or at least 1");
  if (o.patchBound == 0) return selectOnce(P, active, o, false);
  RatioSelection S = selectOnce(P, active, o, true);
  if (S.solved) return S;
  const uint32_t lps = S.lps;
  S = selectOnce(P, active, o, false);
  S.lps += lps;
  S.patchRowsDropped = true;
  return S;
}

namespace {

RatioSelection selectOnce(const SizingProblem& P, const std::vector<uint8_t>& active,
                          const RatioSelectionOptions& o, bool withPatchRows) {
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
  const int cols = n + 2 * int(cons.size());
  // Each half-arc's box (see ratio_selection.h).
  std::vector<double> colLo(size_t(cols), 0), colHi(size_t(cols), std::numeric_limits<double>::max());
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
  // Patch bound rows (row index, coefficient) per half-arc, and their bounds.
  std::vector<std::vector<std::pair<int, double>>> patchTerms(static_cast<size_t>(n));
  std::vector<double> patchLo, patchHi;
  const int firstPatchRow = rectRows + int(cons.size());
  if (withPatchRows) {
    const double r = o.patchBound, inf = std::numeric_limits<double>::max();
    for (const SizingPatch& p : P.patches) {
      double t[4] = {0, 0, 0, 0}, lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
      for (uint32_t s = 0; s < 4; ++s)
        for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
          const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
          t[s] += P.target[h], lo[s] += colLo[h], hi[s] += colHi[h];
        }
      const double T[2] = {0.5 * (t[0] + t[2]), 0.5 * (t[1] + t[3])};
      const bool on[2] = {T[0] >= o.minTarget, T[1] >= o.minTarget};
      // The range of W (H) that both sides' boxes and the patch bound allow.
      double L[2], U[2];
      for (uint32_t d = 0; d < 2; ++d) {
        L[d] = std::max(lo[d], lo[d + 2]), U[d] = std::min(hi[d], hi[d + 2]);
        if (on[d]) L[d] = std::max(L[d], T[d] / r), U[d] = std::min(U[d], T[d] * r);
      }
      const bool aspect = on[0] && on[1];
      if ((on[0] && L[0] > U[0]) || (on[1] && L[1] > U[1]) ||
          (aspect && (L[0] / T[0] > r * U[1] / T[1] || L[1] / T[1] > r * U[0] / T[0]))) {
        ++S.patchesLeftOut;
        continue;
      }
      auto addRow = [&](double rowLo, double rowHi, double a0, double a1) {
        const int row = firstPatchRow + int(patchLo.size());
        patchLo.push_back(rowLo), patchHi.push_back(rowHi);
        for (uint32_t d = 0; d < 2; ++d) {
          const double a = d == 0 ? a0 : a1;
          if (a == 0) continue;
          for (uint32_t i = 0; i < p.sideCount[d]; ++i)
            patchTerms[P.sideHalfArcs[p.sideFirst[d] + i]].push_back({row, a});
        }
      };
      if (on[0]) addRow(T[0] / r, T[0] * r, 1, 0);
      if (on[1]) addRow(T[1] / r, T[1] * r, 0, 1);
      if (aspect) {
        addRow(-inf, 0, 1 / T[0], -r / T[1]);
        addRow(0, inf, 1 / T[0], -1 / (r * T[1]));
      }
    }
    S.patchRows = uint32_t(patchLo.size());
  }
  const int rows = firstPatchRow + int(patchLo.size());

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
  for (int h = 0; h < n; ++h) col[size_t(h)].insert(col[size_t(h)].end(), patchTerms[h].begin(), patchTerms[h].end());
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
  std::vector<double> obj(size_t(cols), 0);
  for (uint32_t k = 0; k < cons.size(); ++k) {
    // A tiny constant keeps zero-length arcs from being free (as the feasibility relaxation).
    const double w = P.arcConstraints[cons[k]].length + 1e-6;
    obj[size_t(n) + 2 * k] = obj[size_t(n) + 2 * k + 1] = w;
  }
  std::vector<double> rowLo(size_t(rows), 0), rowHi(size_t(rows), 0);
  for (size_t k = 0; k < patchLo.size(); ++k)
    rowLo[size_t(firstPatchRow) + k] = patchLo[k], rowHi[size_t(firstPatchRow) + k] = patchHi[k];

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

}  // namespace

}  // namespace rectatlas::core::sizing
