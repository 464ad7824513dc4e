// Integer sizes (paper §4): exact answers on small layouts and hand-built systems, the
// feasibility relaxation dropping the shortest arc, and must-fail cases of validate().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "../mesh_builders.h"
#include "layout_fixture.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/sizing/integer_sizes.h"
#include "rectatlas/core/sizing/sizing_problem.h"

namespace rectatlas::core::sizing {
namespace {

using rectatlas::test::Built;
using rectatlas::test::layoutOf;

int32_t sideSum(const SizingProblem& P, const SizingResult& R, uint32_t patch, uint32_t side) {
  int32_t sum = 0;
  for (uint32_t i = 0; i < P.patches[patch].sideCount[side]; ++i)
    sum += R.length[P.sideHalfArcs[P.patches[patch].sideFirst[side] + i]];
  return sum;
}

TEST(Sizing, FlatGridAtOneTexelPerUnitIsFourByThree) {
  const auto b = layoutOf(test::grid(4, 3));
  ASSERT_EQ(b->layout.patchCount(), 1u);
  TargetOptions t;
  t.texelsPerUnit = 1;
  TargetReport rep;
  const SizingProblem P = buildSizingProblem(b->layout, t, &rep);
  EXPECT_EQ(P.validate(), "");
  EXPECT_DOUBLE_EQ(rep.area, 12.0);
  EXPECT_EQ(rep.untracedPatches, 0u);
  EXPECT_TRUE(P.arcConstraints.empty());  // every arc is on the mesh boundary
  const SizingResult R = solveIntegerSizes(P);
  EXPECT_EQ(validate(P, R), "");
  // Side 0 starts at corner 0; whichever direction it is, the sides are 4 and 3 long.
  const int32_t a = sideSum(P, R, 0, 0), c = sideSum(P, R, 0, 1);
  EXPECT_EQ(std::min(a, c), 3);
  EXPECT_EQ(std::max(a, c), 4);
  EXPECT_DOUBLE_EQ(R.objective, 0.0);
  EXPECT_EQ(R.status, SolverStatus::Optimal);
}

TEST(Sizing, MipLevelDividesTargets) {
  const auto b = layoutOf(test::grid(8, 4));
  TargetOptions t;
  t.texelsPerUnit = 1;
  t.mipLevel = 2;
  const SizingProblem P = buildSizingProblem(b->layout, t);
  const SizingResult R = solveIntegerSizes(P);
  const int32_t a = sideSum(P, R, 0, 0), c = sideSum(P, R, 0, 1);
  EXPECT_EQ(std::min(a, c), 1);
  EXPECT_EQ(std::max(a, c), 2);
}

TEST(Sizing, TexelCountSetsTheScale) {
  const auto b = layoutOf(test::grid(4, 4));
  TargetOptions t;
  t.texels = 64;  // area 16: sqrt(64 / 16) = 2 texels per unit
  TargetReport rep;
  const SizingProblem P = buildSizingProblem(b->layout, t, &rep);
  EXPECT_DOUBLE_EQ(rep.texelsPerUnit, 2.0);
  const SizingResult R = solveIntegerSizes(P);
  EXPECT_EQ(sideSum(P, R, 0, 0), 8);
  EXPECT_EQ(sideSum(P, R, 0, 1), 8);
}

TEST(Sizing, SubdividedCubeGivesSixEqualSquaresWithEveryArcKept) {
  LayoutOptions sixFaces;  // the traced graph's six cube faces (track removal leaves two strips)
  sixFaces.removeTracks = false;
  const auto b = layoutOf(test::subdividedCube(3), sixFaces);
  ASSERT_EQ(b->layout.patchCount(), 6u);
  TargetOptions t;
  t.texelsPerUnit = 2;
  const SizingProblem P = buildSizingProblem(b->layout, t);
  EXPECT_EQ(P.arcConstraints.size(), 12u);  // the cube's 12 edges
  const SizingResult R = solveIntegerSizes(P);
  EXPECT_EQ(validate(P, R), "");
  for (uint32_t p = 0; p < 6; ++p)
    for (uint32_t s = 0; s < 4; ++s) EXPECT_EQ(sideSum(P, R, p, s), 6) << p << " " << s;
  for (ArcDrop d : R.drop) EXPECT_EQ(d, ArcDrop::Kept);
  EXPECT_EQ(R.relaxedArcs(), 0u);
}

// Two patches whose rectangle and arc constraints conflict: P's bottom is arc A, its top arcs
// B + C (a T-node); Q's bottom is arc B, its top arc A. Keeping both arc constraints forces
// x_C = 0, so the relaxation must drop one: B, the shorter (length 2 against 5).
SizingProblem conflicting() {
  SizingProblem P;
  // Half-arcs: P: A0 D1 B2 C3 E4, Q: B5 F6 A7 G8.
  P.target = {4, 3, 2, 2, 3, 2, 3, 4, 3};
  SizingPatch p, q;
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  p.sideFirst[0] = 0, p.sideCount[0] = 1;
  p.sideFirst[1] = 1, p.sideCount[1] = 1;
  p.sideFirst[2] = 2, p.sideCount[2] = 2;
  p.sideFirst[3] = 4, p.sideCount[3] = 1;
  q.sideFirst[0] = 5, q.sideCount[0] = 1;
  q.sideFirst[1] = 6, q.sideCount[1] = 1;
  q.sideFirst[2] = 7, q.sideCount[2] = 1;
  q.sideFirst[3] = 8, q.sideCount[3] = 1;
  P.patches = {p, q};
  P.arcConstraints = {{0, 7, 1, 0, 5.0}, {2, 5, 1, 1, 2.0}};
  return P;
}

// The §4.4 ratio rule alone, as before the ratio selection and the reweighting were on by
// default (`rectatlas atlas --ratio-selection 0`).
// The ratio rule alone: no selection, no reweighting, no patch-level bound.
SizeOptions ratioRuleOnly() {
  SizeOptions o;
  o.setRatioSelection(0);
  o.patchBound = 0;
  return o;
}

// The feasibility relaxation alone (the ratio selection would drop B first: no point of its box
// keeps both).
SizeOptions feasibilityOnly() { return ratioRuleOnly(); }

// A patch whose four sides are one half-arc each: first, first + 1, first + 2, first + 3.
SizingPatch oneArcPerSide(uint32_t first) {
  SizingPatch p;
  for (uint32_t s = 0; s < 4; ++s) p.sideFirst[s] = first + s, p.sideCount[s] = 1;
  return p;
}

// The ratio selection at 1.25 with reweighting (`rectatlas atlas --ratio-selection 1.25`; the
// default bound is the ratio rule's 2).
SizeOptions withSelection() {
  SizeOptions o;
  o.setRatioSelection(1.25);
  o.patchBound = 0;
  return o;
}

TEST(Sizing, ConflictDropsTheShortestArc) {
  const SizingProblem P = conflicting();
  ASSERT_EQ(P.validate(), "");
  const SizingResult R = solveIntegerSizes(P, feasibilityOnly());
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.drop[1], ArcDrop::Infeasible);
  EXPECT_EQ(R.relaxedInfeasible, 1u);
  EXPECT_EQ(R.length[0], R.length[7]);
  EXPECT_EQ(R.length[0], R.length[2] + R.length[3]);
  // Once B is free, A = Q's bottom = Q's top is one variable X with targets 4, 4, 2 (weights
  // 1/4, 1/4, 1: f = 1.5 X^2 - 8 X) and P's top B + C = X with targets 2, 2. X = 4: -8 + 0;
  // X = 3: -10.5 + 1 (B, C = 1, 2); X = 2: -10 + 2. The integer optimum is X = 3.
  EXPECT_EQ(R.length[0], 3);
  EXPECT_EQ(R.length[5], 3);
  EXPECT_EQ(R.length[2] * R.length[3], 2);
}

TEST(Sizing, ConflictDropsTheOtherArcWhenItIsShorter) {
  SizingProblem P = conflicting();
  P.arcConstraints[0].length = 1.0;
  const SizingResult R = solveIntegerSizes(P, feasibilityOnly());
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.drop[0], ArcDrop::Infeasible);
  EXPECT_EQ(R.drop[1], ArcDrop::Kept);
}

