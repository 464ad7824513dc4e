// Paper §3.1: the original Motorcycle Graph (Eppstein et al. 2008) on a pure-quad mesh, the
// `--layout mcg` mode and the baseline the generalized graph is measured against.
//
// Spawning. An interior vertex is irregular when its valence is not 4, a boundary vertex when its
// valence is not 3 (§3.1, open meshes). Eppstein's reduced spawning is used: around an irregular
// vertex at least one motorcycle on every two consecutive edges, i.e. ceil(v/2) of v (valence
// 3 -> 2, 5 and 6 -> 3). Among the rotations of that pattern the one is chosen whose omitted edges
// are best covered from the far end of their straight line (an irregular vertex that already
// spawns towards us scores best); ties go to the first rotation from halfedge(v). Deterministic.
//
// Boundary. §3.1 spawns motorcycles on boundary edges that run along the whole boundary, and stops
// every other motorcycle at the first boundary vertex it reaches. Those boundary motorcycles only
// ever visit boundary vertices, where interior motorcycles stop anyway, so they change nothing but
// the fact that the boundary is traced: here the mesh boundary is simply part of the graph
// (patches.h), both boundary edges of an irregular boundary vertex count as covered for the
// reduced spawning, and only its interior edges spawn.
//
// Components without any irregular vertex (a torus, a tube with straight ends) would give no
// graph at all; each gets one artificial singularity (METHOD-NOTES, "Spawning inside a region"):
// its first interior vertex spawns all four motorcycles (a tube of one ring: its first boundary
// vertex spawns its one interior edge).
//
// Tracing. All motorcycles advance one edge per step, in motorcycle order. A motorcycle reaching a
// vertex some motorcycle already visited stops there: head-on when a motorcycle stands at that
// vertex about to drive back along the same edge (it stops too, its edge being taken), lateral
// otherwise (a T-node). A motorcycle reaching a boundary vertex stops there.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"

namespace rectatlas::core::layout {

struct MotorcycleGraphOptions {
  bool reducedSpawning = true;          // Eppstein's variation (§3.1); false: v motorcycles at valence v
  bool artificialSingularities = true;  // one per component that has no irregular vertex
};

struct MotorcycleGraphReport {
  uint32_t singularities = 0;            // irregular vertices (interior + boundary)
  uint32_t irregularInterior = 0;        // interior, valence != 4
  uint32_t irregularBoundary = 0;        // boundary, valence != 3
  uint32_t artificialSingularities = 0;  // components with no irregular vertex
  uint32_t motorcycles = 0;              // spawned
  uint32_t omittedMotorcycles = 0;       // left out by the reduced spawning
  uint32_t headOnCollisions = 0;         // events: two motorcycles stop
  uint32_t lateralCollisions = 0;        // one motorcycle stops on a trail: a T-node
  uint32_t boundaryStops = 0;            // stopped on reaching the mesh boundary
  uint32_t irregularStops = 0;           // reached an unvisited irregular vertex (cannot happen)
  uint32_t tracedEdges = 0;
  uint32_t steps = 0;                    // interleaved advancement rounds
};

struct MotorcycleGraph {
  std::vector<uint32_t> edgeMotorcycle;  // per edge: the motorcycle that traced it, or kInvalidIndex
  std::vector<uint32_t> spawnHalfedge;   // per motorcycle: its first halfedge
  std::vector<uint8_t> vertexOmitted;    // per vertex: 1 when reduced spawning left a motorcycle out
  MotorcycleGraphReport report;
};

// Eppstein's reduced spawning (§3.1): of the n edges around a singular vertex spawn every second
// one, (n + 1) / 2 in all, starting at the rotation returned here. score[i] rates leaving edge i
// out (2: its line is spawned from the far end, 1: unknown, 0: omitted there too); the rotation
// whose omitted edges score highest wins, the first one on ties. Shared by both layout modes.
uint32_t bestSpawnRotation(const std::vector<uint8_t>& score);

// Traces the motorcycle graph of a pure-quad mesh. fullSpawn (optional, one byte per vertex)
// switches reduced spawning off at the marked vertices (the respawn fallback of layout.h).
// Cost O(V + E) time and memory.
// \throw InvalidInput when a face is not a quad.
MotorcycleGraph traceMotorcycleGraph(const HalfedgeMesh& mesh,
                                     const MotorcycleGraphOptions& options = {},
                                     const std::vector<uint8_t>* fullSpawn = nullptr);

}  // namespace rectatlas::core::layout
