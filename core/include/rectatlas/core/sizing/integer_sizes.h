// Paper §4.2-4.4: integer half-arc lengths with every rectangle constraint exact, arc constraints
// kept where feasible, and the two relaxations of §4.4.
//
// Objective (§4.1, METHOD-NOTES): sum over half-arcs of w (x - t)^2 with w = 1 / (max(t,1)/2)^2,
// i.e. the squared relative error (a target below one texel is weighed as one texel: no length
// can be below 1). Variables are integers >= 1.
//
// Method. (1) Equalities of the form x_b = m x_a (kept arc constraints, multiplier m = 1 or 2 for
// the x2 cuts of patch splitting, §4.3/§4.5, and rectangle constraints whose two sides are one
// half-arc each) are merged by a union-find with power-of-two ratios: every half-arc is c X of a
// merged variable X (c = 1, 2, 4 ..., X the coarsest member), which carries the summed quadratic
// sum w (c X - t)^2; an x2 constraint closing an inconsistent cycle stays a row. (2) What remains
// are the rectangle constraints of sides with T-nodes (coefficients c); they split the merged
// variables into independent
// components. A component without constraint is a one-dimensional convex integer problem, solved
// exactly by comparing floor and ceil of its minimiser. (3) Every other component goes to its own
// COIN-OR CBC mixed-integer program, fed by an Eigen least-squares relaxation (the equality-
// constrained quadratic program solved through its regularised KKT system): each quadratic is
// replaced by its piecewise-linear interpolant through integer breakpoints (every integer within
// 2 of the relaxed optimum and of the unconstrained optimum, then geometrically spaced ones out
// to 1 and to 8x the optimum; past the last one the secant extends linearly). The interpolant of a convex function through integer points equals it at those
// points, so the MILP minimises the true quadratic exactly over every integer vector whose
// entries lie on breakpoints, which contains every solution within 2 of the relaxation, and
// rectangle constraints are equalities of the MILP: no rounding step exists that could break
// one. Why not an MIQP: CBC has no quadratic objective; the linearisation is exact where it
// matters and keeps CBC's LP-based branch and bound. Its LP (Clp) is solved first: an integral
// vertex is the MILP's optimum and needs no branch and bound (most components: +-1 rows).
//
// (4) A component of more than maxMilpVariables merged variables, or whose rows carry a
// coefficient other than 1 (a merged variable twice on one side; x2 cuts), gets the windowed
// form instead: the integers within windowRadius of the relaxation (re-centred on the LP of the
// breakpoint form when the least-squares relaxation, which has no sign bounds, leaves no point in
// the box), as x = L + sum of binaries with increasing convex costs, only the component's
// equalities as rows. Its LP (Clp's dual simplex) comes first: on the corpus every merged
// variable lies in at most two rows with coefficient +-1 or in one with +-2 (an arc between two
// patches), so the rows are a bidirected graph's incidence matrix and the LP vertex is half-
// integral (vox_bunny_9k: 50 fractional of 4,723). An integral vertex is the optimum over the
// box. Otherwise each cluster of fractional variables is repaired by a small MILP over them and
// every variable sharing a row (their ring), the rest fixed at their integral LP values; a parity
// test rejects a ring at once when its fixed terms sum to an odd number over rows its free
// variables join (branch and bound takes seconds to prove that on 50 variables). A component of
// at most 2,000 columns is then solved whole with the repair as CBC's start (at least as good).
// A cluster whose ring has no integer point (an odd cycle with no partner nearby) in a larger
// component loses its shortest arc constraint on a side with T-nodes (ArcDrop::Parity: that
// half-arc becomes a free variable of one row, which opens the cycle) and the round is solved
// again. Rectangle constraints and every kept arc constraint hold exactly throughout; the
// objective is within repairGap of the LP bound. Before (CBC on the whole component, no start),
// vox_bunny_9k's component got no integer point within 1 s and the fallback made 99.9% of its
// cut length visible; now 2%. No solution in the window: the feasibility relaxation below
// decides; when it drops nothing, or CBC finds nothing in time, the fallback (counted in
// fallbackComponents): a component with x2 constraints loses those first (x2Fallback), any other
// its arc constraints on sides with T-nodes, then all of them. A component whose content (its
// quadratics and rows) was solved in an earlier round reuses that solution (cachedComponents).
//
// Relaxation (§4.4). (0) Before the first solve, the ratio selection (ratio_selection.h, on by
// default at selectionBound = ratioBound = 2 for sizes at MIP level 0, SizeOptions) drops the least total 3D length of
// arc constraints that lets every length lie within [t / selectionBound, t selectionBound] (ArcDrop::Selected); it also breaks every conflict that
// would make the system infeasible. (a) A component the MILP proves infeasible gets a
// feasibility relaxation: a second MILP over its raw half-arcs with one binary per arc
// constraint (big-M), minimising the total 3D length of the dropped constraints; those are
// dropped ("infeasible") and the system is solved again. (b) When a solved length leaves
// [t/2, 2t] of its target (where the target is at least ratioMinTarget), the weight of that
// half-arc is first multiplied by reweightFactor and the system solved again, up to
// ratioReweights times: the least-squares objective weighs relative errors, so a few long
// half-arcs lose against many short ones of a chain although a solution within the range exists
// (the selection found one). Only then does every arc constraint on that patch side get
// dropped ("ratio"), the system solved again, up to maxRounds times. Dropped arc constraints are
// visible cuts.
//
// Figures (`rectatlas atlas MESH -o OUT.obj --report R.json --ratio-selection R`, R = 0: the
// ratio rule alone, the default before; 2: the default; 1.25): visible_cut_ratio / mips_mean
//                           rule alone        R = 2 (default)    R = 1.25
//   spot_control_mesh       0.000 / 3.204     0.000 / 3.204      0.343 / 2.967
//   qf_bunny_5k             0.049 / 2.073     0.000 / 2.071      0.004 / 2.071
//   qf_demosthenes_6k       0.167 / 2.081     0.167 / 2.081      0.185 / 2.071
//   vox_bunny_9k            0.001 / 2.316     0.003 / 2.313      0.025 / 2.291
//   t2q_bunny_hr_33k        0.454 / 2.368     0.018 / 2.690      0.182 / 2.372
//   t2q_stanford_bunny_37k  0.183 / 2.189     0.024 / 2.369      0.064 / 2.234
//   fg_cg57_hd_86k          0.405 / 954       0.137 / 611        -
// A bound below the rule's trades visible cuts for distortion (1.5: t2q_bunny_hr_33k 0.054 /
// 2.495, the default scene 0.045); tests/bench/bench_sizing_quality.cpp prints the causes and
// the sizes' own aspect error.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rectatlas/core/sizing/sizing_problem.h"