// The ratio selection on the conflict: the same least-length choice, made before the
// first solve, and the same exact optimum X = 3.
TEST(Sizing, RatioSelectionDropsTheShortestArcOfTheConflict) {
  for (double lengthA : {5.0, 1.0}) {
    SizingProblem P = conflicting();
    P.arcConstraints[0].length = lengthA;
    const SizingResult R = solveIntegerSizes(P, withSelection());
    EXPECT_EQ(validate(P, R), "");
    EXPECT_EQ(R.relaxedInfeasible, 0u);
    EXPECT_EQ(R.relaxedSelected, 1u);
    EXPECT_EQ(R.drop[lengthA > 2 ? 1 : 0], ArcDrop::Selected) << lengthA;
    EXPECT_EQ(R.drop[lengthA > 2 ? 0 : 1], ArcDrop::Kept) << lengthA;
  }
  const SizingResult R = solveIntegerSizes(conflicting(), withSelection());
  EXPECT_EQ(R.length[0], 3);
  EXPECT_EQ(R.length[5], 3);
  EXPECT_EQ(R.length[2] * R.length[3], 2);
}

// Components above maxMilpVariables take the windowed MILP (integer_sizes.h, method (4)): on
// the conflict above it first finds no point in its window, the feasibility relaxation drops B
// as before, and the second round reaches the same exact optimum X = 3.
TEST(Sizing, WindowedMilpOnTheConflictGivesTheSameExactAnswer) {
  const SizingProblem P = conflicting();
  SizeOptions o = feasibilityOnly();
  o.maxMilpVariables = 0;  // every component with a row goes to the windowed MILP
  const SizingResult R = solveIntegerSizes(P, o);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_GE(R.windowedComponents, 1u);
  EXPECT_EQ(R.fallbackComponents, 0u);
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.drop[1], ArcDrop::Infeasible);
  EXPECT_EQ(R.length[0], 3);
  EXPECT_EQ(R.length[5], 3);
  EXPECT_EQ(R.length[2] * R.length[3], 2);
}

