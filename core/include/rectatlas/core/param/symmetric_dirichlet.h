// Paper §5, "Parametrization": lowering the distortion of a patch map that starts flip-free.
// The paper uses Scaffold Map [Jiang et al. 2017] initialised from a harmonic map; with the
// boundary fixed (the paper's "local approximation": both coordinates of boundary vertices fixed)
// no scaffold is needed, and this is its inner solver: SLIM [Rabinovich et al. 2017] on the
// symmetric Dirichlet energy
//   E = sum_t A_t (|J_t|_F^2 + |J_t^-1|_F^2),   E / sum_t A_t >= 4 (4 = isometric),
// J_t the Jacobian from triangle t's 3D frame to the patch's texel coordinates. The 3D frame is
// scaled once per patch so that its 3D area equals the patch's texel area (the boundary fixes the
// texel area, so this is the only isometry the map can approach; MIPS is scale-free anyway).
//
// Each iteration: local step (per triangle SVD J = U S V^T, rotation R = U V^T, SLIM weights
// w_i = sqrt((s_i + 1)(s_i^2 + 1) / s_i^3) for the symmetric Dirichlet energy), global step (a
// sparse SPD solve of the weighted least squares over the free vertices' u and v, Eigen
// SimplicialLLT), then a line search along the step that never lets a triangle flip: the step
// is capped at 0.9 of the smallest positive root of any triangle's signed area (Smith & Schaefer
// 2015, "Bijective parameterization with free boundaries"), then halved until the energy goes
// down. Every triangle stays strictly positive, including those too degenerate in 3D to count in
// the energy (3D area under 1e-12 of the patch's largest: unwelded input), so a flip-free start
// stays flip-free.
//
// A start that is not strictly flip-free (some signed UV area <= 0) has infinite energy: the map
// is left as it is and the call reports `skipped` (the caller counts it).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rectatlas/core/vec.h"

namespace rectatlas::core::param {

struct DistortionOptions {
  uint32_t maxIterations = 40;
  // Stop when an iteration whose step the flip barrier did not cap lowers the energy by less
  // than this fraction of it (a capped step's small drop is a triangle near its flip holding the
  // patch back, not convergence).
  double relativeTolerance = 1e-4;
  // Texels per unit of 3D length for the 3D frame; 0: the start's texel area over its 3D area
  // (a fixed boundary fixes the area). A free boundary takes the atlas' texel scale.
  double texelsPerUnit = 0;
};

struct DistortionResult {
  bool skipped = false;    // the start had a triangle with signed UV area <= 0
  bool converged = false;  // stopped by the tolerance (not by maxIterations or a failed solve)
  uint32_t iterations = 0;
  double initialEnergy = 0, finalEnergy = 0;  // E / sum A (4 = isometric); 0 when skipped
};

// Triangles tris[firstTri .. firstTri + triCount) index local vertices firstVertex ..
// firstVertex + vertexCount of uv; pos[i] is the 3D position of local vertex firstVertex + i;
// bit 0 of fixed[i] keeps its u, bit 1 its v (3: the vertex does not move; 1 or 2: it slides on a
// vertical or horizontal line). Moves the rest of uv in place.
// Cost: per iteration one SVD per triangle and one sparse Cholesky of 2 x (free vertices).
DistortionResult minimizeSymmetricDirichlet(const std::vector<std::array<uint32_t, 3>>& tris,
                                            uint32_t firstTri, uint32_t triCount,
                                            uint32_t firstVertex, uint32_t vertexCount,
                                            const std::vector<Vec3d>& pos,
                                            const std::vector<uint8_t>& fixed,
                                            std::vector<Vec2d>& uv,
                                            const DistortionOptions& options = {});

}  // namespace rectatlas::core::param