namespace rectatlas::core::sizing {

struct SizeOptions {
  double ratioBound = 2.0;     // §4.4: a length outside [t / r, t r] relaxes its side (paper: 2)
  // The ratio rule applies to targets of at least this many texels: below, integer rounding alone
  // moves a length by more than 2x, and relaxing would only make cuts visible.
  double ratioMinTarget = 4.0;
  uint32_t maxRounds = 4;      // re-solves after relaxing (each relaxation round solves again)
  // Before the first solve, drop the least 3D length of arc constraints that lets every length
  // lie within [t / selectionBound, t selectionBound] (ratio_selection.h; ArcDrop::Selected);
  // the ratio rule then only catches what integer rounding and the objective push out.
  // On by default at the ratio rule's own bound 2 (§4.4's threshold; at MIP level 0 only,
  // selectionMaxMipLevel): it drops only what no
  // solution within [t/2, 2t] can keep. A tighter bound trades visible cuts for distortion, and
  // at 1.25 the default scene's 5 patches lose 7 arcs (visible_cut_ratio 0 -> 0.34) that the rule
  // alone keeps. `--ratio-selection R` sets the bound, 0 the ratio rule alone (setRatioSelection).
  bool ratioSelection = true;
  double selectionBound = 2.0;
  // Before the ratio rule drops anything: up to this many re-solves with the weight of every
  // half-arc outside [t/r, t r] multiplied by reweightFactor.
  uint32_t ratioReweights = 3;
  double reweightFactor = 4.0;
  int32_t maxLength = 1 << 15; // upper bound of a half-arc length (texels)
  // CBC time limit per component MILP (s); on expiry the best integer point is kept, and with
  // none the component's arc constraints are dropped (ArcDrop::Fallback, counted).
  double secondsLimit = 1.0;
  // Components with more merged variables skip the MILP and take the fallback directly: CBC's
  // root processing ignores its time limit: components of ~1,000 variables took it 3 to 40 s.
  uint32_t maxMilpVariables = 300;
  // Those larger components first get the windowed MILP: the exact optimum over the integers
  // within this radius of the least-squares relaxation (0: straight to the fallback).
  uint32_t windowRadius = 3;
  // Branch-and-bound nodes of the whole-component MILP that starts from a repaired LP vertex
  // (method (4)); -1: only secondsLimit bounds it. fg_cg57_hd_86k: 8 components of ~80 columns
  // ran 3 s each (CBC's clock overshoots its 1 s limit under load) for the points that 2,000
  // nodes (0.5-1 s) find; the node limit also makes those solves independent of the load.
  int32_t improveNodes = 2000;

