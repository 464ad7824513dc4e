// `rectatlas layout IN [--report R.json] [-o layout.json] [-v] [--layout gmcg|mcg] [--tmax X]
// [--merge-cap summed|shrunk] [--max-patch-side X]`:
// the T-layout of a mesh (paper §3) with its report. Exit code 2 when the layout fails validate().
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.h"
#include "cli/json_file.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::cli {

namespace {

struct LayoutCommandOptions {
  std::string input;
  std::string report;  // empty: print the report to stdout
  std::string output;
  std::string mode = "gmcg";
  double tmax = 20;  // T_max in multiples of the average input face area (§3.6)
  std::string mergeCap = "summed";  // FencedRegionOptions::mergeShrunkCap off (summed) or on
  double maxPatchSide = core::LayoutOptions{}.maxPatchSide;  // track removal's size cap, 0: off
  bool verbose = false;
};


int runLayout(const LayoutCommandOptions& o) {
  using namespace core;
  using Clock = std::chrono::steady_clock;
  LayoutOptions options;
  options.mode = o.mode == "mcg" ? LayoutMode::Mcg : LayoutMode::Gmcg;  // CLI11 checked the value
  options.fencedRegions.tmax = o.tmax;
  options.fencedRegions.mergeShrunkCap = o.mergeCap == "shrunk";
  options.maxPatchSide = o.maxPatchSide;

  auto t0 = Clock::now();
  const PolygonSoup soup = readMesh(o.input);
  const HalfedgeMesh mesh = HalfedgeMesh::build(soup);
  const double readSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (o.verbose)
    std::fprintf(stderr, "read %s: %u faces, %u vertices (%.3f s)\n", o.input.c_str(),
                 mesh.faceCount(), mesh.vertexCount(), readSeconds);

  const LayoutResult result = computeLayout(mesh, options);
  nlohmann::json report = layoutReportJson(result);
  report["file"] = o.input;
  report["file_faces"] = soup.faceCount();
  report["seconds"]["read"] = readSeconds;
  if (o.verbose) {
    const auto& s = result.seconds;
    std::fprintf(stderr,
                 "refinement %.3f s (%s, %u layout faces), mcg %.3f s (%u patches), fenced regions "
                 "%.3f s, motorcycles %.3f s (%u), patches %.3f s (%u), total %.3f s\n",
                 s.refinement, result.layoutMesh.refined() ? "refined" : "as is",
                 result.layoutMesh.mesh().faceCount(), s.mcg, result.mcgPatches, s.regions,
                 s.motorcycles, result.graph.report.motorcycles, s.patches, result.patchCount(),
                 s.total);
  }
  emitReport(report, o.report);
  if (!o.output.empty()) writeJson(layoutJson(result), o.output);
  if (!report["valid"].get<bool>()) {
    std::fprintf(stderr, "rectatlas: layout of %s is invalid: %s\n", o.input.c_str(),
                 report["problem"].get<std::string>().c_str());
    return kExitCheckFailed;
  }
  return kExitOk;
}

}  // namespace

Command addLayoutCommand(CLI::App& app) {
  auto options = std::make_shared<LayoutCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "layout",
      "T-layout of a mesh (paper section 3): patches that are topological rectangles, their\n"
      "corners, sides and arcs. --layout gmcg (default) is the generalized motorcycle graph with\n"
      "fenced regions; --layout mcg the original motorcycle graph (Eppstein et al. 2008), both\n"
      "after one virtual Catmull-Clark step where the mesh is not conforming pure-quad.\n"
      "Exit code 2 when the layout fails its validation.");
  cmd->add_option("input", options->input, "mesh file (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("--report", options->report,
                  "write the JSON report here (default: print it to stdout)");
  cmd->add_option("-o,--output", options->output,
                  "write the layout (patches, corners, sides, arcs) as JSON here");
  cmd->add_option("--layout", options->mode, "layout mode: gmcg (default) or mcg")
      ->check(CLI::IsMember({"gmcg", "mcg"}));
  cmd->add_option("--tmax", options->tmax,
                  "T_max, the largest fenced region, in multiples of the average face area "
                  "(default 20)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--merge-cap", options->mergeCap,
                  "T_max test of a merge of two fenced regions: summed (default, paper section 3.6: "
                  "the two grown areas) or shrunk (the union shrunk back first)")
      ->check(CLI::IsMember({"summed", "shrunk"}));
  cmd->add_option("--max-patch-side", options->maxPatchSide,
                  "track removal lengthens no patch past this times the square root of the mesh's "
                  "area (default 0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-v,--verbose", options->verbose, "print stage timings to stderr");
  return {cmd, [options] { return runLayout(*options); }};
}

}  // namespace rectatlas::cli