// On corpus layouts the windowed MILP (every component forced to it) reaches the objective of the
// breakpoint MILP, keeping every arc constraint that one keeps.
TEST(Sizing, WindowedMilpMatchesTheBreakpointMilpOnCorpusMeshes) {
  for (const char* name : {"qf_bunny_5k", "fandisk_quads"}) {
    const std::filesystem::path path =
        std::filesystem::path(RA_SHARED_DIR) / "corpus" / (std::string(name) + ".obj");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
    const auto b = layoutOf(readMesh(path.string()));
    TargetOptions t;
    t.texels = 1 << 18;
    const SizingProblem P = buildSizingProblem(b->layout, t);
    // The drops of the ratio rule, not the selection's: with the selection's drop set on
    // qf_bunny_5k the windowed optimum is 1% above the breakpoint MILP's (8.624 against 8.529:
    // the window around the least-squares relaxation misses the optimum).
    const SizeOptions a = ratioRuleOnly();
    const SizingResult A = solveIntegerSizes(P, a);
    SizeOptions o = a;
    o.maxMilpVariables = 0;
    const SizingResult W = solveIntegerSizes(P, o);
    EXPECT_EQ(validate(P, W), "") << name;
    EXPECT_GT(W.windowedComponents, 0u) << name;
    EXPECT_EQ(W.fallbackComponents, 0u) << name;
    EXPECT_NEAR(W.objective, A.objective, 1e-9 * std::max(1.0, A.objective)) << name;
    EXPECT_EQ(W.relaxedArcs(), A.relaxedArcs()) << name;
  }
}

TEST(Sizing, RatioRuleRelaxesASideFarFromItsTarget) {
  // One strip of two patches side by side sharing arc S; P is 10 x 10, Q's targets ask 10 x 40
  // but S forces Q's height 10: ratio 4 > 2 drops S.
  // Q's sides 1 and 3 are its height: targets 40.
  SizingProblem P;
  P.target = {10, 10, 10, 10, 10, 40, 10, 40};
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7};
  P.patches = {oneArcPerSide(0), oneArcPerSide(4)};
  P.arcConstraints = {{1, 7, 1, 0, 10.0}};  // P's right side is Q's left side (heights)
  const SizingResult R = solveIntegerSizes(P, ratioRuleOnly());
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.drop[0], ArcDrop::Ratio);
  EXPECT_EQ(R.length[1], 10);
  EXPECT_EQ(R.length[7], 40);
}

// P (targets 10 x 10) and Q (width 10, height 25) side by side, P's right side tied to Q's left
// (arc S): one height X for both, f = 2 (4/100) (X - 10)^2 + 2 (4/625) (X - 25)^2, X = 12 (12.07
// relaxed): Q at 12 / 25 < 1/2, so the ratio rule alone drops S. Reweighting Q's two heights by 4
// first: f = 0.08 (X - 10)^2 + 0.0512 (X - 25)^2, X = 16 (f(16) = 7.027 < f(15) = 7.12): 16/25
// and 16/10 are both within [1/2, 2] and S stays invisible.
TEST(Sizing, RatioReweightingKeepsAnArcTheRatioRuleDrops) {
  SizingProblem P;
  P.target = {10, 10, 10, 10, 10, 25, 10, 25};
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7};
  P.patches = {oneArcPerSide(0), oneArcPerSide(4)};
  P.arcConstraints = {{1, 7, 1, 0, 10.0}};
  const SizingResult B = solveIntegerSizes(P, ratioRuleOnly());
  EXPECT_EQ(validate(P, B), "");
  EXPECT_EQ(B.drop[0], ArcDrop::Ratio);
  EXPECT_EQ(B.length[1], 10);
  EXPECT_EQ(B.length[7], 25);

  SizeOptions o = withSelection();
  o.ratioSelection = false;  // the selection (1.25) would drop S: P's [8, 12.5] misses Q's [20, 31.25]
  const SizingResult R = solveIntegerSizes(P, o);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.reweightRounds, 1u);
  EXPECT_EQ(R.relaxedArcs(), 0u);
  for (uint32_t h : {1u, 3u, 5u, 7u}) EXPECT_EQ(R.length[h], 16) << h;

  const SizingResult S = solveIntegerSizes(P, withSelection());  // the selection drops S first
  EXPECT_EQ(validate(P, S), "");
  EXPECT_EQ(S.drop[0], ArcDrop::Selected);
  EXPECT_EQ(S.relaxedSelected, 1u);
}

