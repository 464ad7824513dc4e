// `rectatlas stats IN [--json]`: topology statistics of a mesh file.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/mesh_stats.h"
#include "rectatlas/core/tjunctions.h"

namespace rectatlas::cli {

namespace {

struct StatsOptions {
  std::string input;
  bool json = false;
  bool verbose = false;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int runStats(const StatsOptions& o) {
  using namespace core;
  auto t0 = std::chrono::steady_clock::now();
  const PolygonSoup soup = readMesh(o.input);
  const double readSeconds = secondsSince(t0);

  t0 = std::chrono::steady_clock::now();
  const MeshStats stats = computeMeshStats(soup);
  const double statsSeconds = secondsSince(t0);

  t0 = std::chrono::steady_clock::now();
  MeshBuildReport build;
  const HalfedgeMesh mesh = HalfedgeMesh::build(soup, &build);
  const std::string problem = mesh.validateConnectivity();
  const uint32_t meshTJunctions = countTJunctionVertices(findTJunctions(mesh));
  const double buildSeconds = secondsSince(t0);

  nlohmann::json j = toJson(stats);
  j["file"] = o.input;
  j["halfedge_mesh"] = toJson(build);
  j["halfedge_mesh"]["vertices"] = mesh.vertexCount();
  j["halfedge_mesh"]["faces"] = mesh.faceCount();
  j["halfedge_mesh"]["edges"] = mesh.edgeCount();
  j["halfedge_mesh"]["tjunctions"] = meshTJunctions;
  j["halfedge_mesh"]["valid"] = problem.empty();
  j["seconds"] = {{"read", readSeconds}, {"stats", statsSeconds}, {"halfedge", buildSeconds}};
  if (!problem.empty()) j["halfedge_mesh"]["problem"] = problem;

  if (o.json) {
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    std::printf("%s\n", o.input.c_str());
    std::printf("  vertices %u (in file %u, unreferenced %u), faces %u, edges %u\n",
                stats.vertices, stats.verticesInFile, stats.unreferencedVertices, stats.faces,
                stats.edges);
    std::printf("  quads %u, triangles %u, n-gons %u (largest %u sides)\n", stats.quads,
                stats.triangles, stats.ngons, stats.maxFaceDegree);
    std::printf("  irregular vertices: %u interior (valence != 4), %u boundary (valence != 3)\n",
                stats.irregularInterior, stats.irregularBoundary);
    std::printf("  boundary: %u edges in %u loops; T-junctions %u\n", stats.boundaryEdges,
                stats.boundaryLoops, stats.tjunctions);
    std::printf("  non-manifold: %u edges, %u vertices; %u inconsistently oriented edges\n",
                stats.nonmanifoldEdges, stats.nonmanifoldVertices, stats.inconsistentEdges);
    std::printf("  components %u, Euler characteristic %lld\n", stats.components,
                static_cast<long long>(stats.euler));
    std::printf("  degenerate faces %u, duplicate faces %u, zero-area faces %u\n",
                stats.degenerateFaces, stats.duplicateFaces, stats.zeroAreaFaces);
    std::printf("  halfedge mesh: %u vertices (%u split), %u faces (%u dropped), %s\n",
                mesh.vertexCount(), build.splitVertices, mesh.faceCount(), build.droppedFaces,
                problem.empty() ? "valid" : problem.c_str());
  }
  if (o.verbose)
    std::fprintf(stderr, "read %.3f s, stats %.3f s, halfedge mesh %.3f s\n", readSeconds,
                 statsSeconds, buildSeconds);
  return problem.empty() ? kExitOk : kExitCheckFailed;
}

}  // namespace

Command addStatsCommand(CLI::App& app) {
  auto options = std::make_shared<StatsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "stats",
      "Topology statistics of a mesh: counts of faces by degree, irregular vertices, boundary\n"
      "loops, non-manifold edges and vertices, T-junctions, components, Euler characteristic,\n"
      "degenerate and duplicate faces, and what building the halfedge mesh had to split.\n"
      "Definitions follow ../shared/tools/meshstats.py.");
  cmd->add_option("input", options->input, "mesh file (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_flag("--json", options->json, "print one JSON object instead of text");
  cmd->add_flag("-v,--verbose", options->verbose, "print timings to stderr");
  return {cmd, [options] { return runStats(*options); }};
}

}  // namespace rectatlas::cli
