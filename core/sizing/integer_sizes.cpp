// Paper §4.2-4.4: integer sizes. Union-find merging, closed-form components, an Eigen KKT
// relaxation and one exact CBC MILP (piecewise-linear on integer breakpoints; its LP first), the
// windowed LP with the repair of its half-integral vertex for large components, and the
// feasibility / ratio / parity relaxations. See integer_sizes.h for the method and why it is
// exact.
#include "rectatlas/core/sizing/integer_sizes.h"

#include <coin/CbcModel.hpp>
#include <coin/Cbc_C_Interface.h>
#include <coin/OsiClpSolverInterface.hpp>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/sizing/ratio_selection.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core::sizing {

void SizeOptions::setRatioSelection(double bound) {
  if (!std::isfinite(bound) || bound < 0 || (bound > 0 && bound < 1))
    throw InvalidInput("ratio selection bound " + std::to_string(bound) + ": must be 0 (off) or at least 1");
  ratioSelection = bound > 0;
  if (ratioSelection) selectionBound = bound;
  ratioReweights = ratioSelection ? 3 : 0;
  selectionMaxMipLevel = std::numeric_limits<uint32_t>::max();
  patchBoundMaxMipLevel = std::numeric_limits<uint32_t>::max();
}

void SizeOptions::setPatchBound(double bound) {
  if (!std::isfinite(bound) || bound < 0 || (bound > 0 && bound < 1))
    throw InvalidInput("patch bound " + std::to_string(bound) + ": must be 0 (off) or at least 1");
  patchBound = bound;
  patchBoundMaxMipLevel = std::numeric_limits<uint32_t>::max();
}

SizeOptions SizeOptions::atMipLevel(uint32_t level) const {
  SizeOptions o = *this;
  if (level > selectionMaxMipLevel) o.ratioSelection = false, o.ratioReweights = 0;
  if (level > patchBoundMaxMipLevel) o.patchBound = 0;
  return o;
}

const char* toString(SolverStatus status) {
  switch (status) {
    case SolverStatus::Optimal: return "optimal";
    case SolverStatus::TimeLimited: return "time_limited";
    case SolverStatus::Fallback: return "fallback";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::max();
constexpr int kDirectColumns = 400;  // models up to this size skip the CbcMain driver

// 1 / (t/2)^2 (METHOD-NOTES), with t clamped to >= 1 texel: no length can be below 1, and an arc
// whose target is a fraction of a texel must not outweigh the whole system.
double weight(double t) {
  t = std::max(t, 1.0);
  return 4.0 / (t * t);
}

// lo <= sum_k coef_k * X_k <= hi over merged variables: lo = hi = 0 for the rectangle and arc
// constraints; the patch-level bound's rows (patch set) are inequalities, and the least-squares
// relaxation holds a one-sided one at its bound (kkt), the side the patch broke.
struct Row {
  std::vector<std::pair<uint32_t, double>> terms;
  double lo = 0, hi = 0;
  bool hasKkt = true;
  double kkt = 0;
  uint32_t patch = kInvalidIndex;  // a patch-level bound's row: its patch
};

// The patch-level bound (SizeOptions::patchBound): per patch its targets, the bounds that apply
// (targets of at least ratioMinTarget), and the integer intervals [lo, hi] of its width W (d = 0)
// and height H (d = 1) in the system (lazily: tightened where a solve broke the bound; +-kInf:
// none; rows[p]: the patch has rows).
enum BoundBit : uint8_t {
  kWidthLo = 1, kWidthHi = 2, kHeightLo = 4, kHeightHi = 8, kAspectLo = 16, kAspectHi = 32,
};
struct PatchBounds {
  double r = 0;
  std::vector<double> Tw, Th;
  std::vector<uint8_t> applies, rows;
  std::vector<double> lo[2], hi[2];
  bool any() const { return r > 0; }
  void clear(uint32_t p) {
    rows[p] = 0;
    for (uint32_t d = 0; d < 2; ++d) lo[d][p] = -kInf, hi[d][p] = kInf;
  }
};

// A bound row over raw half-arcs: lo <= sum a x_h <= hi.
struct RawRow {
  std::vector<std::pair<uint32_t, double>> terms;
  double lo = 0, hi = 0;
  bool hasKkt = false;
  double kkt = 0;
};

// The rows of patch p's bound in the system: lo <= W <= hi over side 0's half-arcs, the same for
// H over side 1's, where an interval is set. The least-squares relaxation holds a one-sided row at
// its bound (the side a solve broke); a two-sided one has no kkt value.
std::vector<RawRow> boundRows(const SizingProblem& P, const PatchBounds& B, uint32_t p) {
  std::vector<RawRow> rows;
  if (!B.rows[p]) return rows;
  const SizingPatch& sp = P.patches[p];
  for (uint32_t d = 0; d < 2; ++d) {
    const double lo = B.lo[d][p], hi = B.hi[d][p];
    if (lo == -kInf && hi == kInf) continue;
    RawRow row;
    for (uint32_t i = 0; i < sp.sideCount[d]; ++i) row.terms.push_back({P.sideHalfArcs[sp.sideFirst[d] + i], 1.0});
    row.lo = lo, row.hi = hi;
    row.hasKkt = lo == -kInf || hi == kInf;
    row.kkt = lo == -kInf ? hi : lo;
    rows.push_back(std::move(row));
  }
  return rows;
}

// Tightens patch p's intervals so that no length vector like x breaks `bits` again: the width or
// height bound itself ([ceil(T / r), floor(T r)]), or, for the aspect, its excess k / r split
// evenly between W and H (f = sqrt(k / r)): W <= floor(W_x / f), H >= ceil(H_x f) for k > r (the
// mirror for k < 1 / r), every point of which has k <= r. The aspect row itself would join the
// width and height components of the patch (see integer_sizes.h). Returns false when an interval
// became empty or lies below its sides' half-arc counts; `changed`: whether an interval moved.
bool tightenBounds(const SizingProblem& P, PatchBounds& B, uint32_t p, const std::vector<int32_t>& x,
                   uint8_t bits, bool& changed) {
  const SizingPatch& sp = P.patches[p];
  double W = 0, H = 0;
  for (uint32_t i = 0; i < sp.sideCount[0]; ++i) W += x[P.sideHalfArcs[sp.sideFirst[0] + i]];
  for (uint32_t i = 0; i < sp.sideCount[1]; ++i) H += x[P.sideHalfArcs[sp.sideFirst[1] + i]];
  const double r = B.r, Tw = B.Tw[p], Th = B.Th[p], eps = 1e-9;
  double lo[2] = {B.lo[0][p], B.lo[1][p]}, hi[2] = {B.hi[0][p], B.hi[1][p]};
  if (bits & kWidthLo) lo[0] = std::max(lo[0], std::ceil(Tw / r - eps));
  if (bits & kWidthHi) hi[0] = std::min(hi[0], std::floor(Tw * r + eps));
  if (bits & kHeightLo) lo[1] = std::max(lo[1], std::ceil(Th / r - eps));
  if (bits & kHeightHi) hi[1] = std::min(hi[1], std::floor(Th * r + eps));
  const double k = (W / Tw) / (H / Th);
  if (bits & kAspectHi) {
    const double f = std::sqrt(k / r);
    hi[0] = std::min(hi[0], std::floor(W / f + eps));
    lo[1] = std::max(lo[1], std::ceil(H * f - eps));
  }
  if (bits & kAspectLo) {
    const double f = std::sqrt(1 / (k * r));
    lo[0] = std::max(lo[0], std::ceil(W * f - eps));
    hi[1] = std::min(hi[1], std::floor(H / f + eps));
  }
  changed = false;
  for (uint32_t d = 0; d < 2; ++d) {
    changed = changed || lo[d] != B.lo[d][p] || hi[d] != B.hi[d][p];
    B.lo[d][p] = lo[d], B.hi[d][p] = hi[d];
  }
  B.rows[p] = 1;
  const double count[2] = {double(std::max(sp.sideCount[0], sp.sideCount[2])),
                           double(std::max(sp.sideCount[1], sp.sideCount[3]))};
  for (uint32_t d = 0; d < 2; ++d)
    if (lo[d] > hi[d] || hi[d] < count[d]) return false;
  return true;
}

// The rows of patch p's bound that the lengths x break (within a relative 1e-6), of those that
// apply.
uint8_t brokenBounds(const SizingProblem& P, const PatchBounds& B, uint32_t p,
                     const std::vector<int32_t>& x) {
  const SizingPatch& sp = P.patches[p];
  double W = 0, H = 0;
  for (uint32_t i = 0; i < sp.sideCount[0]; ++i) W += x[P.sideHalfArcs[sp.sideFirst[0] + i]];
  for (uint32_t i = 0; i < sp.sideCount[1]; ++i) H += x[P.sideHalfArcs[sp.sideFirst[1] + i]];
  const double r = B.r, tol = 1e-6, Tw = B.Tw[p], Th = B.Th[p];
  uint8_t bits = 0;
  if (W < Tw / r * (1 - tol)) bits |= kWidthLo;
  if (W > Tw * r * (1 + tol)) bits |= kWidthHi;
  if (H < Th / r * (1 - tol)) bits |= kHeightLo;
  if (H > Th * r * (1 + tol)) bits |= kHeightHi;
  const double k = (W / Tw) / (H / Th);
  if (k < (1 - tol) / r) bits |= kAspectLo;
  if (k > r * (1 + tol)) bits |= kAspectHi;
  return bits & B.applies[p];
}

// Whether patch p's bound (the rows in `bits`) has an integer point at all: W at least the
// half-arc count of sides 0 and 2 (each length >= 1), H of sides 1 and 3.
bool boundHasIntegerPoint(const SizingProblem& P, const PatchBounds& B, uint32_t p, uint8_t bits,
                          int32_t maxLength) {
  const SizingPatch& sp = P.patches[p];
  const double r = B.r, Tw = B.Tw[p], Th = B.Th[p], eps = 1e-9;
  double wLo = std::max(sp.sideCount[0], sp.sideCount[2]), wHi = maxLength;
  double hLo = std::max(sp.sideCount[1], sp.sideCount[3]), hHi = maxLength;
  if (bits & kWidthLo) wLo = std::max(wLo, std::ceil(Tw / r - eps));
  if (bits & kWidthHi) wHi = std::min(wHi, std::floor(Tw * r + eps));
  if (bits & kHeightLo) hLo = std::max(hLo, std::ceil(Th / r - eps));
  if (bits & kHeightHi) hHi = std::min(hHi, std::floor(Th * r + eps));
  if (wLo > wHi || hLo > hHi) return false;
  if (!(bits & (kAspectLo | kAspectHi))) return true;
  for (double W = wLo; W <= std::min(wHi, wLo + 1e5); ++W) {
    double lo = hLo, hi = hHi;
    if (bits & kAspectHi) lo = std::max(lo, std::ceil(Th * W / (r * Tw) - eps));
    if (bits & kAspectLo) hi = std::min(hi, std::floor(r * Th * W / Tw + eps));
    if (lo <= hi) return true;
  }
  return false;
}

// The system after union-find: per merged variable f(X) = W X^2 - 2 B X (+ const). Half-arc h
// is coef[h] X[varOf[h]] with coef a power of two >= 1: x2 arc constraints (§4.3) merge like x1
// ones, the coarser half-arc being the variable, so no x2 constraint needs a row unless it closes
// an inconsistent cycle.
struct Merged {
  std::vector<uint32_t> varOf;  // per half-arc
  std::vector<double> coef;     // per half-arc: 1, 2, 4, ...
  std::vector<double> W, B;
  std::vector<Row> rows;
};

void addRow(std::vector<Row>& rows, std::vector<std::pair<uint32_t, double>> terms,
            const RawRow* bound = nullptr, uint32_t patch = kInvalidIndex) {
  std::sort(terms.begin(), terms.end());
  std::vector<std::pair<uint32_t, double>> merged;
  for (const auto& t : terms) {
    if (!merged.empty() && merged.back().first == t.first)
      merged.back().second += t.second;
    else
      merged.push_back(t);
  }
  std::erase_if(merged, [](const auto& t) { return t.second == 0; });
  if (merged.empty()) return;
  Row row;
  row.terms = std::move(merged);
  if (bound) {
    row.lo = bound->lo, row.hi = bound->hi, row.hasKkt = bound->hasKkt, row.kkt = bound->kkt;
    row.patch = patch;
  }
  rows.push_back(std::move(row));
}

// Union-find with power-of-two ratios: x_h = 2^exp(h) x_root(h). Roots are the smallest index
// (deterministic).
class RatioUnionFind {
 public:
  explicit RatioUnionFind(uint32_t n) : parent_(n), exp_(n, 0) {
    for (uint32_t i = 0; i < n; ++i) parent_[i] = i;
  }
  uint32_t find(uint32_t h) {
    if (parent_[h] == h) return h;
    const uint32_t p = parent_[h];
    const uint32_t r = find(p);
    exp_[h] += exp_[p];
    parent_[h] = r;
    return r;
  }
  int32_t exponent(uint32_t h) { find(h); return exp_[h]; }
  // x_b = 2^k x_a. Returns false when a and b are already joined with another ratio.
  bool unite(uint32_t a, uint32_t b, int32_t k) {
    const uint32_t ra = find(a), rb = find(b);
    const int32_t ea = exp_[a], eb = exp_[b];
    if (ra == rb) return eb - ea == k;
    // x_rb = 2^(ea + k - eb) x_ra
    if (ra < rb) {
      parent_[rb] = ra, exp_[rb] = ea + k - eb;
    } else {
      parent_[ra] = rb, exp_[ra] = eb - k - ea;
    }
    return true;
  }

 private:
  std::vector<uint32_t> parent_;
  std::vector<int32_t> exp_;
};

Merged mergeSystem(const SizingProblem& P, const std::vector<uint8_t>& active,
                   const std::vector<double>& weightScale, const PatchBounds& bounds) {
  const uint32_t n = P.halfArcCount();
  RatioUnionFind uf(n);
  std::vector<uint8_t> asRow(P.arcConstraints.size(), 0);
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c)
    if (active[c]) {
      const ArcConstraint& a = P.arcConstraints[c];
      asRow[c] = !uf.unite(a.a, a.b, a.multiplier == 2 ? 1 : 0);
    }
  std::vector<uint8_t> rectRow(P.patches.size() * 2, 0);
  for (uint32_t p = 0; p < P.patches.size(); ++p)
    for (uint32_t s = 0; s < 2; ++s)
      if (P.patches[p].sideCount[s] == 1 && P.patches[p].sideCount[s + 2] == 1)
        rectRow[2 * p + s] = !uf.unite(P.sideHalfArcs[P.patches[p].sideFirst[s]],
                                       P.sideHalfArcs[P.patches[p].sideFirst[s + 2]], 0);

  Merged M;
  M.varOf.assign(n, kInvalidIndex);
  M.coef.assign(n, 1.0);
  std::vector<uint32_t> rootVar(n, kInvalidIndex);
  std::vector<int32_t> minExp(n, std::numeric_limits<int32_t>::max());
  for (uint32_t h = 0; h < n; ++h) {
    const uint32_t r = uf.find(h);
    minExp[r] = std::min(minExp[r], uf.exponent(h));
  }
  for (uint32_t h = 0; h < n; ++h) {
    const uint32_t r = uf.find(h);
    if (rootVar[r] == kInvalidIndex) {
      rootVar[r] = static_cast<uint32_t>(M.W.size());
      M.W.push_back(0);
      M.B.push_back(0);
    }
    const uint32_t v = M.varOf[h] = rootVar[r];
    const double c = M.coef[h] = std::ldexp(1.0, uf.exponent(h) - minExp[r]);
    const double w = weight(P.target[h]) * weightScale[h];
    M.W[v] += w * c * c;
    M.B[v] += w * c * P.target[h];
  }
  for (uint32_t p = 0; p < P.patches.size(); ++p)
    for (uint32_t s = 0; s < 2; ++s) {
      const SizingPatch& sp = P.patches[p];
      if (sp.sideCount[s] == 1 && sp.sideCount[s + 2] == 1 && !rectRow[2 * p + s]) continue;
      std::vector<std::pair<uint32_t, double>> terms;
      for (uint32_t i = 0; i < sp.sideCount[s]; ++i) {
        const uint32_t h = P.sideHalfArcs[sp.sideFirst[s] + i];
        terms.push_back({M.varOf[h], M.coef[h]});
      }
      for (uint32_t i = 0; i < sp.sideCount[s + 2]; ++i) {
        const uint32_t h = P.sideHalfArcs[sp.sideFirst[s + 2] + i];
        terms.push_back({M.varOf[h], -M.coef[h]});
      }
      addRow(M.rows, std::move(terms));
    }
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c) {
    const ArcConstraint& a = P.arcConstraints[c];
    if (active[c] && asRow[c])
      addRow(M.rows, {{M.varOf[a.a], double(a.multiplier) * M.coef[a.a]},
                      {M.varOf[a.b], -M.coef[a.b]}});
  }
  if (bounds.any())
    for (uint32_t p = 0; p < P.patches.size(); ++p)
      for (const RawRow& raw : boundRows(P, bounds, p)) {
        std::vector<std::pair<uint32_t, double>> terms;
        for (const auto& [h, a] : raw.terms) terms.push_back({M.varOf[h], a * M.coef[h]});
        addRow(M.rows, std::move(terms), &raw, p);
      }
  return M;
}