// The default: the selection at the ratio rule's own bound 2 with reweighting. On the pair above
// its boxes overlap (P's heights [5, 20], Q's [12.5, 50]), so it selects nothing, and the
// reweighting keeps S at X = 16 as before; the ratio rule alone drops it.
TEST(Sizing, DefaultSelectionAtTheRatioBoundKeepsWhatTheBoundAllows) {
  const SizeOptions d;
  EXPECT_TRUE(d.ratioSelection);
  EXPECT_DOUBLE_EQ(d.selectionBound, d.ratioBound);
  EXPECT_EQ(d.ratioReweights, 3u);
  SizingProblem P;
  P.target = {10, 10, 10, 10, 10, 25, 10, 25};
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7};
  P.patches = {oneArcPerSide(0), oneArcPerSide(4)};
  P.arcConstraints = {{1, 7, 1, 0, 10.0}};
  // Without the patch-level bound (patchBound 0, the default).
  EXPECT_DOUBLE_EQ(d.patchBound, 0.0);
  const SizingResult R = solveIntegerSizes(P, d);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_FALSE(R.selectionFailed);
  EXPECT_EQ(R.relaxedSelected, 0u);
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.reweightRounds, 1u);
  for (uint32_t h : {1u, 3u, 5u, 7u}) EXPECT_EQ(R.length[h], 16) << h;
  // With it (`--patch-bound 2`): the first solve's X = 12 leaves Q at 10 x 12 for 10 x 25,
  // k = 2.083; its box W <= floor(10 / 1.0206) = 9, H >= ceil(12 x 1.0206) = 13 gives X = 13,
  // W = 9 (k = 1.731), every half-arc within [t/2, 2t]: no reweighting, S kept.
  SizeOptions db = d;
  db.setPatchBound(2);
  const SizingResult Rb = solveIntegerSizes(P, db);
  EXPECT_EQ(validate(P, Rb), "");
  EXPECT_EQ(Rb.drop[0], ArcDrop::Kept);
  EXPECT_EQ(Rb.reweightRounds, 0u);
  EXPECT_EQ(Rb.boundedPatches, 1u);
  for (uint32_t h : {1u, 3u, 5u, 7u}) EXPECT_EQ(Rb.length[h], 13) << h;
  EXPECT_EQ(Rb.length[4], 9);
  EXPECT_EQ(Rb.length[6], 9);
  EXPECT_EQ(Rb.length[0], 10);
  // Q's heights asked 50 > 2 x 20: no length within [t/2, 2t] keeps S, the selection drops it.
  P.target[5] = P.target[7] = 50;
  const SizingResult F = solveIntegerSizes(P, d);
  EXPECT_EQ(validate(P, F), "");
  EXPECT_EQ(F.drop[0], ArcDrop::Selected);
  EXPECT_EQ(F.relaxedRatio, 0u);
  EXPECT_EQ(F.length[7], 50);
}

// Patch-level bound (SizeOptions::patchBound). P (targets 6 x 6) right of Q (12 x 12) shares
// Q's height (arc S); U1 and U2 (24 x 12 each) stacked on Q share its width (arcs T1, T2). Every
// half-arc of the solution stays within [t/2, 2t], so the rule keeps all three arcs, but Q's
// height is pressed down by P and its width up by U1 and U2.
SizingProblem pressedPatch() {
  SizingProblem P;
  P.target = {6, 6, 6, 6, 12, 12, 12, 12, 24, 12, 24, 12, 24, 12, 24, 12};
  for (uint32_t h = 0; h < 16; ++h) P.sideHalfArcs.push_back(h);
  P.patches = {oneArcPerSide(0), oneArcPerSide(4), oneArcPerSide(8), oneArcPerSide(12)};
  P.arcConstraints = {{1, 7, 1, 0, 6.0}, {6, 8, 1, 1, 12.0}, {10, 12, 1, 2, 24.0}};
  return P;
}

double aspectError(const SizingProblem& P, const SizingResult& R, uint32_t p) {
  const SizingPatch& sp = P.patches[p];
  const double tw = 0.5 * (P.target[P.sideHalfArcs[sp.sideFirst[0]]] + P.target[P.sideHalfArcs[sp.sideFirst[2]]]);
  const double th = 0.5 * (P.target[P.sideHalfArcs[sp.sideFirst[1]]] + P.target[P.sideHalfArcs[sp.sideFirst[3]]]);
  const double k = (R.length[P.sideHalfArcs[sp.sideFirst[0]]] / tw) / (R.length[P.sideHalfArcs[sp.sideFirst[1]]] / th);
  return std::max(k, 1 / k);
}

