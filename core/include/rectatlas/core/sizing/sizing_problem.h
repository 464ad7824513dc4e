// Paper §4.1, "Problem formulation" and "Arc length estimation": the half-arcs of a T-layout,
// one target length (in texels) per half-arc, and the consistency constraints of §4.2 between
// them, as a plain system that integer_sizes.h solves and that tests can also build by hand.
//
// A half-arc is one side of one arc as seen from one patch: entry i of PatchLayout::sideArcs is
// half-arc i, so a patch side owns the half-arcs [side.firstArc, side.firstArc + side.arcCount).
// An interior arc has two half-arcs (one per patch beside it), an arc on the mesh boundary one.
//
// Targets (§4.1). For each patch the average width and height are measured in 3D along the paths
// parallel to its sides: the two sides themselves plus, where the patch interior is a regular
// grid of quads (always in MCG mode), every internal grid line from one side to the opposite one
// (§3.8's straight tracing: across a quad to the opposite edge). Where an internal line cannot be
// traced (a non-quad face, or it leaves the patch elsewhere) only the two sides are averaged and
// the patch is counted in `untracedPatches`. The average is spread over a side's arcs by their
// edge counts (METHOD-NOTES) and multiplied by the global texel scale: sqrt(N_T / A) for a
// requested texel count N_T, or texels per unit length, divided by 2^l for MIP level l (§5).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rectatlas/core/layout.h"
#include "rectatlas/core/sizing/patch_splitting.h"

namespace rectatlas::core::sizing {

// An arc constraint of §4.2: x[a] * multiplier == x[b] (multiplier 1 across layout cuts; 2 only
// across cuts made by patch splitting, §4.3).
struct ArcConstraint {
  uint32_t a = 0, b = 0;    // half-arcs
  uint32_t multiplier = 1;  // 1 or 2
  uint32_t arc = 0;         // the layout arc (for reports); kInvalidIndex when built by hand
  double length = 0;        // 3D length of the arc: the relaxation's penalty (§4.4)
  // Made visible before solving by the parametrization energy threshold (§5; ArcDrop::Seam).
  bool forcedVisible = false;
};

// One patch as the solver sees it: four sides, each a run of half-arcs, opposite sums equal
// (§4.2, rectangle constraints: side 0 == side 2, side 1 == side 3).
struct SizingPatch {
  uint32_t sideFirst[4] = {0, 0, 0, 0};  // into SizingProblem::sideHalfArcs
  uint32_t sideCount[4] = {0, 0, 0, 0};
};

struct SizingProblem {
  std::vector<double> target;          // per half-arc, texels at the solved MIP level, > 0
  std::vector<SizingPatch> patches;
  std::vector<uint32_t> sideHalfArcs;  // half-arc ids, side by side
  std::vector<ArcConstraint> arcConstraints;

  uint32_t halfArcCount() const { return static_cast<uint32_t>(target.size()); }
  // "" or the first malformed element (a half-arc id out of range, an empty side, a target that
  // is not finite and positive, a multiplier other than 1 or 2).
  std::string validate() const;
};

struct TargetOptions {
  // Texel scale. Exactly one of the two is used: texelsPerUnit when > 0, else sqrt(texels / A).
  double texels = 1 << 20;      // requested texel count N_T (§4.1), texels at MIP level 0
  double texelsPerUnit = 0;     // texels per unit of 3D length at MIP level 0; 0: use `texels`
  uint32_t mipLevel = 0;        // l: targets divided by 2^l (§5)
  double minTarget = 1e-3;      // floor for a target (texels): keeps zero-length arcs solvable
};

// What the measurement found (§4.1).
struct TargetReport {
  double area = 0;                 // total 3D area of the layout mesh (units^2)
  double texelsPerUnit = 0;        // the scale used, at MIP level 0
  uint32_t untracedPatches = 0;    // patches measured by their sides only
};

// Half-arcs, arc constraints (multiplier 1, one per interior arc), patches and targets of a
// layout. Patches that are not rectangular (open patches may not be, patches.h) take no part:
// their half-arcs get targets but appear in no patch; their arcs' constraints are left out and
// such arcs count as visible cuts. x2Cuts (patch splitting, §4.5; arcs of `layout`): their arc
// constraints get multiplier 2, a = the coarse patch's half-arc, b = the fine one's.
// \throw InvalidInput when the scale options are out of range.
SizingProblem buildSizingProblem(const LayoutResult& layout, const TargetOptions& options,
                                 TargetReport* report = nullptr,
                                 const std::vector<X2Cut>* x2Cuts = nullptr);

// 3D length of each layout arc (sum of its edge lengths).
std::vector<double> arcLengths(const LayoutResult& layout);

}  // namespace rectatlas::core::sizing