// argmin over integers in [1, maxLength] of W X^2 - 2 B X.
int32_t bestInteger(double W, double B, int32_t maxLength) {
  const double c = std::clamp(B / W, 1.0, double(maxLength));
  const int32_t lo = static_cast<int32_t>(std::floor(c)), hi = std::min(lo + 1, maxLength);
  auto f = [&](int32_t x) { return W * x * x - 2 * B * x; };
  return f(hi) < f(lo) ? hi : lo;
}

// Equality-constrained least squares over the variables `vars` (§4.4's relaxation): minimise
// sum W X^2 - 2 B X s.t. rows, via the quasi-definite KKT matrix [2W A^T; A -eps I].
std::vector<double> relaxedOptimum(const Merged& M, const std::vector<uint32_t>& vars,
                                   const std::vector<uint32_t>& rows,
                                   const std::vector<uint32_t>& local) {
  // Rows without a value to hold (a patch bound's row with both sides in) are left out.
  std::vector<uint32_t> held;
  for (uint32_t k : rows)
    if (M.rows[k].hasKkt) held.push_back(k);
  const int n = static_cast<int>(vars.size()), r = static_cast<int>(held.size());
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + r);
  for (int i = 0; i < n; ++i) {
    trip.emplace_back(i, i, 2 * M.W[vars[i]]);
    rhs[i] = 2 * M.B[vars[i]];
  }
  for (int k = 0; k < r; ++k) {
    rhs[n + k] = M.rows[held[k]].kkt;
    for (const auto& [v, coef] : M.rows[held[k]].terms) {
      trip.emplace_back(n + k, int(local[v]), coef);
      trip.emplace_back(int(local[v]), n + k, coef);
    }
    trip.emplace_back(n + k, n + k, -1e-9);
  }
  Eigen::SparseMatrix<double> K(n + r, n + r);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
  std::vector<double> x(n);
  if (ldlt.info() == Eigen::Success) {
    const Eigen::VectorXd sol = ldlt.solve(rhs);
    for (int i = 0; i < n; ++i) x[i] = sol[i];
  }
  for (int i = 0; i < n; ++i)
    if (ldlt.info() != Eigen::Success || !std::isfinite(x[i])) x[i] = M.B[vars[i]] / M.W[vars[i]];
  return x;
}