TEST(Sizing, PatchBoundKeepsAnAspectTheHalfArcBoundsLetThrough) {
  const SizingProblem P = pressedPatch();
  ASSERT_EQ(P.validate(), "");
  // Without the bound: heights X = 7 (f = 2 (4/36)(X - 6)^2 + 2 (4/144)(X - 12)^2, 7.2 relaxed),
  // widths W = 16 (Q's two at 12, U1's and U2's four at 24: 16 exactly); Q at 16 x 7 for 12 x 12,
  // k = (16/12) / (7/12) = 2.286 > 2, every half-arc within [t/2, 2t]: nothing relaxed.
  SizeOptions off = ratioRuleOnly();
  const SizingResult A = solveIntegerSizes(P, off);
  EXPECT_EQ(validate(P, A), "");
  EXPECT_EQ(A.relaxedArcs(), 0u);
  EXPECT_EQ(A.length[5], 7);
  EXPECT_EQ(A.length[4], 16);
  EXPECT_NEAR(aspectError(P, A, 1), 16.0 / 7.0, 1e-12);
  EXPECT_DOUBLE_EQ(A.patchBound, 0.0);
  EXPECT_EQ(A.boundedPatches, 0u);
  // With it (r = 2): Q broke its aspect (k = 2.286), split f = sqrt(k / 2) = 1.069: W <= 14 =
  // floor(16 / f), H >= 8 = ceil(7 f), a box every point of which has k <= 14 / 8 < 2. The solve in
  // that box: X = 8, W = 14 (its corner: the unconstrained optimum lies outside), k = 1.75.
  SizeOptions on = ratioRuleOnly();
  on.patchBound = 2;
  const SizingResult B = solveIntegerSizes(P, on);
  EXPECT_EQ(validate(P, B), "");
  EXPECT_EQ(B.relaxedArcs(), 0u);
  for (ArcDrop d : B.drop) EXPECT_EQ(d, ArcDrop::Kept);
  EXPECT_EQ(B.length[5], 8);
  EXPECT_EQ(B.length[1], 8);  // P's height, tied by S
  EXPECT_EQ(B.length[4], 14);
  EXPECT_EQ(B.length[8], 14);  // U1's width, tied by T1
  EXPECT_NEAR(aspectError(P, B, 1), 1.75, 1e-12);
  EXPECT_LE(aspectError(P, B, 1), 2.0);
  EXPECT_DOUBLE_EQ(B.patchBound, 2.0);
  EXPECT_EQ(B.boundedPatches, 1u);
  EXPECT_EQ(B.boundRounds, 1u);
  EXPECT_EQ(B.patchBoundViolations, 0u);
  EXPECT_EQ(B.patchBoundRelaxed, 0u);
  EXPECT_EQ(B.relaxedBound, 0u);
  for (uint32_t p = 0; p < 4; ++p) EXPECT_LE(aspectError(P, B, p), 2.0) << p;
  // The selection at 2 with its patch rows, reweighting, bound 2: the same.
  SizeOptions all;
  all.setPatchBound(2);
  const SizingResult D = solveIntegerSizes(P, all);
  EXPECT_EQ(validate(P, D), "");
  EXPECT_EQ(D.relaxedArcs(), 0u);
  EXPECT_EQ(D.length[5], 8);
  EXPECT_EQ(D.length[4], 14);
  // A looser bound lets k = 2.286 through: r = 2.5 adds nothing.
  on.patchBound = 2.5;
  const SizingResult C = solveIntegerSizes(P, on);
  EXPECT_EQ(C.length, A.length);
  EXPECT_EQ(C.boundedPatches, 0u);
}

// A bound the patch cannot meet even alone: its sides 1 and 3 carry 9 half-arcs each (its height
// is at least 9) for a height target of 4.05, and r = 2 asks H <= 8. The patch is skipped
// (counted, and counted outside the bound), the solve is the unbounded one.
TEST(Sizing, PatchBoundSkipsAPatchWithNoIntegerPointAndRejectsBadBounds) {
  SizingProblem P;
  // One patch: side 0 one half-arc (target 40), side 2 one (40), sides 1 and 3 nine each (0.45).
  P.target = {40, 40};
  P.sideHalfArcs = {0};
  for (uint32_t i = 0; i < 9; ++i) P.target.push_back(0.45), P.sideHalfArcs.push_back(2 + i);
  P.sideHalfArcs.push_back(1);
  for (uint32_t i = 0; i < 9; ++i) P.target.push_back(0.45), P.sideHalfArcs.push_back(11 + i);
  SizingPatch sp;
  sp.sideFirst[0] = 0, sp.sideCount[0] = 1;
  sp.sideFirst[1] = 1, sp.sideCount[1] = 9;
  sp.sideFirst[2] = 10, sp.sideCount[2] = 1;
  sp.sideFirst[3] = 11, sp.sideCount[3] = 9;
  P.patches = {sp};
  ASSERT_EQ(P.validate(), "");
  // H = 9 (every length >= 1), T_h = 4.05, T_w = 40: k = (40/40) / (9/4.05) = 0.45 < 1/2, and
  // no H in [ceil(4.05 / 2), floor(8.1)] = [3, 8] reaches 9.
  SizeOptions o = ratioRuleOnly();
  o.patchBound = 2;
  const SizingResult R = solveIntegerSizes(P, o);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.length[0], 40);
  EXPECT_EQ(R.patchBoundSkipped, 1u);
  EXPECT_EQ(R.boundedPatches, 0u);
  EXPECT_EQ(R.patchBoundViolations, 1u);
  for (double bad : {0.5, -1.0, std::nan("")}) {
    o.patchBound = bad;
    EXPECT_THROW(solveIntegerSizes(P, o), InvalidInput) << bad;
  }
}

