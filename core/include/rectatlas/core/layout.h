// The layout stage (paper §3): a quad-dominant mesh -> a T-layout of topologically rectangular
// patches. result = computeLayout(mesh, LayoutOptions{}) chains
//   refinement (§3.5, layout/refinement.h) -> motorcycles (§3.1, layout/motorcycle_graph.h)
//   -> patches and subdivision reversal (§3.9-3.10, layout/patches.h).
//
// Modes. Only the original motorcycle graph exists so far (LayoutMode::Mcg). The generalized one
// (fenced regions, §3.3-3.8) is the second part of issue 3; its enumerator is added together with
// its implementation (and becomes the default), so that no option value can name something that
// does not exist.
//
// Fallback. Reduced spawning (§3.1) may leave a line of edges untraced at both of its ends; when
// such lines close up (the four vertical edges of a cube, omitted at all eight corners) a patch is
// an annulus instead of a rectangle. Then every vertex with an omitted motorcycle on the offending
// patch's loops spawns all of its motorcycles and the graph is traced again, counted as a
// "respawn" fallback, at most maxRespawnRounds times, then with full spawning everywhere.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/layout/motorcycle_graph.h"
#include "rectatlas/core/layout/patches.h"
#include "rectatlas/core/layout/refinement.h"

namespace rectatlas::core {

enum class LayoutMode : uint8_t {
  Mcg,  // the original motorcycle graph of Eppstein et al. 2008, after refinement (§3.1)
};

struct LayoutOptions {
  LayoutMode mode = LayoutMode::Mcg;         // the only mode until fenced regions exist
  layout::RefinementOptions refinement;      // §3.5
  layout::MotorcycleGraphOptions motorcycles;  // §3.1
  uint32_t maxRespawnRounds = 4;             // respawn fallback rounds before full spawning
};

// Fallbacks taken, each counted (STYLE.md: never silent).
struct LayoutFallbacks {
  uint32_t respawnRounds = 0;  // graph retraced with omitted motorcycles restored locally
  uint32_t fullSpawning = 0;   // 1 when the last resort, full spawning everywhere, was used
};

// Wall-clock seconds per stage.
struct LayoutTimings {
  double refinement = 0, motorcycles = 0, patches = 0, total = 0;
};

// Lifetime: refers to the input mesh (LayoutMesh::input), which must outlive it.
struct LayoutResult {
  LayoutMode mode = LayoutMode::Mcg;
  layout::LayoutMesh layoutMesh;
  layout::MotorcycleGraph graph;
  layout::PatchLayout patches;
  LayoutFallbacks fallbacks;
  LayoutTimings seconds;

  uint32_t patchCount() const { return static_cast<uint32_t>(patches.patches.size()); }
  // The first broken layout invariant (layout/patches.h validate()), or "".
  std::string validate() const { return layout::validate(patches, layoutMesh); }
};

// \pre mesh.validateConnectivity() is empty. Cost O(V + E + F) per tracing round.
LayoutResult computeLayout(const HalfedgeMesh& mesh, const LayoutOptions& options = {});

// The report of `rectatlas layout --report`: valid, faces, patches, mcg_patches, singularities,
// motorcycles, cc_edges_kept, fallbacks (only those taken), seconds per stage, and details.
nlohmann::json layoutReportJson(const LayoutResult& result);

// The layout of `rectatlas layout -o`: patches with their original faces (file face indices),
// corners, sides as arcs, and the arcs as vertex chains (file vertex indices; a refined vertex
// that is not an original one is written {"edge": [a, b]} or {"face": f}).
nlohmann::json layoutJson(const LayoutResult& result);

}  // namespace rectatlas::core