// Integer breakpoints for one variable: dense within 4 of each centre, geometric beyond.
std::vector<int32_t> breakpoints(double c1, double c2, int32_t maxLength) {
  // The far end stays within 8x of the centres: beyond it the last secant extends linearly (a
  // lower bound of the quadratic), which keeps the MILP's coefficients in a sane range.
  const int32_t far = std::min<int32_t>(maxLength, int32_t(16 + 8 * std::max({c1, c2, 1.0})));
  std::vector<int32_t> b = {1, far};
  for (double c : {c1, c2}) {
    c = std::clamp(c, 1.0, double(maxLength));
    const int32_t f = static_cast<int32_t>(std::floor(c));
    for (int32_t k = f - 2; k <= f + 3; ++k) b.push_back(k);
    for (double r : {0.25, 0.5, 0.75, 1.5, 2.0, 4.0})
      b.push_back(static_cast<int32_t>(std::lround(c * r)));
  }
  std::erase_if(b, [&](int32_t k) { return k < 1 || k > far; });
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

// A MILP in CBC from row-wise triplets. Rows: lo <= a x <= hi.
struct Milp {
  std::vector<double> colLo, colHi, obj;
  std::vector<uint8_t> integer;
  std::vector<double> rowLo, rowHi;
  std::vector<std::vector<std::pair<int, double>>> cols;  // per column: (row, coef)

  int addCol(double lo, double hi, double c, bool isInt) {
    colLo.push_back(lo), colHi.push_back(hi), obj.push_back(c), integer.push_back(isInt);
    cols.emplace_back();
    return int(obj.size()) - 1;
  }
  int addRow(double lo, double hi, std::initializer_list<std::pair<int, double>> terms) {
    const int r = int(rowLo.size());
    rowLo.push_back(lo), rowHi.push_back(hi);
    for (const auto& [c, a] : terms) cols[c].push_back({r, a});
    return r;
  }
  void addTerm(int row, int col, double a) { cols[col].push_back({row, a}); }

  enum class Outcome { Optimal, TimeLimited, Infeasible, Failed };
  // The constraint matrix in column-major (CSC) form, as Clp and Cbc load it.
  struct ColumnMatrix {
    std::vector<int> start = {0}, index;
    std::vector<double> value;
  };
  ColumnMatrix columnMatrix() const {
    ColumnMatrix m;
    for (const auto& col : cols) {
      for (const auto& [r, a] : col) m.index.push_back(r), m.value.push_back(a);
      m.start.push_back(int(m.index.size()));
    }
    return m;
  }

  // Loads the whole problem (matrix, bounds, objective) into a quiet Clp solver.
  void loadInto(OsiClpSolverInterface& solver, const ColumnMatrix& m) const {
    solver.messageHandler()->setLogLevel(0);
    solver.loadProblem(int(obj.size()), int(rowLo.size()), m.start.data(), m.index.data(), m.value.data(),
                       colLo.data(), colHi.data(), obj.data(), rowLo.data(), rowHi.data());
  }

  // The LP relaxation (Clp's dual simplex): Optimal, Infeasible or Failed; x the column values.
  Outcome solveLp(std::vector<double>& x) const {
    const int ncols = int(obj.size());
    OsiClpSolverInterface solver;
    loadInto(solver, columnMatrix());
    solver.setHintParam(OsiDoDualInInitial, true, OsiHintDo);
    solver.initialSolve();
    if (solver.isProvenOptimal()) {
      x.assign(solver.getColSolution(), solver.getColSolution() + ncols);
      return Outcome::Optimal;
    }
    return solver.isProvenPrimalInfeasible() ? Outcome::Infeasible : Outcome::Failed;
  }

  // Solves; x receives the column values (rounded for integer columns).
  // start: a feasible integer point given to CBC as its first incumbent (direct path only).
  Outcome solve(double seconds, std::vector<double>& x, bool direct = false,
                const std::vector<double>* startPoint = nullptr, int maxNodes = -1) const {
    const ColumnMatrix m = columnMatrix();
    // Small models go to CbcModel's branch and bound directly (no CbcMain driver: its set-up
    // costs tens of milliseconds per model, and most components have a handful of variables);
    // larger ones to the full driver with its cuts and heuristics.
    const int ncols = int(obj.size()), nrows = int(rowLo.size());
    Outcome outcome = Outcome::Failed;
    if (direct || startPoint || maxNodes >= 0 || ncols <= kDirectColumns) {
      OsiClpSolverInterface solver;
      loadInto(solver, m);
      for (int c = 0; c < ncols; ++c)
        if (integer[c]) solver.setInteger(c);
      CbcModel model(solver);
      model.setLogLevel(0);
      model.messageHandler()->setLogLevel(0);
      model.setAllowableGap(1e-7);
      model.setAllowableFractionGap(0);
      model.setMaximumSeconds(seconds);
      if (maxNodes >= 0) model.setMaximumNodes(maxNodes);
      if (startPoint) {
        double startValue = 0;
        for (int c = 0; c < ncols; ++c) startValue += obj[c] * (*startPoint)[c];
        model.setBestSolution(startPoint->data(), ncols, startValue, true);
      }
      model.branchAndBound();
      const double* sol = model.bestSolution();
      if (model.isProvenOptimal() && sol) outcome = Outcome::Optimal;
      else if (model.isProvenInfeasible()) outcome = Outcome::Infeasible;
      else if (sol) outcome = Outcome::TimeLimited;
      if (sol) x.assign(sol, sol + ncols);
    } else {
      Cbc_Model* model = Cbc_newModel();
      Cbc_loadProblem(model, ncols, nrows, m.start.data(), m.index.data(), m.value.data(), colLo.data(),
                      colHi.data(), obj.data(), rowLo.data(), rowHi.data());
      for (int c = 0; c < ncols; ++c)
        if (integer[c]) Cbc_setInteger(model, c);
      Cbc_setLogLevel(model, 0);
      Cbc_setParameter(model, "log", "0");
      Cbc_setParameter(model, "slog", "0");
      Cbc_setAllowableGap(model, 1e-7);
      Cbc_setAllowableFractionGap(model, 0);
      Cbc_setMaximumSeconds(model, seconds);
      Cbc_solve(model);
      const double* sol = Cbc_bestSolution(model);
      if (Cbc_isProvenOptimal(model) && sol) outcome = Outcome::Optimal;
      else if (Cbc_isProvenInfeasible(model)) outcome = Outcome::Infeasible;
      else if (sol) outcome = Outcome::TimeLimited;
      if (sol) x.assign(sol, sol + ncols);
      Cbc_deleteModel(model);
    }
    for (size_t c = 0; c < x.size(); ++c)
      if (integer[c]) x[c] = std::round(x[c]);
    return outcome;
  }
};

// Components of merged variables linked by rows; returns per-variable component (kInvalidIndex
// for variables in no row) and per-component row lists.
struct Components {
  std::vector<uint32_t> ofVar;
  std::vector<std::vector<uint32_t>> vars, rows;
};

Components findComponents(const Merged& M) {
  const uint32_t n = static_cast<uint32_t>(M.W.size());
  UnionFind uf(n);
  std::vector<uint8_t> inRow(n, 0);
  for (const Row& r : M.rows)
    for (const auto& [v, a] : r.terms) uf.unite(v, r.terms.front().first), inRow[v] = 1;
  Components C;
  C.ofVar.assign(n, kInvalidIndex);
  std::vector<uint32_t> rootComp(n, kInvalidIndex);
  for (uint32_t v = 0; v < n; ++v) {
    if (!inRow[v]) continue;
    const uint32_t r = uf.find(v);
    if (rootComp[r] == kInvalidIndex) {
      rootComp[r] = static_cast<uint32_t>(C.vars.size());
      C.vars.emplace_back();
      C.rows.emplace_back();
    }
    C.ofVar[v] = rootComp[r];
    C.vars[rootComp[r]].push_back(v);
  }
  for (uint32_t k = 0; k < M.rows.size(); ++k) C.rows[C.ofVar[M.rows[k].terms.front().first]].push_back(k);
  return C;
}

// The breakpoint form over variables `vars` (local[v] their index there) and rows `rows`: columns
// 0..n-1 the lengths in [1, maxLength] (integer when `integer`), n..2n-1 each length's objective
// term e_i, the rows as equalities, and e_i above every secant of W x^2 - 2 B x between
// consecutive breakpoints around relaxed[i] (the objective sum e_i is exact at the breakpoints).
Milp breakpointModel(const Merged& M, const std::vector<uint32_t>& vars,
                     const std::vector<uint32_t>& rows, const std::vector<uint32_t>& local,
                     const std::vector<double>& relaxed, const SizeOptions& o, bool integer) {
  Milp milp;
  const int n = int(vars.size());
  for (int i = 0; i < n; ++i) milp.addCol(1, o.maxLength, 0, integer);
  for (int i = 0; i < n; ++i) milp.addCol(-kInf, kInf, 1, false);
  for (uint32_t k : rows) {
    const int r = milp.addRow(M.rows[k].lo, M.rows[k].hi, {});
    for (const auto& [v, a] : M.rows[k].terms) milp.addTerm(r, int(local[v]), a);
  }
  for (int i = 0; i < n; ++i) {
    const double W = M.W[vars[i]], B = M.B[vars[i]];
    auto f = [&](double x) { return W * x * x - 2 * B * x; };
    const std::vector<int32_t> bp = breakpoints(relaxed[i], B / W, o.maxLength);
    // e_i >= f(k0) + s (X - k0) for consecutive breakpoints k0 < k1, s the secant slope.
    for (size_t j = 0; j + 1 < bp.size(); ++j) {
      const double k0 = bp[j], k1 = bp[j + 1], s = (f(k1) - f(k0)) / (k1 - k0);
      milp.addRow(f(k0) - s * k0, kInf, {{n + i, 1.0}, {i, -s}});
    }
  }
  return milp;
}

// The distortion MILP over the given components (one model); X receives integer values.
Milp::Outcome solveComponents(const Merged& M, const Components& C,
                              const std::vector<uint32_t>& comps, const SizeOptions& o,
                              std::vector<int32_t>& X, uint32_t* milpVars, uint32_t* milpRows) {
  std::vector<uint32_t> vars, rows;
  for (uint32_t c : comps) {
    vars.insert(vars.end(), C.vars[c].begin(), C.vars[c].end());
    rows.insert(rows.end(), C.rows[c].begin(), C.rows[c].end());
  }
  std::vector<uint32_t> local(M.W.size(), kInvalidIndex);
  for (uint32_t i = 0; i < vars.size(); ++i) local[vars[i]] = i;
  const std::vector<double> relaxed = relaxedOptimum(M, vars, rows, local);

  Milp milp = breakpointModel(M, vars, rows, local, relaxed, o, true);
  const int n = int(vars.size());
  if (milpVars) *milpVars += 2 * n;
  if (milpRows) *milpRows += uint32_t(milp.rowLo.size());
  std::vector<double> x;
  // The LP first: an integral vertex is the MILP's optimum (the same model without the
  // integrality), as it is for most components (rows of +-1 between two patches), and costs no
  // branch and bound (CBC's set-up per model dominated fg_cg57_hd_86k's 5,000 components).
  if (milp.solveLp(x) == Milp::Outcome::Optimal) {
    bool integral = true;
    for (int i = 0; i < n && integral; ++i) integral = std::abs(x[i] - std::round(x[i])) <= 1e-9;
    if (integral) {
      for (int i = 0; i < n; ++i) X[vars[i]] = static_cast<int32_t>(std::lround(x[i]));
      return Milp::Outcome::Optimal;
    }
  }
  const Milp::Outcome out = milp.solve(o.secondsLimit, x);
  if (out == Milp::Outcome::Optimal || out == Milp::Outcome::TimeLimited)
    for (int i = 0; i < n; ++i) X[vars[i]] = static_cast<int32_t>(x[i]);
  return out;
}

// The windowed model (integer_sizes.h, method (4)) of the merged variables `vars`: x_i = L_i +
// sum_j z_ij (binary z_ij of cost f_i(L_i + j) - f_i(L_i + j - 1), increasing since f_i is
// convex, so the cheapest z of a given count is a prefix and the LP needs no ordering rows),
// L_i and the top within `window` of center[i]. Rows are `rows`; a variable of a row that is not
// in `vars` is fixed at fixed[v] (its term moves to the right-hand side).
struct Window {
  Milp milp;
  std::vector<int32_t> base;
  std::vector<int> firstCol;  // per variable of `vars`, and one past the last

  // x_i from column values.
  int32_t value(size_t i, const std::vector<double>& x) const {
    int32_t v = base[i];
    for (int col = firstCol[i]; col < firstCol[i + 1]; ++col) v += int32_t(std::lround(x[col]));
    return v;
  }
  double lpValue(size_t i, const double* x) const {
    double v = base[i];
    for (int col = firstCol[i]; col < firstCol[i + 1]; ++col) v += x[col];
    return v;
  }
};

// The box of x: [floor(c) - window + 1, floor(c) + window] within [1, maxLength].
std::pair<int32_t, int32_t> windowBox(double center, int32_t window, int32_t maxLength) {
  const int32_t c = int32_t(std::floor(std::clamp(center, 1.0, double(maxLength))));
  return {std::max(1, c - window + 1), std::min(maxLength, c + window)};
}

Window buildWindow(const Merged& M, const std::vector<uint32_t>& vars,
                   const std::vector<uint32_t>& rows,
                   const std::vector<std::pair<int32_t, int32_t>>& box,
                   const std::vector<uint32_t>& local, const std::vector<int32_t>& fixed) {
  Window w;
  const size_t n = vars.size();
  w.base.resize(n);
  w.firstCol.resize(n + 1);
  for (size_t i = 0; i < n; ++i) {
    const double W = M.W[vars[i]], B = M.B[vars[i]];
    auto f = [&](double x) { return W * x * x - 2 * B * x; };
    w.base[i] = box[i].first;
    const int32_t top = box[i].second;
    w.firstCol[i] = int(w.milp.obj.size());
    for (int32_t v = w.base[i] + 1; v <= top; ++v) w.milp.addCol(0, 1, f(v) - f(v - 1), true);
  }
  w.firstCol[n] = int(w.milp.obj.size());
  for (uint32_t k : rows) {
    double rhs = 0;
    for (const auto& [v, a] : M.rows[k].terms)
      rhs -= a * (local[v] != kInvalidIndex ? w.base[local[v]] : fixed[v]);
    const Row& row = M.rows[k];
    const int r = w.milp.addRow(row.lo == -kInf ? -kInf : row.lo + rhs,
                                row.hi == kInf ? kInf : row.hi + rhs, {});
    for (const auto& [v, a] : M.rows[k].terms)
      if (local[v] != kInvalidIndex)
        for (int col = w.firstCol[local[v]]; col < w.firstCol[local[v] + 1]; ++col)
          w.milp.addTerm(r, col, a);
  }
  return w;
}

// The LP relaxation of the breakpoint form (solveComponents) over one component: lengths in
// [1, maxLength] with the piecewise-linear objective; empty when it has no solution.
std::vector<double> boundedCentre(const Merged& M, const std::vector<uint32_t>& vars,
                                  const std::vector<uint32_t>& rows,
                                  const std::vector<uint32_t>& local,
                                  const std::vector<double>& relaxed, const SizeOptions& o) {
  Milp milp = breakpointModel(M, vars, rows, local, relaxed, o, false);
  const int n = int(vars.size());
  std::vector<double> x;
  if (milp.solveLp(x) != Milp::Outcome::Optimal) return {};
  x.resize(size_t(n));
  return x;
}

// A component too large for the breakpoint MILP (SizeOptions::maxMilpVariables), or whose rows
// carry coefficients other than +-1: the same objective over the box of integers within
// `windowRadius` of its least-squares relaxation, in the windowed form above (the model is a
// few times smaller than the breakpoint form, which took CBC 1-4 s per solve at ~400
// variables). Infeasible means only that no solution lies in the box.
//
// First the LP relaxation of the windowed model (Clp, deterministic). Every variable appears in
// at most two rows with coefficient +-1, or once with +-2, in the layouts of the corpus (each arc
// lies between two patches): the rows are the incidence matrix of a bidirected graph, whose
// basic solutions are half-integral, and the LP's vertex is integral but for a few dozen
// variables on odd cycles (vox_bunny_9k: 50 of 4,723). An integral vertex is the optimum over
// the box. Otherwise those variables are repaired (WindowStats::repaired): a small MILP over
// the fractional variables and every variable sharing a row with them, grown ring by ring (1,
// 2, 4, ... rows away) until it has an integer point, with all other variables fixed at their
// integral LP values. Every rectangle and arc constraint of the component holds exactly; the
// objective is within `gap` of the LP bound. A repaired component of at most kImproveColumns
// columns is then solved whole with the repair as CBC's start (at least as good, counted
// time-limited when not proven; within SizeOptions::improveNodes nodes). The whole-component
// MILP of before (CBC within its time limit, no start: vox_bunny_9k's 4,723 variables found no
// integer point in 1 s, and its fallback made 99.9% of the cut length visible) remains for a
// repair that outgrows kRepairVariables.
struct WindowStats {
  bool repaired = false, improved = false, timeLimited = false, recentred = false;
  double gap = 0;  // objective minus the LP bound
  // Clusters of fractional variables (merged ids) whose ring has no integer point: the caller
  // drops one arc constraint of each (ArcDrop::Parity) and solves again.
  std::vector<std::vector<uint32_t>> unresolved;
};
constexpr int kImproveColumns = 2000;
constexpr int32_t kRepairStep = 1;
constexpr size_t kCentreVariables = 2000;
constexpr int kRepairNodes = 2000;  // branch-and-bound nodes of a ring's MILP (deterministic)
// Rounds (beyond maxRounds) in which odd cycles may lose an arc constraint; later ones take the
// fallback.
constexpr uint32_t kParityRounds = 6;

Milp::Outcome solveWindowed(const Merged& M, const Components& C, uint32_t comp,
                            const SizeOptions& o, std::vector<int32_t>& X, uint32_t* milpVars,
                            uint32_t* milpRows, bool direct, WindowStats* stats) {
  const std::vector<uint32_t>& vars = C.vars[comp];
  const std::vector<uint32_t>& rows = C.rows[comp];
  std::vector<uint32_t> local(M.W.size(), kInvalidIndex);
  for (uint32_t i = 0; i < vars.size(); ++i) local[vars[i]] = i;
  const std::vector<double> relaxed = relaxedOptimum(M, vars, rows, local);
  const int32_t window = int32_t(std::max<uint32_t>(1, o.windowRadius));
  const size_t n = vars.size();
  std::vector<std::pair<int32_t, int32_t>> fullBox(n);
  for (size_t i = 0; i < n; ++i) fullBox[i] = windowBox(relaxed[i], window, o.maxLength);
  Window full = buildWindow(M, vars, rows, fullBox, local, {});
  if (milpVars) *milpVars += uint32_t(full.milp.obj.size());
  if (milpRows) *milpRows += uint32_t(full.milp.rowLo.size());
  auto f = [&](uint32_t v, double x) { return M.W[v] * x * x - 2 * M.B[v] * x; };

  std::vector<double> lp;
  Milp::Outcome lpOut = full.milp.solveLp(lp);
  if (lpOut == Milp::Outcome::Infeasible) {
    // The least-squares relaxation has no sign bounds: where it puts lengths below 1 the box
    // around it may hold no point at all. Re-centre on the LP of the breakpoint form (lengths in
    // [1, maxLength], the objective's piecewise-linear interpolant) and try once more.
    // That LP has ~13 rows per variable: beyond kCentreVariables the box widens instead (4 and
    // 16 times the radius around the same centre; t2q_bunny_hr_33k: Clp took minutes on it).
    if (n <= kCentreVariables) {
      const std::vector<double> centre = boundedCentre(M, vars, rows, local, relaxed, o);
      if (centre.empty()) return Milp::Outcome::Infeasible;  // no real point either
      for (size_t i = 0; i < n; ++i) fullBox[i] = windowBox(centre[i], window, o.maxLength);
      full = buildWindow(M, vars, rows, fullBox, local, {});
      lpOut = full.milp.solveLp(lp);
    } else {
      for (int32_t wide : {4 * window, 16 * window}) {
        for (size_t i = 0; i < n; ++i) fullBox[i] = windowBox(relaxed[i], wide, o.maxLength);
        full = buildWindow(M, vars, rows, fullBox, local, {});
        lpOut = full.milp.solveLp(lp);
        if (lpOut != Milp::Outcome::Infeasible) break;
      }
    }
    if (lpOut == Milp::Outcome::Infeasible) return lpOut;
    if (stats) stats->recentred = true;
  }
  if (lpOut == Milp::Outcome::Infeasible) return lpOut;  // not even a real point in the box
  if (lpOut == Milp::Outcome::Optimal) {
    std::vector<double> value(n);
    std::vector<int32_t> rounded(M.W.size(), 0);
    std::vector<uint32_t> frac;
    double bound = 0;
    for (size_t i = 0; i < n; ++i) {
      value[i] = full.lpValue(i, lp.data());
      rounded[vars[i]] = int32_t(std::lround(value[i]));
      bound += f(vars[i], full.base[i]);  // the LP's objective: a bound over the box's integers
      for (int col = full.firstCol[i]; col < full.firstCol[i + 1]; ++col) bound += full.milp.obj[col] * lp[col];
      if (std::abs(value[i] - std::round(value[i])) > 1e-6) frac.push_back(uint32_t(i));
    }
    if (frac.empty()) {
      for (size_t i = 0; i < n; ++i) X[vars[i]] = rounded[vars[i]];
      return Milp::Outcome::Optimal;
    }
    // Rows of each variable (local ids).
    std::vector<std::vector<uint32_t>> rowsOf(n);
    for (uint32_t k : rows)
      for (const auto& [v, a] : M.rows[k].terms) rowsOf[local[v]].push_back(k);
    // Clusters: a fractional variable's ring is every variable sharing a row with it; the ring's
    // MILP has the rows of the ring. Fractional variables whose MILPs share a row are one cluster.
    std::vector<uint32_t> rowLocal(M.rows.size(), kInvalidIndex);
    for (uint32_t j = 0; j < rows.size(); ++j) rowLocal[rows[j]] = j;
    UnionFind rowUf(uint32_t(rows.size()));
    for (uint32_t i : frac)
      for (uint32_t k : rowsOf[i])
        for (const auto& [v, a] : M.rows[k].terms)
          for (uint32_t k2 : rowsOf[local[v]]) rowUf.unite(rowLocal[rowsOf[i][0]], rowLocal[k2]);
    std::vector<uint32_t> clusterOf(rows.size(), kInvalidIndex);
    std::vector<std::vector<uint32_t>> clusters;  // fractional variables (local ids)
    for (uint32_t i : frac) {
      const uint32_t r = rowUf.find(rowLocal[rowsOf[i][0]]);
      if (clusterOf[r] == kInvalidIndex) clusterOf[r] = uint32_t(clusters.size()), clusters.emplace_back();
      clusters[clusterOf[r]].push_back(i);
    }
    std::vector<int32_t> sol(n);
    for (size_t i = 0; i < n; ++i) sol[i] = rounded[vars[i]];
    std::vector<uint8_t> inSet(n, 0), rowIn(M.rows.size(), 0);
    std::vector<uint32_t> subLocal(M.W.size(), kInvalidIndex);
    bool timeLimited = false;
    for (const std::vector<uint32_t>& cluster : clusters) {
      std::vector<uint32_t> set, sub, subRows;
      for (uint32_t i : cluster)
        for (uint32_t k : rowsOf[i])
          for (const auto& [v, a] : M.rows[k].terms)
            if (!inSet[local[v]]) inSet[local[v]] = 1, set.push_back(local[v]);
      std::sort(set.begin(), set.end());
      std::vector<std::pair<int32_t, int32_t>> box;
      for (uint32_t i : set) {
        subLocal[vars[i]] = uint32_t(sub.size());
        sub.push_back(vars[i]);
        // A fractional value may go to either neighbour, an integral one one step either way
        // (within the component's box).
        const int32_t lo = int32_t(std::floor(value[i] + 1e-9));
        const int32_t hi = int32_t(std::ceil(value[i] - 1e-9));
        box.push_back({std::max(fullBox[i].first, lo == hi ? lo - kRepairStep : lo),
                       std::min(fullBox[i].second, lo == hi ? hi + kRepairStep : hi)});
        for (uint32_t k : rowsOf[i])
          if (!rowIn[k]) rowIn[k] = 1, subRows.push_back(k);
      }
      std::sort(subRows.begin(), subRows.end());
      // Parity (why branch and bound is slow here: it cannot prove these infeasible, seconds on
      // 50 variables): every free variable has both its rows in the ring's rows (or one row with
      // coefficient +-2), so over rows joined by free variables the free terms sum to an even
      // number; an odd sum of the fixed terms there means no integer point.
      UnionFind rowJoin(uint32_t(subRows.size()));
      for (uint32_t j = 0; j < subRows.size(); ++j) rowLocal[subRows[j]] = j;
      for (uint32_t i : set)
        for (uint32_t k : rowsOf[i]) rowJoin.unite(rowLocal[rowsOf[i][0]], rowLocal[k]);
      std::vector<int64_t> fixedSum(subRows.size(), 0);
      for (uint32_t j = 0; j < subRows.size(); ++j)
        for (const auto& [v, a] : M.rows[subRows[j]].terms)
          if (subLocal[v] == kInvalidIndex) fixedSum[rowJoin.find(j)] += int64_t(a) * rounded[v];
      bool odd = false;
      for (int64_t sum : fixedSum) odd = odd || (sum % 2 != 0);
      // The parity argument holds for the equality rows of +-1 / +-2 only: a ring with a patch
      // bound's row (an inequality) goes to its MILP.
      for (uint32_t k : subRows) odd = odd && M.rows[k].patch == kInvalidIndex;
      for (uint32_t j = 0; j < rows.size(); ++j) rowLocal[rows[j]] = j;
      Milp::Outcome out = Milp::Outcome::Infeasible;
      std::vector<double> x;
      Window w;
      if (!odd) {
        w = buildWindow(M, sub, subRows, box, subLocal, rounded);
        out = w.milp.solve(o.secondsLimit, x, false, nullptr, kRepairNodes);
      }
      if (out == Milp::Outcome::Optimal || out == Milp::Outcome::TimeLimited) {
        for (size_t j = 0; j < sub.size(); ++j) sol[local[sub[j]]] = w.value(j, x);
        timeLimited = timeLimited || out == Milp::Outcome::TimeLimited;
      } else if (stats) {
        stats->unresolved.emplace_back();
        for (uint32_t i : cluster) stats->unresolved.back().push_back(vars[i]);
      }
      for (uint32_t v : sub) subLocal[v] = kInvalidIndex;
    }
    if (stats && !stats->unresolved.empty()) {
      // Odd cycles that their rings cannot close: a component of at most kImproveColumns
      // columns is solved whole first (branch and bound with a node limit: it finds a point
      // that pairs distant cycles, but cannot prove parity infeasible quickly).
      if (int(full.milp.obj.size()) > kImproveColumns) return Milp::Outcome::Infeasible;
      std::vector<double> y;
      const Milp::Outcome whole = full.milp.solve(o.secondsLimit, y, true, nullptr, kRepairNodes);
      if (whole != Milp::Outcome::Optimal && whole != Milp::Outcome::TimeLimited)
        return Milp::Outcome::Infeasible;
      stats->unresolved.clear();
      for (size_t i = 0; i < n; ++i) X[vars[i]] = full.value(i, y);
      stats->timeLimited = whole == Milp::Outcome::TimeLimited;
      return whole;
    }
    double objective = 0;
    for (size_t i = 0; i < n; ++i) objective += f(vars[i], sol[i]);
    if (stats) stats->repaired = true, stats->gap = std::max(0.0, objective - bound);
    Milp::Outcome result = Milp::Outcome::TimeLimited;  // feasible, not proven optimal
    if (int(full.milp.obj.size()) <= kImproveColumns && objective - bound > 1e-9) {
      // The whole component, the repair as CBC's start: at least as good.
      std::vector<double> start(full.milp.obj.size(), 0.0);
      for (size_t i = 0; i < n; ++i)
        for (int32_t d = 0; d < sol[i] - full.base[i]; ++d) start[full.firstCol[i] + d] = 1;
      std::vector<double> y;
      const Milp::Outcome whole = full.milp.solve(o.secondsLimit, y, true, &start, o.improveNodes);
      if (whole == Milp::Outcome::Optimal || whole == Milp::Outcome::TimeLimited) {
        double better = 0;
        for (size_t i = 0; i < n; ++i) better += f(vars[i], full.value(i, y));
        if (better <= objective) {
          for (size_t i = 0; i < n; ++i) sol[i] = full.value(i, y);
          if (stats) stats->improved = true, stats->gap = std::max(0.0, better - bound);
        }
        if (whole == Milp::Outcome::Optimal) result = Milp::Outcome::Optimal;
      }
    } else if (objective - bound <= 1e-9 && !timeLimited) {
      result = Milp::Outcome::Optimal;  // reaches the LP bound
    }
    for (size_t i = 0; i < n; ++i) X[vars[i]] = sol[i];
    if (stats) stats->timeLimited = result == Milp::Outcome::TimeLimited;
    return result;
  }
  // The LP failed (Clp's iteration limit): CBC on the whole model, as before, when it is small.
  if (int(full.milp.obj.size()) > kImproveColumns) return Milp::Outcome::Failed;
  std::vector<double> x;
  const Milp::Outcome out = full.milp.solve(o.secondsLimit, x, direct);
  if (out == Milp::Outcome::Optimal || out == Milp::Outcome::TimeLimited)
    for (size_t i = 0; i < n; ++i) X[vars[i]] = full.value(i, x);
  if (stats) stats->timeLimited = out == Milp::Outcome::TimeLimited;
  return out;
}

// Feasibility relaxation (§4.4) of one infeasible component: drop arc constraints of least total
// length. Works on raw half-arcs; rectangle constraints and the patch bounds' rows in the system
// (bounds.rows) are hard. Returns the constraints dropped.
std::vector<uint32_t> feasibilityRelaxation(const SizingProblem& P, const Merged& M,
                                            const Components& C, uint32_t comp,
                                            const std::vector<uint8_t>& active,
                                            const SizeOptions& o,
                                            std::map<std::string, std::vector<uint32_t>>* memo,
                                            const PatchBounds& bounds) {
  // The component over raw half-arcs: merging may have made some of them vanish from its rows.
  const uint32_t n = P.halfArcCount();
  UnionFind raw(n);
  for (const SizingPatch& p : P.patches)
    for (uint32_t s = 0; s < 2; ++s) {
      const uint32_t first = P.sideHalfArcs[p.sideFirst[s]];
      for (uint32_t i = 0; i < p.sideCount[s]; ++i) raw.unite(first, P.sideHalfArcs[p.sideFirst[s] + i]);
      for (uint32_t i = 0; i < p.sideCount[s + 2]; ++i)
        raw.unite(first, P.sideHalfArcs[p.sideFirst[s + 2] + i]);
    }
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c)
    if (active[c]) raw.unite(P.arcConstraints[c].a, P.arcConstraints[c].b);
  std::vector<std::vector<RawRow>> patchRows(bounds.any() ? P.patches.size() : 0);
  for (uint32_t p = 0; p < patchRows.size(); ++p) {
    patchRows[p] = boundRows(P, bounds, p);
    for (const RawRow& row : patchRows[p])
      for (const auto& [h, a] : row.terms) raw.unite(row.terms.front().first, h);
  }
  std::vector<uint8_t> rootIn(n, 0);
  for (uint32_t h = 0; h < n; ++h)
    if (C.ofVar[M.varOf[h]] == comp) rootIn[raw.find(h)] = 1;
  std::vector<int> col(n, -1);
  Milp milp;
  for (uint32_t h = 0; h < n; ++h)
    if (rootIn[raw.find(h)]) col[h] = milp.addCol(1, o.maxLength, 0, true);
  for (const SizingPatch& p : P.patches)
    for (uint32_t s = 0; s < 2; ++s) {
      if (col[P.sideHalfArcs[p.sideFirst[s]]] < 0) continue;
      const int r = milp.addRow(0, 0, {});
      for (uint32_t i = 0; i < p.sideCount[s]; ++i)
        milp.addTerm(r, col[P.sideHalfArcs[p.sideFirst[s] + i]], 1.0);
      for (uint32_t i = 0; i < p.sideCount[s + 2]; ++i)
        milp.addTerm(r, col[P.sideHalfArcs[p.sideFirst[s + 2] + i]], -1.0);
    }
  for (const std::vector<RawRow>& rows : patchRows)
    for (const RawRow& row : rows) {
      if (col[row.terms.front().first] < 0) continue;
      const int r = milp.addRow(row.lo, row.hi, {});
      for (const auto& [h, a] : row.terms) milp.addTerm(r, col[h], a);
    }
  const double bigM = 2.0 * o.maxLength + 1;
  std::vector<std::pair<uint32_t, int>> zs;
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c) {
    const ArcConstraint& a = P.arcConstraints[c];
    if (!active[c] || col[a.a] < 0) continue;
    // Penalty: the arc's length, plus a tiny constant so that zero-length arcs are not free.
    const int z = milp.addCol(0, 1, a.length + 1e-6, true);
    const double m = a.multiplier;
    milp.addRow(-kInf, 0, {{col[a.a], m}, {col[a.b], -1.0}, {z, -bigM}});
    milp.addRow(-kInf, 0, {{col[a.a], -m}, {col[a.b], 1.0}, {z, -bigM}});
    zs.push_back({c, z});
  }
  // The model's content (and the constraint of each binary) as the memo's key: the relaxation
  // does not depend on the targets, so the atlas' rounds meet the same models again.
  std::string key;
  auto put = [&key](const auto& value) {
    key.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  put(uint64_t(milp.obj.size()));
  for (size_t c = 0; c < milp.obj.size(); ++c) {
    put(milp.colLo[c]), put(milp.colHi[c]), put(milp.obj[c]), put(milp.integer[c]);
    put(uint64_t(milp.cols[c].size()));
    for (const auto& [r, a] : milp.cols[c]) put(r), put(a);
  }
  for (size_t r = 0; r < milp.rowLo.size(); ++r) put(milp.rowLo[r]), put(milp.rowHi[r]);
  for (const auto& [c, z] : zs) put(c), put(z);
  if (memo)
    if (const auto it = memo->find(key); it != memo->end()) return it->second;
  std::vector<double> x;
  const Milp::Outcome out = milp.solve(o.secondsLimit, x);
  if (out != Milp::Outcome::Optimal && out != Milp::Outcome::TimeLimited)
    throw SolverError("the feasibility relaxation of a sizing component found no solution");
  std::vector<uint32_t> dropped;
  for (const auto& [c, z] : zs)
    if (x[z] > 0.5) dropped.push_back(c);
  if (memo) memo->emplace(std::move(key), dropped);
  return dropped;
}

