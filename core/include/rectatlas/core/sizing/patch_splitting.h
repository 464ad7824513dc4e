// Paper §4.5, "Patch splitting" (and §4.3 "Invisible cuts", §4.4 "Multipliers"): a rectangular
// patch whose internal paths differ too much in length is split along some of them into
// sub-patches joined by invisible x2 cuts, the multipliers chosen for least distortion by
// incremental rounding.
//
// Candidates. For each direction d of a rectangular patch the internal paths are the grid lines
// of sizing_problem.h's target measurement (§4.1, §3.8 straight tracing): the quad strips that
// start on one side (side 3 for d = 0, side 0 for d = 1) and run to the opposite one; the rails
// between consecutive strips run along them: for d = 1 from side 0 to side 2 (parallel to sides 1
// and 3), for d = 0 from side 3 to side 1. Rail j (1 <= j < K for K strips) is a cut candidate when it is a straight grid line
// shared edge for edge by strips j - 1 and j, none of its edges is in the layout graph and its
// two end vertices carry no virtual turn (below). A direction where some strip cannot be traced
// has no candidates (the patch is counted in SplitReport::untraced).
//
// Energy (closed form, METHOD-NOTES "Splitting"). Strip k has extent h_k (the mean length of its
// two rails) and weight a_k (its 3D area, normalised to sum 1). A strip with multiplier
// m_k = 2^mu_k gets the extent H m_k in the rectangle for one common H, so its relative error is
// H m_k / h_k - 1; minimising sum a_k (H m_k / h_k - 1)^2 over H gives
//   E(m) = 1 - (sum a_k r_k)^2 / (sum a_k r_k^2),  r_k = m_k / h_k,
// 0 when every strip is at its own scale, and E(1) is the unsplit patch. Cuts are the rails
// between strips of different multipliers; each must be a x2 cut (|mu_k - mu_k+1| <= 1, §4.3),
// every multiplier lies in [1/4, 4] relative to the reference strip, and every sub-patch is at
// least minStrips strips wide.
//
// Incremental rounding. The reference strip (the largest weight) gets mu = 0. Then, one strip at
// a time: for every strip not yet rounded, its continuous optimum log2(h_k / H) (H optimal for
// the rounded ones) is rounded down and up; among the candidates that keep the constraints
// satisfiable (the x2 steps between rounded strips across the unrounded gaps), the one whose
// rounded set has the least energy is fixed. K rounds of K candidates evaluated in O(K): cubic in
// the number of paths. Runs shorter than minStrips are then merged into the neighbour run that
// gives the lower energy.
//
// Trigger and acceptance. A patch is considered when the longest of its rails in a direction is
// at least splitRatio times the shortest (§4.5 "too extreme"), and split along the direction of
// least energy when E(mu) <= (1 - minGain) E(1).
//
// Applying the cuts. The layout graph gets the cut rails' edges and its patches are extracted
// again (layout/patches.h). Virtual turns (Gmcg vertices inside fenced regions, whose turns are
// not the faces swept) are rebuilt from the layout's own recorded sweeps, so every turn of the
// old layout is kept; cut rails never end at such a vertex. The re-extracted layout must have
// exactly one more patch per cut, the same non-rectangular patches and pass layout::validate(),
// and every cut rail must be one arc between two rectangles; otherwise no patch is split
// (SplitReport::rejected, a fallback counted).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rectatlas/core/layout.h"

namespace rectatlas::core::sizing {

struct SplitOptions {
  // Off by default (`rectatlas atlas --split`): on the class C corpus meshes it is about neutral
  // (qf_armadillo_10k: 11 splits, 16 x2 cuts, MIPS 2.116 -> 2.117, R90 1.375 -> 1.392; an x2 cut
  // jumps the texel density by 2 across it, so area ratios tighten only when a patch's rails
  // differ by well over 2), and x2 rows make the sizing MILP slower (vox_bunny_9k 12 s -> 42 s).
  // On the Fig. 14 case it lowers MIPS (tests/atlas/test_splitting.cpp).
  bool enabled = false;
  double splitRatio = 2.0;  // longest / shortest rail of a direction that triggers splitting
  double minGain = 0.25;    // relative energy reduction required to split
  uint32_t minStrips = 2;   // narrowest sub-patch, in strips
  int32_t maxExponent = 2;  // multipliers in [2^-maxExponent, 2^maxExponent] (paper: 1/4 .. 4)
};

// One x2 cut of the split layout: arc `arc` (of the split layout), coarse on patch `coarse`,
// fine (twice the parametric length) on patch `fine`.
struct X2Cut {
  uint32_t arc = 0;
  uint32_t coarse = 0, fine = 0;
  double length = 0;  // 3D length of the cut
};

// The plan for one direction of one patch (for tests and reports).
struct SplitPlan {
  uint32_t patch = 0;       // in the input layout
  uint32_t direction = 0;   // 0: rails from side 3 to side 1; 1: from side 0 to side 2
  std::vector<double> extent, weight;  // per strip
  std::vector<int32_t> exponent;       // per strip: mu_k
  std::vector<uint32_t> cutRails;      // rails j (between strips j - 1 and j) that are cuts
  double energyBefore = 0, energyAfter = 0;
};

struct SplitReport {
  uint32_t candidates = 0;  // patches whose rail ratio reached splitRatio
  uint32_t splits = 0;      // patches split
  uint32_t cuts = 0;        // x2 cuts made (= sub-patches - splits)
  uint32_t untraced = 0;    // candidate directions with a strip that could not be traced
  uint32_t rejected = 0;    // 1 when the re-extracted layout disagreed (fallback: no split)
  double energyBefore = 0, energyAfter = 0;  // summed over split patches (area-weighted)
  double seconds = 0;
};

struct SplitResult {
  // The split layout (the input's copy with its patches re-extracted); null when nothing was
  // split: the input layout is then the atlas's layout.
  std::shared_ptr<const LayoutResult> layout;
  std::vector<X2Cut> x2Cuts;   // arcs of *layout
  std::vector<SplitPlan> plans;  // the accepted plans
  SplitReport report;
};

// The energy E(m) of the header comment for multipliers 2^exponent (exposed for tests).
double splitEnergy(const std::vector<double>& extent, const std::vector<double>& weight,
                   const std::vector<int32_t>& exponent);

// Multipliers by incremental rounding (header comment), reference strip at 0.
std::vector<int32_t> roundMultipliers(const std::vector<double>& extent,
                                      const std::vector<double>& weight, const SplitOptions& options);

// \pre layout.validate() is empty.
SplitResult splitPatches(const LayoutResult& layout, const SplitOptions& options = {});

}  // namespace rectatlas::core::sizing
