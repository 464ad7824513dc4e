// Benchmark of `rectatlas verify` (issue 6, "Tests and figures"): a W x W GMCG atlas of a corpus
// mesh (default qf_bunny_5k.obj, 1024 x 1024, MIP level 2: layout §3, sizes §4, packing §5, the
// bake's cuts with copies and padding layers, bake/atlas_bake.h) verified in-process on the first
// Vulkan device (lavapipe here): every camera at every MIP level 0..l plus the whole-object view.
// Issue 6 asks for under 60 s on lavapipe on this machine. Prints the atlas, the verdict per kind,
// the seconds of every stage and camera, and the ratio of the full run to a baseline run in the
// same process that writes no PNG (the share of image output).
// Usage: bench_verify [CORPUS_DIR] [MESH=qf_bunny_5k.obj] [SIDE=1024] [MIP=2]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/cmd_verify.h"
#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace {

using namespace rectatlas;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int main(int argc, char** argv) {
  const std::string corpus = argc > 1 ? argv[1] : RA_SHARED_DIR "/corpus";
  const std::string name = argc > 2 ? argv[2] : "qf_bunny_5k.obj";
  const uint32_t side = argc > 3 ? uint32_t(std::stoul(argv[3])) : 1024;
  const uint32_t mip = argc > 4 ? uint32_t(std::stoul(argv[4])) : 2;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rectatlas_bench_verify";
  std::filesystem::create_directories(dir);

  auto t0 = Clock::now();
  const core::PolygonSoup soup = core::readMesh(corpus + "/" + name);
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh);
  core::AtlasOptions options;
  options.targets.mipLevel = mip;
  options.fill.width = options.fill.height = side;
  const core::AtlasResult atlas = core::computeAtlas(layout, options);
  bake::AtlasBakeReport bakeReport;
  const bake::BakeAtlas bakeAtlas = bake::bakeAtlasOf(layout, atlas, &bakeReport);
  core::ObjWriteOptions obj;
  obj.precision = 0;  // shortest round trip: verify reads the exact float UVs back
  core::writeObj(bake::atlasSoup(bakeAtlas), (dir / "mesh.obj").string(), obj);
  bake::writeAtlasJson(bake::describeAtlas(bakeAtlas), "mesh.obj", (dir / "atlas.json").string());
  const double atlasSeconds = since(t0);
  std::printf("%s: atlas %u x %u, MIP level %u, %zu patches, %u x1 cuts, %u visible cuts, %u copies; "
              "layout + atlas + cuts %.2f s\n",
              name.c_str(), bakeAtlas.width, bakeAtlas.height, bakeAtlas.mipLevel, bakeAtlas.patches.size(),
              bakeReport.x1Cuts, bakeReport.visibleCuts, bakeReport.copies, atlasSeconds);

  cli::VerifyOptions v;
  v.mesh = (dir / "mesh.obj").string();
  v.atlas = (dir / "atlas.json").string();
  v.verbose = false;

  v.outDir = (dir / "baseline").string();
  v.writeImages = false;
  t0 = Clock::now();
  const int baselineExit = cli::runVerify(v);
  const double baselineSeconds = since(t0);

  v.outDir = (dir / "full").string();
  v.writeImages = true;
  t0 = Clock::now();
  const int exitCode = cli::runVerify(v);
  const double fullSeconds = since(t0);

  std::ifstream in(dir / "full" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  std::printf("verify: exit %d, passed %s, %zu seam edges, device %s\n", exitCode,
              report["passed"].get<bool>() ? "true" : "false", report["seam_edges"].get<size_t>(),
              report.value("device", "?").c_str());
  if (!report["first_failure"].get<std::string>().empty())
    std::printf("  first failure: %s\n", report["first_failure"].get<std::string>().c_str());
  for (const char* kind : {"x1", "x2", "visible", "t_node", "whole"}) {
    const nlohmann::json& k = report["kinds"][kind];
    std::printf("  %-8s cameras %zu frames %zu (band in %zu) band p99 %.5f max %.5f, interior p99 %.5f max %.5f, "
                "jump p99 %.5f vs interior difference p99 %.5f, texture space max %s codes (corners %s), %s, %.2f s\n",
                kind, k["cameras"].get<size_t>(), k["frames"].get<size_t>(), k["frames_with_band"].get<size_t>(),
                k["band_p99"].get<double>(), k["band_max"].get<double>(), k["interior_p99"].get<double>(),
                k["interior_max"].get<double>(), k["jump_p99"].get<double>(),
                k["interior_difference_p99"].get<double>(),
                k.contains("texture_space_max") ? std::to_string(k["texture_space_max"].get<double>()).c_str() : "-",
                k.contains("texture_space_corner_max") ? std::to_string(k["texture_space_corner_max"].get<double>()).c_str()
                                                       : "-",
                k["gated"].get<bool>() ? (k["passed"].get<bool>() ? "passed" : "FAILED") : "reported",
                k["seconds"].get<double>());
  }
  for (const nlohmann::json& c : report["cameras"])
    std::printf("  camera %-12s %-8s %2zu frames %.3f s\n", c["name"].get<std::string>().c_str(),
                c["kind"].get<std::string>().c_str(), c["frames"].size(), c["seconds"].get<double>());
  const nlohmann::json& s = report["seconds"];
  std::printf("stages: bake %.2f s, texture space %.2f s, render %.2f s, total %.2f s\n", s["bake"].get<double>(),
              s["texture_space"].get<double>(), s["render"].get<double>(), s["total"].get<double>());
  std::printf("verify %.2f s (issue 6: < 60 s) = %.2fx the baseline without PNG output (%.2f s, exit %d)\n",
              fullSeconds, fullSeconds / baselineSeconds, baselineSeconds, baselineExit);
  return 0;
}