// The content of a component, as bytes: per variable (in order) its quadratic, then its rows in
// local variable indices. Equal keys: equal problems, so equal solutions.
std::string componentKey(const Merged& M, const Components& C, uint32_t comp) {
  std::string key;
  auto put = [&key](const auto& value) {
    key.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  const std::vector<uint32_t>& vars = C.vars[comp];
  put(uint64_t(vars.size()));
  for (uint32_t v : vars) put(M.W[v]), put(M.B[v]);
  for (uint32_t k : C.rows[comp]) {
    put(uint32_t(M.rows[k].terms.size()));
    put(M.rows[k].lo), put(M.rows[k].hi), put(M.rows[k].hasKkt), put(M.rows[k].kkt);
    for (const auto& [v, a] : M.rows[k].terms) {
      const uint32_t i = uint32_t(std::lower_bound(vars.begin(), vars.end(), v) - vars.begin());
      put(i), put(a);
    }
  }
  return key;
}

// One component's solve, in its local variable indices (its position in Components::vars):
// what solveIntegerSizes applies to the round, and what SizingCache keeps.
struct ComponentSolve {
  Milp::Outcome outcome = Milp::Outcome::Failed;
  bool windowed = false;       // method (4)
  std::vector<int32_t> x;      // Optimal / TimeLimited: the values
  bool repaired = false;       // windowed: the LP vertex was repaired
  double gap = 0;              // windowed: objective above the LP bound
  std::vector<std::vector<uint32_t>> unresolved;  // windowed, Infeasible: parity clusters
};

ComponentSolve solveComponent(const Merged& M, const Components& C, uint32_t c, bool scaled,
                              const SizeOptions& o, uint32_t* milpVars, uint32_t* milpRows) {
  ComponentSolve S;
  const std::vector<uint32_t>& vars = C.vars[c];
  std::vector<int32_t> X(M.W.size(), 1);
  if (vars.size() > o.maxMilpVariables || (scaled && o.windowRadius > 0)) {
    S.windowed = true;
    WindowStats ws;
    S.outcome = o.windowRadius > 0 ? solveWindowed(M, C, c, o, X, milpVars, milpRows, !scaled, &ws)
                                   : Milp::Outcome::Failed;
    S.repaired = ws.repaired;
    S.gap = ws.gap;
    for (const std::vector<uint32_t>& cluster : ws.unresolved) {
      S.unresolved.emplace_back();
      for (uint32_t v : cluster)
        S.unresolved.back().push_back(
            uint32_t(std::lower_bound(vars.begin(), vars.end(), v) - vars.begin()));
    }
  } else {
    S.outcome = solveComponents(M, C, {c}, o, X, milpVars, milpRows);
  }
  if (S.outcome == Milp::Outcome::Optimal || S.outcome == Milp::Outcome::TimeLimited)
    for (uint32_t v : vars) S.x.push_back(X[v]);
  return S;
}

}  // namespace