TEST(Sizing, SetRatioSelectionTurnsBothOnOrOffAndRejectsAnEmptyBound) {
  SizeOptions o;
  o.setRatioSelection(0);
  EXPECT_FALSE(o.ratioSelection);
  EXPECT_EQ(o.ratioReweights, 0u);
  o.setRatioSelection(1.5);
  EXPECT_TRUE(o.ratioSelection);
  EXPECT_DOUBLE_EQ(o.selectionBound, 1.5);
  EXPECT_EQ(o.ratioReweights, 3u);
  for (double bad : {0.5, -1.0, std::nan("")}) EXPECT_THROW(o.setRatioSelection(bad), InvalidInput) << bad;
}

// The default applies the selection and the reweighting at MIP level 0 only (selectionMaxMipLevel
// 0): above, atMipLevel gives the ratio rule alone; an explicit bound applies at every level.
TEST(Sizing, AtMipLevelKeepsTheSelectionAtLevelZeroOnlyUnlessSetExplicitly) {
  const SizeOptions d;
  EXPECT_EQ(d.selectionMaxMipLevel, 0u);
  const SizeOptions l0 = d.atMipLevel(0);
  EXPECT_TRUE(l0.ratioSelection);
  EXPECT_DOUBLE_EQ(l0.selectionBound, 2.0);
  EXPECT_EQ(l0.ratioReweights, 3u);
  for (uint32_t l : {1u, 2u, 15u}) {
    const SizeOptions o = d.atMipLevel(l);
    EXPECT_FALSE(o.ratioSelection) << l;
    EXPECT_EQ(o.ratioReweights, 0u) << l;
    EXPECT_DOUBLE_EQ(o.ratioBound, d.ratioBound) << l;  // the ratio rule itself is unchanged
    EXPECT_EQ(o.maxRounds, d.maxRounds) << l;
  }
  SizeOptions e;
  e.setRatioSelection(2);
  for (uint32_t l : {0u, 2u, 15u}) {
    const SizeOptions o = e.atMipLevel(l);
    EXPECT_TRUE(o.ratioSelection) << l;
    EXPECT_DOUBLE_EQ(o.selectionBound, 2.0) << l;
    EXPECT_EQ(o.ratioReweights, 3u) << l;
  }
  e.setRatioSelection(0);
  EXPECT_FALSE(e.atMipLevel(0).ratioSelection);
  // The solver reports the bound it used.
  SizingProblem P;
  P.target = {10, 10, 10, 10, 10, 25, 10, 25};
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7};
  P.patches = {oneArcPerSide(0), oneArcPerSide(4)};
  P.arcConstraints = {{1, 7, 1, 0, 10.0}};
  EXPECT_DOUBLE_EQ(solveIntegerSizes(P, d.atMipLevel(0)).selectionBound, 2.0);
  const SizingResult R2 = solveIntegerSizes(P, d.atMipLevel(2));
  EXPECT_DOUBLE_EQ(R2.selectionBound, 0.0);
  EXPECT_EQ(R2.reweightRounds, 0u);
  EXPECT_EQ(R2.drop[0], ArcDrop::Ratio);  // as the rule alone (RatioReweightingKeepsAnArc...)
  // The patch-level bound is off by default, and set directly (patchBound) it applies up to
  // patchBoundMaxMipLevel 0; setPatchBound and setRatioSelection apply it at every level, where
  // it keeps S (X = 13, as at level 0).
  EXPECT_EQ(d.patchBoundMaxMipLevel, 0u);
  SizeOptions direct = d;
  direct.patchBound = 2;
  EXPECT_DOUBLE_EQ(direct.atMipLevel(0).patchBound, 2.0);
  EXPECT_DOUBLE_EQ(direct.atMipLevel(1).patchBound, 0.0);
  const SizingResult D2 = solveIntegerSizes(P, d.atMipLevel(2));
  EXPECT_DOUBLE_EQ(D2.patchBound, 0.0);
  EXPECT_EQ(D2.drop[0], ArcDrop::Ratio);
  SizeOptions b;
  b.setPatchBound(2);
  EXPECT_DOUBLE_EQ(b.atMipLevel(15).patchBound, 2.0);
  EXPECT_FALSE(b.atMipLevel(2).ratioSelection);
  const SizingResult B2 = solveIntegerSizes(P, b.atMipLevel(2));
  EXPECT_DOUBLE_EQ(B2.patchBound, 2.0);
  EXPECT_EQ(B2.drop[0], ArcDrop::Kept);
  EXPECT_EQ(B2.length[7], 13);
  SizeOptions e2 = direct;
  e2.setRatioSelection(2);
  EXPECT_DOUBLE_EQ(e2.atMipLevel(2).patchBound, 2.0);
  b.setPatchBound(0);
  EXPECT_DOUBLE_EQ(b.atMipLevel(0).patchBound, 0.0);
  for (double bad : {0.5, -1.0, std::nan("")}) EXPECT_THROW(b.setPatchBound(bad), InvalidInput) << bad;
}