  // The selection and the reweighting apply to sizes solved at MIP level at most this
  // (atMipLevel; the atlas passes its level l, §5): above it, the ratio rule alone. Default 0:
  // at l = 2 (bake-all's default) they keep the arcs the rule drops by pressing lengths to the
  // edge of [t/2, 2t] (suzanne: patch 22 at 0.72 x 0.60 of its target, 17 / 32.95 on one side;
  // osd_catmark_bishop: patch 80 at 5 / 8.21 by 7 / 4.66, an aspect error of 2.5 with every
  // half-arc within the bound), and cuts the rule made visible become x1 cuts that verify's
  // rendered band rejects: suzanne, fandisk_quads and osd_catmark_bishop exit 2 in bake-all at
  // R = 2 and 0 with the rule alone (suzanne's chart 21 / 22 cut fails even at R = 1.25, sizes
  // within 10% of their targets; under the rule alone every cut of chart 21 and 22 but one is
  // visible). setRatioSelection (an explicit `--ratio-selection R`) applies R at every level.
  uint32_t selectionMaxMipLevel = 0;

  // Patch-level bound (§4.4's ratio threshold applied to a whole patch): each rectangular patch's
  // width W (the sum of its side 0's half-arcs), height H (side 1) and aspect k = (W / T_w) /
  // (H / T_h) lie within [1 / r, r] of their targets T_w = (t_0 + t_2) / 2, T_h = (t_1 + t_3) / 2
  // (t_s: side s's summed half-arc targets), r = patchBound. The per-half-arc bounds of the ratio
  // rule and the selection compound: with every half-arc within [t/2, 2t] a patch's aspect may be
  // off by up to 4. Width and height are bounded where their target is at least ratioMinTarget,
  // the aspect where both are; at MIP levels up to patchBoundMaxMipLevel (atMipLevel).
  // Where. (1) The ratio selection's LP (ratio_selection.h) carries the exact rows for every
  // patch (T_w / r <= W <= r T_w, the same for H, W / T_w - r H / T_h <= 0,
  // W / T_w - H / (r T_h) >= 0), so its drops let every patch meet the bound. (2) The integer
  // solve adds rows lazily, for the patches the previous solve broke (up to patchBoundRounds
  // re-solves): integer intervals lo <= W <= hi, lo <= H <= hi, rows of the MILP like the
  // rectangle constraints, so the solve stays exact (CBC) within them. A broken aspect k > r is
  // split evenly (f = sqrt(k / r)): W <= floor(W_x / f) and H >= ceil(H_x f) for the solve's
  // W_x, H_x, a box every point of which has k <= r. The aspect row itself would join each
  // patch's width and height components, and joined, CBC took 1.5-3.5 s per solve on
  // osd_catmark_bishop's 184-variable component at MIP level 2 (17 s for the sizes, against 0.1
  // s); so the optimum is exact over the box, not over the aspect constraint. A component the
  // rows make infeasible gets the feasibility relaxation with the rows in it (its drops
  // ArcDrop::Bound); one where it drops nothing, that CBC leaves unsolved, or whose repair
  // leaves odd cycles has its patches' rows removed (patchBoundRelaxed). A patch whose bound has
  // no integer point at all (its sides' half-arc counts, r near 1) is never bounded
  // (patchBoundSkipped). 0: off, the default: `rectatlas atlas --patch-bound 2` at MIP level 0
  // (visible_cut_ratio / mips_mean / R10 / R90, main -> bound): suzanne 0.302 / 2.856 / 0.437 /
  // 2.167 -> 0.454 / 2.765 / 0.430 / 2.171; osd_catmark_bishop 0.294 / 3.540 / 0.506 / 2.054 ->
  // 0.210 / 3.497 / 0.393 / 2.143; fandisk_quads unchanged; t2q_bunny_hr_33k 0.018 / 2.690 /
  // 0.532 / 1.877 -> 0.112 / 2.594 / 0.523 / 1.799; t2q_stanford_bunny_37k 0.024 / 2.369 / 0.595
  // / 1.529 -> 0.024 / 2.362 / 0.599 / 1.530: mips_mean lower on four, visible cuts up on two,
  // and the sizing of all seam rounds 2-7x slower under the same load (bishop 3.2 -> 22 s,
  // t2q_bunny_hr_33k's first sizing 0.9 -> 21.6 s): not a gain to make it the default.
  double patchBound = 0.0;
  uint32_t patchBoundRounds = 4;
  // Default 0, as the selection's: at MIP level 2 with the ratio rule alone (bake-all's default)
  // the bound keeps cuts the rule drops, and bake-all's verify rejects them: suzanne and
  // osd_catmark_bishop exit 2 (0 without it). With the selection at every level as well
  // (`--ratio-selection 2 --patch-bound 2`) suzanne and osd_catmark_bishop exit 0 (2 with the
  // selection alone), but fandisk_quads still exits 2 (verify: chart 0 beside chart 2 at L1), so
  // the selection stays at level 0 (selectionMaxMipLevel). setRatioSelection and setPatchBound
  // apply the bound at every level.
  uint32_t patchBoundMaxMipLevel = 0;