struct SizingCache::Impl {
  struct Entry {
    ComponentSolve solution;
    uint64_t solve = 0;  // the call that solved or last met it
  };
  std::map<std::string, Entry> entries;
  // Feasibility relaxations (§4.4) by the content of their MILP: the dropped constraints.
  std::map<std::string, std::vector<uint32_t>> relaxations;
  uint64_t solves = 0;  // calls so far
};
SizingCache::SizingCache() : impl(std::make_unique<Impl>()) {}
SizingCache::~SizingCache() = default;
SizingCache::SizingCache(SizingCache&&) noexcept = default;
SizingCache& SizingCache::operator=(SizingCache&&) noexcept = default;
size_t SizingCache::size() const { return impl ? impl->entries.size() : 0; }

SizingResult solveIntegerSizes(const SizingProblem& P, const SizeOptions& o, SizingCache* shared) {
  const auto t0 = std::chrono::steady_clock::now();
  RA_CHECK_EQ(P.validate(), std::string());
  const uint32_t n = P.halfArcCount();
  SizingResult R;
  R.drop.assign(P.arcConstraints.size(), ArcDrop::Kept);
  std::vector<uint8_t> active(P.arcConstraints.size(), 1);
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c)
    if (P.arcConstraints[c].forcedVisible) {
      active[c] = 0;
      R.drop[c] = ArcDrop::Seam;
      ++R.relaxedSeam;
    }
  if (!std::isfinite(o.patchBound) || o.patchBound < 0 || (o.patchBound > 0 && o.patchBound < 1))
    throw InvalidInput("patch bound " + std::to_string(o.patchBound) + ": must be 0 (off) or at least 1");
  PatchBounds bounds;
  std::vector<uint8_t> boundState;  // per patch: 0 open, 1 skipped (no integer point), 2 relaxed
  if (o.patchBound > 0) {
    bounds.r = o.patchBound;
    const size_t np = P.patches.size();
    bounds.Tw.assign(np, 0), bounds.Th.assign(np, 0), bounds.applies.assign(np, 0), bounds.rows.assign(np, 0);
    for (uint32_t d = 0; d < 2; ++d) bounds.lo[d].assign(np, -kInf), bounds.hi[d].assign(np, kInf);
    boundState.assign(np, 0);
    for (uint32_t p = 0; p < np; ++p) {
      double t[4] = {0, 0, 0, 0};
      for (uint32_t s = 0; s < 4; ++s)
        for (uint32_t i = 0; i < P.patches[p].sideCount[s]; ++i)
          t[s] += P.target[P.sideHalfArcs[P.patches[p].sideFirst[s] + i]];
      const double Tw = bounds.Tw[p] = 0.5 * (t[0] + t[2]), Th = bounds.Th[p] = 0.5 * (t[1] + t[3]);
      const bool w = Tw >= o.ratioMinTarget, h = Th >= o.ratioMinTarget;
      bounds.applies[p] = uint8_t((w ? kWidthLo | kWidthHi : 0) | (h ? kHeightLo | kHeightHi : 0) |
                                  (w && h ? kAspectLo | kAspectHi : 0));
    }
  }
  R.patchBound = bounds.r;
  if (o.ratioSelection) {
    RatioSelectionOptions so;
    so.bound = o.selectionBound;
    so.minTarget = o.ratioMinTarget;
    so.patchBound = bounds.r;
    const RatioSelection sel = selectRatioDrops(P, active, so);
    R.selectionBound = o.selectionBound;
    R.selectionFailed = !sel.solved;
    R.selectionPatchesLeftOut = sel.patchesLeftOut;
    R.selectionPatchRowsDropped = sel.patchRowsDropped;
    for (uint32_t c : sel.dropped) {
      active[c] = 0;
      R.drop[c] = ArcDrop::Selected;
      ++R.relaxedSelected;
    }
  }

  // Half-arcs on a side with T-nodes (more than one half-arc), for the fallback.
  std::vector<uint8_t> onMultiSide(n, 0);
  for (const SizingPatch& p : P.patches)
    for (uint32_t s = 0; s < 4; ++s)
      if (p.sideCount[s] > 1)
        for (uint32_t i = 0; i < p.sideCount[s]; ++i) onMultiSide[P.sideHalfArcs[p.sideFirst[s] + i]] = 1;
  // Arc constraints touching each half-arc, for the ratio rule.
  std::vector<std::vector<uint32_t>> halfArcConstraints(n);
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c) {
    halfArcConstraints[P.arcConstraints[c].a].push_back(c);
    halfArcConstraints[P.arcConstraints[c].b].push_back(c);
  }

  SizingCache own;
  if (shared && !shared->impl) shared->impl = std::make_unique<SizingCache::Impl>();
  SizingCache::Impl& cache = shared ? *shared->impl : *own.impl;  // component content -> solution
  ++cache.solves;
  std::vector<double> weightScale(n, 1.0);  // the ratio rule's reweighting
  uint32_t maxRounds = o.maxRounds, reweightsLeft = o.ratioReweights;
  uint32_t boundRoundsLeft = bounds.any() ? o.patchBoundRounds : 0;
  for (uint32_t round = 0;; ++round) {
    R.rounds = round + 1;
    const Merged M = mergeSystem(P, active, weightScale, bounds);
    const Components C = findComponents(M);
    R.mergedVariables = static_cast<uint32_t>(M.W.size());
    R.closedForm = 0;
    R.milpComponents = static_cast<uint32_t>(C.vars.size());
    R.milpVariables = R.milpRows = 0;
    std::vector<int32_t> X(M.W.size(), 1);
    for (uint32_t v = 0; v < M.W.size(); ++v)
      if (C.ofVar[v] == kInvalidIndex) X[v] = bestInteger(M.W[v], M.B[v], o.maxLength), ++R.closedForm;

    std::vector<uint32_t> infeasible, failed, windowInfeasible;
    std::vector<std::pair<uint32_t, std::vector<uint32_t>>> parity;  // (component, cluster)
    // Components whose rows carry x2 coefficients (§4.3): CBC's breakpoint form often finds no
    // integer point there within its limit (the rows are no longer unimodular); they take the
    // windowed MILP directly, through the CbcMain driver (its preprocessing and cuts: optimal in
    // 0.1-0.3 s on qf_bunny_5k where plain branch and bound hit its 1 s limit).
    std::vector<uint8_t> scaled(C.vars.size(), 0);
    for (const Row& row : M.rows)
      for (const auto& [v, a] : row.terms)
        if (row.patch == kInvalidIndex && std::abs(a) != 1.0 && C.ofVar[v] != kInvalidIndex)
          scaled[C.ofVar[v]] = 1;
    // Components with patch bound rows: odd cycles their repair cannot close remove their rows
    // (the bound's fractional coefficients make the LP vertex far from half-integral; an arc
    // dropped for parity there would be one the bound cost).
    std::vector<uint8_t> withBound(C.vars.size(), 0);
    std::vector<uint32_t> boundUnresolved;
    for (const Row& row : M.rows)
      if (row.patch != kInvalidIndex) withBound[C.ofVar[row.terms.front().first]] = 1;
    for (uint32_t c = 0; c < C.vars.size(); ++c) {
      // A component solved in an earlier round with the same content (the relaxations of a round
      // touch few components): the same solution (solveIntegerSizes is deterministic given it).
      // One solved by an earlier call (SizingCache) counts as solved here.
      std::string key = componentKey(M, C, c);
      const auto it = cache.entries.find(key);
      const bool hit = it != cache.entries.end();
      const bool earlier = hit && it->second.solve != cache.solves;
      const bool solved = hit && (it->second.solution.outcome == Milp::Outcome::Optimal ||
                                  it->second.solution.outcome == Milp::Outcome::TimeLimited);
      if (hit && solved && !earlier) {
        for (size_t i = 0; i < C.vars[c].size(); ++i) X[C.vars[c][i]] = it->second.solution.x[i];
        if (it->second.solution.outcome == Milp::Outcome::TimeLimited)
          R.status = std::max(R.status, SolverStatus::TimeLimited);
        ++R.cachedComponents;
        continue;
      }
      if (earlier) ++R.reusedComponents, it->second.solve = cache.solves;
      SizingCache::Impl::Entry fresh;
      if (!hit) {
        fresh.solution = solveComponent(M, C, c, scaled[c], o, &R.milpVariables, &R.milpRows);
        fresh.solve = cache.solves;
      }
      const ComponentSolve& S = hit ? it->second.solution : fresh.solution;
      const bool ok = S.outcome == Milp::Outcome::Optimal || S.outcome == Milp::Outcome::TimeLimited;
      if (ok) for (size_t i = 0; i < C.vars[c].size(); ++i) X[C.vars[c][i]] = S.x[i];
      if (S.windowed) {
        if (ok) {
          ++R.windowedComponents;
          R.repairedComponents += S.repaired;
          R.repairGap += S.gap;
          if (S.outcome == Milp::Outcome::TimeLimited) {
            R.status = SolverStatus::TimeLimited;
            ++R.timeLimitedComponents;
          }
        } else if (S.outcome == Milp::Outcome::Infeasible && !S.unresolved.empty() && withBound[c]) {
          boundUnresolved.push_back(c);
        } else if (S.outcome == Milp::Outcome::Infeasible && !S.unresolved.empty() &&
                   round + 1 < maxRounds + kParityRounds) {
          for (const std::vector<uint32_t>& cluster : S.unresolved) {
            parity.push_back({c, {}});
            for (uint32_t i : cluster) parity.back().second.push_back(C.vars[c][i]);
          }
        } else if (S.outcome == Milp::Outcome::Infeasible && S.unresolved.empty()) {
          windowInfeasible.push_back(c);  // none in the box: infeasible, or the box too small
        } else {
          failed.push_back(c);  // none found in time: the fallback
        }
      } else {
        if (S.outcome == Milp::Outcome::Infeasible) infeasible.push_back(c);
        else if (S.outcome == Milp::Outcome::Failed) failed.push_back(c);
        else if (S.outcome == Milp::Outcome::TimeLimited) {
          R.status = SolverStatus::TimeLimited;
          ++R.timeLimitedComponents;
        }
      }
      // Not found in time depends on the machine's load: solved again when met again.
      if (!hit && S.outcome != Milp::Outcome::Failed) cache.entries.emplace(std::move(key), std::move(fresh));
    }
    // Odd cycles of a half-integral LP vertex that no integer point near them closes (method
    // (4)): each loses its shortest arc constraint on a side with T-nodes (its half-arc becomes a
    // free variable of one row, which breaks the cycle), counted as ArcDrop::Parity; the round
    // is solved again. A cluster with no such constraint takes the fallback.
    bool parityDropped = false;
    if (!parity.empty()) {
      std::vector<uint32_t> clusterOfVar(M.W.size(), kInvalidIndex);
      for (uint32_t k = 0; k < parity.size(); ++k)
        for (uint32_t v : parity[k].second) clusterOfVar[v] = k;
      std::vector<uint32_t> best(parity.size(), kInvalidIndex);
      for (uint32_t c = 0; c < P.arcConstraints.size(); ++c) {
        const ArcConstraint& a = P.arcConstraints[c];
        const uint32_t k = active[c] ? clusterOfVar[M.varOf[a.a]] : kInvalidIndex;
        if (k == kInvalidIndex || !(onMultiSide[a.a] || onMultiSide[a.b])) continue;
        if (best[k] == kInvalidIndex || a.length < P.arcConstraints[best[k]].length) best[k] = c;
      }
      std::vector<uint8_t> compFailed(C.vars.size(), 0);
      for (uint32_t k = 0; k < parity.size(); ++k) {
        if (best[k] == kInvalidIndex) {
          if (!compFailed[parity[k].first]) compFailed[parity[k].first] = 1, failed.push_back(parity[k].first);
          continue;
        }
        if (!active[best[k]]) continue;
        active[best[k]] = 0;
        R.drop[best[k]] = ArcDrop::Parity;
        ++R.relaxedParity;
        parityDropped = true;
      }
    }
    // Components with patch bound rows that found no solution: infeasible ones (proven, or none
    // in the window) get the feasibility relaxation with the rows (its drops ArcDrop::Bound); when
    // it drops nothing or fails, and for components CBC left unsolved, the rows of their patches
    // are removed (patchBoundRelaxed) and the round solved again.
    bool boundChanged = false;
    if (bounds.any()) {
      auto boundPatches = [&](uint32_t comp) {
        std::vector<uint32_t> ps;
        for (uint32_t k : C.rows[comp])
          if (M.rows[k].patch != kInvalidIndex) ps.push_back(M.rows[k].patch);
        std::sort(ps.begin(), ps.end());
        ps.erase(std::unique(ps.begin(), ps.end()), ps.end());
        return ps;
      };
      auto relaxBounds = [&](const std::vector<uint32_t>& ps) {
        for (uint32_t p : ps)
          if (bounds.rows[p]) bounds.clear(p), boundState[p] = 2, ++R.patchBoundRelaxed;
      };
      std::vector<uint32_t> boundDrops;
      auto take = [&](std::vector<uint32_t>& comps, bool relaxation) {
        std::vector<uint32_t> rest;
        for (uint32_t comp : comps) {
          const std::vector<uint32_t> ps = boundPatches(comp);
          if (ps.empty()) {
            rest.push_back(comp);
            continue;
          }
          boundChanged = true;
          std::vector<uint32_t> dropped;
          if (relaxation) {
            try {
              dropped = feasibilityRelaxation(P, M, C, comp, active, o, &cache.relaxations, bounds);
            } catch (const SolverError&) {
              dropped.clear();
            }
          }
          if (dropped.empty()) relaxBounds(ps);
          boundDrops.insert(boundDrops.end(), dropped.begin(), dropped.end());
        }
        comps = std::move(rest);
      };
      take(failed, false);
      take(boundUnresolved, false);
      take(windowInfeasible, true);
      take(infeasible, true);
      for (uint32_t c : boundDrops)
        if (active[c]) {
          active[c] = 0;
          R.drop[c] = ArcDrop::Bound;
          ++R.relaxedBound;
        }
      if (boundChanged) ++maxRounds;
    }
    // A large component with no solution in its window: the feasibility relaxation decides; when
    // it drops nothing (the component was feasible outside the window) or finds no solution in
    // time: the fallback.
    std::vector<std::vector<uint32_t>> windowDrops;
    for (uint32_t comp : windowInfeasible) {
      std::vector<uint32_t> dropped;
      try {
        dropped = feasibilityRelaxation(P, M, C, comp, active, o, &cache.relaxations, bounds);
      } catch (const SolverError&) {
        dropped.clear();  // no relaxation found in time on a large component: the fallback
      }
      if (dropped.empty()) failed.push_back(comp);
      else windowDrops.push_back(std::move(dropped));
    }
    if (!failed.empty()) {
      // Fallback (counted): a component too large for the MILP, or CBC found no integer point
      // within its time limit. First its arc constraints on sides with T-nodes are dropped (the
      // T-node arcs become free and absorb the rectangle constraints, which splits the component);
      // a component that has none left loses all of its arc constraints, which decouples its
      // patches, each then trivially feasible.
      R.status = SolverStatus::Fallback;
      for (uint32_t comp : failed) {
        ++R.fallbackComponents;
        std::vector<uint32_t> inComp, onTSide, x2;
        for (uint32_t c = 0; c < P.arcConstraints.size(); ++c)
          if (active[c] && C.ofVar[M.varOf[P.arcConstraints[c].a]] == comp) {
            inComp.push_back(c);
            if (onMultiSide[P.arcConstraints[c].a] || onMultiSide[P.arcConstraints[c].b])
              onTSide.push_back(c);
            if (P.arcConstraints[c].multiplier != 1) x2.push_back(c);
          }
        // A component with x2 constraints first loses only those (its rows become unimodular
        // again, which CBC solves at once): the x2 cuts turn visible, the other cuts stay.
        const std::vector<uint32_t>& drop = !x2.empty() ? x2 : onTSide.empty() ? inComp : onTSide;
        R.x2Fallback += uint32_t(x2.size());
        for (uint32_t c : drop) {
          active[c] = 0;
          R.drop[c] = ArcDrop::Fallback;
          ++R.relaxedFallback;
        }
      }
      if (round + 1 >= maxRounds + 8)
        throw SolverError("the sizing system stayed unsolved after the fallbacks");
      continue;
    }
    if (!infeasible.empty() || !windowDrops.empty()) {
      for (const std::vector<uint32_t>& dropped : windowDrops)
        for (uint32_t c : dropped) {
          active[c] = 0;
          R.drop[c] = ArcDrop::Infeasible;
          ++R.relaxedInfeasible;
        }
      for (uint32_t comp : infeasible)
        for (uint32_t c : feasibilityRelaxation(P, M, C, comp, active, o, &cache.relaxations, bounds)) {
          active[c] = 0;
          R.drop[c] = ArcDrop::Infeasible;
          ++R.relaxedInfeasible;
        }
      if (round + 1 >= maxRounds + 8)
        throw SolverError("the sizing system stayed infeasible after relaxation");
      continue;
    }
    if (parityDropped || boundChanged) continue;
    R.length.assign(n, 1);
    for (uint32_t h = 0; h < n; ++h) R.length[h] = int32_t(M.coef[h]) * X[M.varOf[h]];

    // The patch-level bound: the rows each patch broke join the system (a patch whose bound has
    // no integer point is skipped), and the system is solved again.
    if (boundRoundsLeft > 0) {
      bool added = false;
      for (uint32_t p = 0; p < P.patches.size(); ++p) {
        if (boundState[p] != 0) continue;
        const uint8_t bits = brokenBounds(P, bounds, p, R.length);
        if (!bits) continue;
        if (!bounds.rows[p]) {
          if (!boundHasIntegerPoint(P, bounds, p, bounds.applies[p], o.maxLength)) {
            boundState[p] = 1;
            ++R.patchBoundSkipped;
            continue;
          }
          ++R.boundedPatches;
        }
        const bool had = bounds.rows[p] != 0;
        bool changed = false;
        if (!tightenBounds(P, bounds, p, R.length, bits, changed)) {
          bounds.clear(p);
          boundState[p] = 2;
          ++R.patchBoundRelaxed;
          added = added || had;
          continue;
        }
        added = added || changed;
      }
      if (added) {
        --boundRoundsLeft;
        ++maxRounds;
        ++R.boundRounds;
        continue;
      }
    }

    // Ratio rule (§4.4): a side with a length outside [t/r, t r] loses its arc constraints.
    if (round >= maxRounds) break;
    if (reweightsLeft > 0) {
      bool reweighted = false;
      for (const SizingPatch& p : P.patches)
        for (uint32_t s = 0; s < 4; ++s)
          for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
            const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
            const double t = P.target[h], x = R.length[h];
            if (t >= o.ratioMinTarget && (x < t / o.ratioBound || x > t * o.ratioBound)) {
              weightScale[h] *= o.reweightFactor;
              reweighted = true;
            }
          }
      if (reweighted) {
        --reweightsLeft;
        ++maxRounds;
        ++R.reweightRounds;
        continue;
      }
    }
    bool relaxed = false;
    for (const SizingPatch& p : P.patches)
      for (uint32_t s = 0; s < 4; ++s) {
        bool bad = false;
        for (uint32_t i = 0; i < p.sideCount[s] && !bad; ++i) {
          const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
          const double t = P.target[h], x = R.length[h];
          bad = t >= o.ratioMinTarget && (x < t / o.ratioBound || x > t * o.ratioBound);
        }
        if (!bad) continue;
        for (uint32_t i = 0; i < p.sideCount[s]; ++i)
          for (uint32_t c : halfArcConstraints[P.sideHalfArcs[p.sideFirst[s] + i]])
            if (active[c]) {
              active[c] = 0;
              R.drop[c] = ArcDrop::Ratio;
              ++R.relaxedRatio;
              relaxed = true;
            }
      }
    if (!relaxed) break;
  }

  if (bounds.any())
    for (uint32_t p = 0; p < P.patches.size(); ++p)
      R.patchBoundViolations += brokenBounds(P, bounds, p, R.length) != 0;
  R.objective = 0;
  for (uint32_t h = 0; h < n; ++h) {
    const double d = R.length[h] - P.target[h];
    R.objective += weight(P.target[h]) * d * d;  // the weight the solver minimised
  }
  const std::string problem = validate(P, R);
  if (!problem.empty()) throw SolverError("integer sizes break an invariant: " + problem);
  R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return R;
}

