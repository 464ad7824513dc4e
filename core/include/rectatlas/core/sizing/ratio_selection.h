// Paper §4.4, "if a solution produces an unfavorable ratio of half-arc length and its target
// length (we use a threshold of 2), we remove ... consistency constraints", with §4.4's penalty
// (the removed constraints' total 3D length): which arc constraints to drop so that the system
// has a solution with every length within [t / r, t r] of its target, chosen before the integer
// solve instead of after it.
//
// Why. Dropping every arc constraint of each side whose solved length left [t/2, 2t] (the rule
// as written) drops far more than needed where the constraints chain: one inconsistency squeezes
// lengths along a whole chain of patches, and every side on that chain is relaxed although
// freeing one arc would release them all (t2q_bunny_hr_33k: 1,178 sides out of range after the
// first solve, 37% of the cut length visible after the rounds).
//
// Method: one LP over the raw half-arcs (Clp's dual simplex), every rectangle constraint an
// equality, each active arc constraint m x_a - x_b = s+ - s- with s+, s- >= 0 of cost
// w_c (s+ + s-), and the box lo(t) <= x <= hi(t): [max(1, t / r), t r] for t >= minTarget (the
// ratio rule's range), [1, r minTarget] below (the ratio rule does not look at them; the bound
// keeps the LP from dumping an inconsistency into a short arc). The L1 cost makes the violated
// constraints few (an LP vertex); iterated reweighting w_c = length_c / (|s_c| + delta)
// (Candès, Wakin & Boyd 2008) moves the cost towards the number-weighted total length of the
// violated constraints, the §4.4 penalty. Constraints with |s_c| > tolerance are returned.
//
// With patchBound r_p > 0 (SizeOptions::patchBound) every rectangular patch also keeps its width
// W, height H and aspect (W / T_w) / (H / T_h) within [1 / r_p, r_p] of its targets (rows
// T_w / r_p <= W <= r_p T_w, the same for H, W / T_w - r_p H / T_h <= 0, W / T_w - H / (r_p T_h)
// >= 0; width and height where their target is at least minTarget, the aspect where both are),
// so the drops also let every patch's aspect stay within the bound: per-half-arc boxes alone
// allow an aspect error of r^2. A patch whose rows cannot meet its half-arc boxes is left out
// (patchesLeftOut); when the LP has no solution with the rows it is solved without them
// (patchRowsDropped).
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/sizing/sizing_problem.h"

namespace rectatlas::core::sizing {

struct RatioSelectionOptions {
  double bound = 2.0;       // r
  double minTarget = 4.0;   // below: the box [1, r minTarget]
  uint32_t reweights = 2;   // reweighted-L1 passes after the first LP
  double delta = 1.0;       // texels, the reweighting's floor
  double tolerance = 1e-6;  // |s| above this: dropped
  double patchBound = 0;    // r_p, 0: no patch rows
};

struct RatioSelection {
  std::vector<uint32_t> dropped;  // arc constraint ids, increasing
  bool solved = false;            // false: the LP had no solution (the box is empty somewhere)
  uint32_t lps = 0;               // LP solves
  uint32_t patchRows = 0;         // patch bound rows in the LP
  uint32_t patchesLeftOut = 0;    // patches whose bound cannot meet their half-arc boxes
  bool patchRowsDropped = false;  // the LP had no solution with the patch rows: solved without
};

// active[c]: the constraint takes part (inactive ones are already visible cuts).
// \throw InvalidInput when options.bound is below 1 (an empty box) or not finite.
RatioSelection selectRatioDrops(const SizingProblem& problem, const std::vector<uint8_t>& active,
                                const RatioSelectionOptions& options = {});

}  // namespace rectatlas::core::sizing