  // `--patch-bound R`: patchBound R (0: off) at every MIP level. \throw InvalidInput for R in
  // (0, 1), negative or not finite.
  void setPatchBound(double bound);

  // `--ratio-selection R`: R = 0 turns the ratio selection and the reweighting off (the ratio
  // rule alone), R >= 1 turns both on with selectionBound R and ratioReweights 3, at every MIP
  // level (selectionMaxMipLevel = the largest), and the patch-level bound with them
  // (patchBoundMaxMipLevel = the largest; patchBound unchanged). \throw InvalidInput for R in (0, 1), negative
  // or not finite.
  void setRatioSelection(double bound);

  // These options for sizes solved at MIP level l: unchanged up to selectionMaxMipLevel, above it
  // the ratio rule alone (ratioSelection off, ratioReweights 0); above patchBoundMaxMipLevel no
  // patch-level bound (patchBound 0).
  SizeOptions atMipLevel(uint32_t level) const;
};

enum class SolverStatus : uint8_t {
  Optimal = 0,      // every component proven optimal
  TimeLimited = 1,  // some component's solution is feasible but not proven optimal: a MILP at its
                    // time limit, or an LP repair above the LP bound (timeLimitedComponents)
  Fallback = 2,     // some component was too large or unsolved in time: arcs dropped (counted)
};
const char* toString(SolverStatus status);

enum class ArcDrop : uint8_t {
  Kept = 0,
  Infeasible = 1,  // removed by the feasibility relaxation (least total length)
  Ratio = 2,       // removed because a length on its side left [t/2, 2t]
  Fallback = 3,    // removed by the fallback for a component too large or unsolved in time
  Seam = 4,        // made visible before solving (ArcConstraint::forcedVisible: §5 threshold)
  Parity = 5,      // removed to close an odd cycle of the windowed LP's half-integral vertex
                   // that no integer point near it closes (method (4)): one per cycle, the
                   // shortest on a side with T-nodes
  Selected = 6,    // removed before solving by the ratio selection (ratio_selection.h): the least
                   // total 3D length whose removal lets every length lie within [t/2, 2t]
  Bound = 7,       // removed by the feasibility relaxation of a component that the patch-level
                   // bound's rows made infeasible (SizeOptions::patchBound)
};

struct SizingResult {
  std::vector<int32_t> length;  // per half-arc, >= 1
  std::vector<ArcDrop> drop;    // per arc constraint of the problem
  SolverStatus status = SolverStatus::Optimal;
  uint32_t mergedVariables = 0;  // after union-find
  uint32_t closedForm = 0;       // components solved in closed form
  uint32_t milpComponents = 0;   // components given to CBC
  uint32_t milpVariables = 0, milpRows = 0;
  uint32_t rounds = 0;           // solves (1 + relaxation rounds)
  uint32_t relaxedInfeasible = 0, relaxedRatio = 0, relaxedFallback = 0;
  uint32_t relaxedSeam = 0;      // forced visible (§5 parametrization energy threshold)
  uint32_t relaxedParity = 0;    // ArcDrop::Parity
  uint32_t relaxedSelected = 0;  // ArcDrop::Selected
  uint32_t reweightRounds = 0;   // solves after the ratio rule's reweighting
  // Patch-level bound (SizeOptions::patchBound; 0: off): the bound used, solves after adding its
  // rows, patches that got rows, arc constraints dropped for them (ArcDrop::Bound, in
  // relaxedArcs), patches whose rows were removed again (their component found no solution with
  // them), patches with no integer point within the bound (never bounded), and patches whose
  // final size is outside the bound (relaxed, skipped, or rounds exhausted).
  double patchBound = 0;
  uint32_t boundRounds = 0;
  uint32_t boundedPatches = 0;
  uint32_t relaxedBound = 0;
  uint32_t patchBoundRelaxed = 0;
  uint32_t patchBoundSkipped = 0;
  uint32_t patchBoundViolations = 0;
  // The ratio selection's patch rows (RatioSelection): patches left out (their rows cannot meet
  // their half-arc boxes), and whether the LP was solved without the rows (none with them).
  uint32_t selectionPatchesLeftOut = 0;
  bool selectionPatchRowsDropped = false;
  bool selectionFailed = false;  // the ratio selection's LP had no solution (nothing selected)
  double selectionBound = 0;     // the ratio selection's bound r used, 0: off (the rule alone)
  uint32_t x2Fallback = 0;       // x2 constraints dropped by the fallback (in relaxedFallback): a
                                 // failed component with x2 rows loses only those first
  uint32_t fallbackComponents = 0;  // components whose arc constraints were all dropped
  uint32_t windowedComponents = 0;  // large components solved by the windowed MILP
  // Over all rounds: solves that returned a feasible integer point not proven optimal (a MILP
  // at its time limit, or an LP repair above the LP bound), and windowed components whose LP
  // vertex was fractional and got repaired (method (4)); repairGap sums their objective above
  // the LP bound (0: proven optimal over the window).
  uint32_t timeLimitedComponents = 0;
  uint32_t repairedComponents = 0;
  uint32_t cachedComponents = 0;  // solves skipped: the same component solved in an earlier round
  uint32_t reusedComponents = 0;  // solves skipped: the same component solved by an earlier call
                                  // with the same SizingCache (counted as solved here)
  double repairGap = 0;
  double objective = 0;          // sum w (x - t)^2 at the solution
  double seconds = 0;