// Qa (heights 20) and Qb (heights 5) stacked on P3's left side, which is two half-arcs A' + B'
// (targets 20 + 20, a T-node) equal to its right side (40); arc A ties Qa's right side to A', arc
// B Qb's right side to B'. Keeping both, one solve gives Qb's height X_b = 6 (5.56 relaxed), so
// B' is at 6 / 20 < 1/2 and the ratio rule drops every arc of P3's left side: A and B. The
// selection (box [t/1.25, 1.25 t]: Qb's heights <= 6.25, B' >= 16) must break B and can keep A:
// it drops B alone, and every length then meets its target exactly (objective 0).
TEST(Sizing, RatioSelectionKeepsTheArcTheRatioRuleDropsWithItsSide) {
  SizingProblem P;
  //           Qa: 0  1   2   3 | Qb: 4 5  6  7 | P3: 8  9   10  11  12
  P.target = {10, 20, 10, 20, 10, 5, 10, 5, 10, 40, 10, 20, 20};
  P.sideHalfArcs = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  SizingPatch p3 = oneArcPerSide(8);
  p3.sideCount[3] = 2;  // A' and B'
  P.patches = {oneArcPerSide(0), oneArcPerSide(4), p3};
  P.arcConstraints = {{1, 11, 1, 0, 20.0}, {5, 12, 1, 1, 20.0}};  // A, B
  ASSERT_EQ(P.validate(), "");

  const SizingResult B = solveIntegerSizes(P, ratioRuleOnly());
  EXPECT_EQ(validate(P, B), "");
  EXPECT_EQ(B.drop[0], ArcDrop::Ratio);
  EXPECT_EQ(B.drop[1], ArcDrop::Ratio);
  EXPECT_EQ(B.relaxedRatio, 2u);

  const SizingResult R = solveIntegerSizes(P, withSelection());
  EXPECT_EQ(validate(P, R), "");
  EXPECT_FALSE(R.selectionFailed);
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.drop[1], ArcDrop::Selected);
  EXPECT_EQ(R.relaxedArcs(), 1u);
  EXPECT_EQ(R.reweightRounds, 0u);
  for (uint32_t h = 0; h < P.halfArcCount(); ++h) EXPECT_EQ(R.length[h], int32_t(P.target[h])) << h;
  EXPECT_DOUBLE_EQ(R.objective, 0.0);
}

// A box with no point: side 0 is ten half-arcs of target 0.3 (each at least 1, so at least 10)
// and side 2 one of target 3 (box [1, 1.25 x 4 = 5]). The selection's LP has no solution: it
// selects nothing and says so; the solve goes on (side 2 at 10, every constraint exact).
TEST(Sizing, RatioSelectionReportsAnEmptyBox) {
  SizingProblem P;
  P.target = std::vector<double>(10, 0.3);
  for (double t : {3.0, 3.0, 3.0}) P.target.push_back(t);  // side 2, sides 1 and 3
  for (uint32_t h = 0; h < 13; ++h) P.sideHalfArcs.push_back(h);
  SizingPatch p;
  p.sideFirst[0] = 0, p.sideCount[0] = 10;
  p.sideFirst[1] = 11, p.sideCount[1] = 1;
  p.sideFirst[2] = 10, p.sideCount[2] = 1;
  p.sideFirst[3] = 12, p.sideCount[3] = 1;
  P.patches = {p};
  P.arcConstraints = {{11, 12, 1, 0, 1.0}};  // sides 1 and 3 tied (a torus strip)
  ASSERT_EQ(P.validate(), "");
  const SizingResult R = solveIntegerSizes(P, withSelection());
  EXPECT_EQ(validate(P, R), "");
  EXPECT_TRUE(R.selectionFailed);
  EXPECT_EQ(R.relaxedSelected, 0u);
  EXPECT_EQ(R.length[10], 10);
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
}

// One patch whose side 0 is two half-arcs a, b tied by an arc constraint (one merged variable X,
// coefficient 2 in the rectangle row 2X = c) and side 2 one half-arc c. Targets a = b = 5.4,
// c = 11 (weights 4/5.4^2, 4/11^2): the windowed LP's vertex is X = 5.5, c = 11 (interpolant
// 0.0713 against 0.0769 at X = 5, c = 10); the repair of its ring gives the integer optimum
// X = 5, c = 10 (X = 6, c = 12 costs 0.132), proven by the whole MILP started from it.
TEST(Sizing, HalfIntegralLpVertexIsRepairedToTheIntegerOptimum) {
  SizingProblem P;
  P.target = {5.4, 5.4, 3, 11, 3};  // a b | d | c | e
  P.sideHalfArcs = {0, 1, 2, 3, 4};
  SizingPatch p;
  p.sideFirst[0] = 0, p.sideCount[0] = 2;
  p.sideFirst[1] = 2, p.sideCount[1] = 1;
  p.sideFirst[2] = 3, p.sideCount[2] = 1;
  p.sideFirst[3] = 4, p.sideCount[3] = 1;
  P.patches = {p};
  P.arcConstraints = {{0, 1, 1, 0, 1.0}};
  ASSERT_EQ(P.validate(), "");
  const SizingResult R = solveIntegerSizes(P);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.length[0], 5);
  EXPECT_EQ(R.length[1], 5);
  EXPECT_EQ(R.length[3], 10);
  EXPECT_EQ(R.length[2], 3);
  EXPECT_EQ(R.drop[0], ArcDrop::Kept);
  EXPECT_EQ(R.windowedComponents, 1u);
  EXPECT_EQ(R.repairedComponents, 1u);
  EXPECT_GT(R.repairGap, 0.005);  // 0.0769 - 0.0713 above the LP bound
  EXPECT_LT(R.repairGap, 0.006);
  EXPECT_EQ(R.status, SolverStatus::Optimal);
  EXPECT_EQ(R.fallbackComponents, 0u);
}