std::string validate(const SizingProblem& P, const SizingResult& R) {
  if (R.length.size() != P.halfArcCount()) return "length count differs from half-arc count";
  for (uint32_t h = 0; h < R.length.size(); ++h)
    if (R.length[h] < 1) return "half-arc " + std::to_string(h) + " has length " + std::to_string(R.length[h]);
  for (uint32_t p = 0; p < P.patches.size(); ++p)
    for (uint32_t s = 0; s < 2; ++s) {
      int64_t a = 0, b = 0;
      for (uint32_t i = 0; i < P.patches[p].sideCount[s]; ++i)
        a += R.length[P.sideHalfArcs[P.patches[p].sideFirst[s] + i]];
      for (uint32_t i = 0; i < P.patches[p].sideCount[s + 2]; ++i)
        b += R.length[P.sideHalfArcs[P.patches[p].sideFirst[s + 2] + i]];
      if (a != b)
        return "patch " + std::to_string(p) + ": rectangle constraint side " + std::to_string(s) +
               " = " + std::to_string(a) + " but side " + std::to_string(s + 2) + " = " +
               std::to_string(b);
    }
  if (R.drop.size() != P.arcConstraints.size()) return "drop count differs from arc constraint count";
  for (uint32_t c = 0; c < P.arcConstraints.size(); ++c) {
    const ArcConstraint& a = P.arcConstraints[c];
    if (R.drop[c] == ArcDrop::Kept && int64_t(a.multiplier) * R.length[a.a] != R.length[a.b])
      return "kept arc constraint " + std::to_string(c) + ": " + std::to_string(a.multiplier) +
             " x " + std::to_string(R.length[a.a]) + " != " + std::to_string(R.length[a.b]);
  }
  return "";
}

}  // namespace rectatlas::core::sizing