  uint32_t relaxedArcs() const {
    return relaxedInfeasible + relaxedRatio + relaxedFallback + relaxedSeam + relaxedParity +
           relaxedSelected + relaxedBound;
  }
};

// Component solutions by content (a component's quadratics and rows), kept across calls: the
// atlas' seam rounds (§5) solve the same problem again with a few more arcs visible, which
// changes only the components those arcs touch. A component found in the cache takes the stored
// outcome of its solve (the same as solving it again: each solve is deterministic given its
// content, but for CBC's time limits), and a hit from an earlier call adds the counters its solve
// added (windowed, repaired, time-limited, repairGap), so a call's result and report do not
// depend on the cache but for reusedComponents and seconds. Components CBC left unsolved in time
// are not kept. The feasibility relaxations (§4.4) are kept by the content of their MILP, which
// does not depend on the targets (the atlas' fill rounds at other scales meet them again).
// Not thread-safe: one cache per sequence of calls.
class SizingCache {
 public:
  SizingCache();
  ~SizingCache();
  SizingCache(SizingCache&&) noexcept;
  SizingCache& operator=(SizingCache&&) noexcept;
  size_t size() const;  // stored components
  struct Impl;
  std::unique_ptr<Impl> impl;
};

// \pre problem.validate() is empty. \throw SolverError when CBC finds no integer solution for a
// system that the relaxation made feasible (cannot happen when every patch side is a variable).
SizingResult solveIntegerSizes(const SizingProblem& problem, const SizeOptions& options = {},
                               SizingCache* cache = nullptr);

// "" or the first broken invariant of a solution: a length < 1, a rectangle constraint whose
// opposite sums differ, a kept arc constraint that does not hold exactly.
std::string validate(const SizingProblem& problem, const SizingResult& result);

}  // namespace rectatlas::core::sizing