// vox_bunny_9k: one component of ~4,700 merged variables in rows with coefficients 2, where CBC
// found no integer point within its 1 s limit and the fallback dropped every arc constraint on a
// side with T-nodes (99.9% of the constraint length). The LP repair keeps all but a few dozen:
// no fallback, at most 5% of the length dropped (ratio rule and parity drops included), every
// rectangle and kept arc constraint exact.
TEST(Sizing, LargeCoefficientTwoComponentKeepsItsArcConstraints) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / "vox_bunny_9k.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  TargetOptions t;
  t.texels = 1 << 20;
  const SizingProblem P = buildSizingProblem(b->layout, t);
  const SizingResult R = solveIntegerSizes(P);
  EXPECT_EQ(validate(P, R), "");
  EXPECT_EQ(R.fallbackComponents, 0u);
  EXPECT_EQ(R.relaxedFallback, 0u);
  EXPECT_GT(R.repairedComponents, 0u);
  double all = 0, dropped = 0;
  for (size_t c = 0; c < P.arcConstraints.size(); ++c) {
    all += P.arcConstraints[c].length;
    if (R.drop[c] != ArcDrop::Kept) dropped += P.arcConstraints[c].length;
  }
  EXPECT_LT(dropped, 0.05 * all);
  EXPECT_LT(R.relaxedParity, 100u);
}

// SizingCache (the atlas' seam rounds): a second solve with a few arcs forced visible reuses the
// components they do not touch and gives exactly the result and counters of a solve without it.
TEST(Sizing, CacheAcrossSeamRoundsGivesTheSameResult) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / "osd_catmark_car.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  TargetOptions t;
  t.texels = 1 << 18;
  SizingProblem P = buildSizingProblem(b->layout, t);  // 63 components
  // CBC's time limits depend on the load: far enough that every solve ends by its proof or its
  // node limit, so that two solves of one problem agree.
  SizeOptions o;
  o.secondsLimit = 60;
  SizingCache cache;
  const SizingResult first = solveIntegerSizes(P, o, &cache);
  EXPECT_EQ(first.reusedComponents, 0u);
  EXPECT_GT(cache.size(), 0u);
  ASSERT_GT(P.arcConstraints.size(), 40u);
  P.arcConstraints[0].forcedVisible = true;
  P.arcConstraints[40].forcedVisible = true;
  const SizingResult plain = solveIntegerSizes(P, o);
  const SizingResult cached = solveIntegerSizes(P, o, &cache);
  EXPECT_EQ(validate(P, cached), "");
  EXPECT_GT(cached.reusedComponents, 0u);
  EXPECT_EQ(plain.reusedComponents, 0u);
  EXPECT_EQ(cached.length, plain.length);
  EXPECT_EQ(cached.drop, plain.drop);
  EXPECT_EQ(cached.relaxedArcs(), plain.relaxedArcs());
  EXPECT_EQ(cached.relaxedSeam, plain.relaxedSeam);
  EXPECT_EQ(cached.windowedComponents, plain.windowedComponents);
  EXPECT_EQ(cached.repairedComponents, plain.repairedComponents);
  EXPECT_EQ(cached.cachedComponents, plain.cachedComponents);
  EXPECT_EQ(cached.status, plain.status);
  EXPECT_DOUBLE_EQ(cached.repairGap, plain.repairGap);
  EXPECT_DOUBLE_EQ(cached.objective, plain.objective);
  // A changed problem (every target doubled) meets none of the stored components.
  for (double& target : P.target) target *= 2;
  const SizingResult scaled = solveIntegerSizes(P, o, &cache);
  EXPECT_EQ(scaled.reusedComponents, 0u);
  EXPECT_EQ(validate(P, scaled), "");
}

TEST(Sizing, ValidateNamesABrokenRectangleConstraint) {
  const SizingProblem P = conflicting();
  SizingResult R = solveIntegerSizes(P);
  ASSERT_EQ(validate(P, R), "");
  R.length[3] += 1;
  EXPECT_NE(validate(P, R).find("rectangle constraint"), std::string::npos);
}

TEST(Sizing, ValidateNamesABrokenKeptArcConstraint) {
  const SizingProblem P = conflicting();
  SizingResult R = solveIntegerSizes(P);
  R.length[7] += 1, R.length[5] += 1;  // Q stays a rectangle, arc A no longer matches
  EXPECT_NE(validate(P, R).find("kept arc constraint 0"), std::string::npos);
}

}  // namespace
}  // namespace rectatlas::core::sizing
