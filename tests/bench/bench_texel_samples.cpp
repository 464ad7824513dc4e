// Benchmark of the texel sample points (issue 6, item 6): bake/'s CPU inverse map
// (computeTexelSamples: point location in each patch's UV triangles) against the device path
// (render/device_texel_samples.h: the texel G-buffer rasterized by Vulkan, lavapipe here), in the
// same process on the same atlases, with the ratio device / CPU and which is faster, both per call
// (device context and pipelines already made) and with the device's one-time setup (instance,
// device, pipelines: what one `rectatlas bake` pays). Also the CPU finishTexels (copies, midpoints,
// dilation); the dilation on the device against the CPU is tests/bench/bench_dilation. Best of 3.
// Atlases: the GMCG atlas `rectatlas bake` computes (default budget 2^20 texels) of qf_bunny_5k and
// t2q_bunny_hr_33k, and the face atlas (`--face-atlas 4`) of vox_armadillo_225k (3.6M texels).
// Usage: bench_texel_samples [CORPUS_DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/device_texel_samples.h"

#include "bench_device.h"
#include "bench_timing.h"

namespace {

using namespace rectatlas;
using bench::bestOf3;
using bench::Clock;
using bench::secondsSince;

bake::BakeAtlas gmcgAtlas(const core::PolygonSoup& soup) {
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh, {});
  const core::AtlasResult atlas = core::computeAtlas(layout, {});
  return bake::bakeAtlasOf(layout, atlas);
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path corpus = argc > 1 ? argv[1] : std::filesystem::path(RA_SHARED_DIR) / "corpus";
  const auto s0 = Clock::now();
  render::Context ctx;
  if (!bench::openDevice(ctx)) return 1;
  render::TexelRasterizer rasterizer = render::createTexelRasterizer(ctx);
  const double setup = secondsSince(s0);
  std::printf("device %s; setup (instance, device, G-buffer pipelines) %.3f s\n", ctx.properties.deviceName, setup);
  std::printf("%-34s %11s %9s %9s %9s %8s %8s %8s  %s\n", "atlas", "texels", "cpu s", "device s", "raster s",
              "ratio", "+setup", "dilate s", "faster (per call / with setup)");

  struct Case {
    const char* file;
    bool gmcg;
  };
  for (const Case c : {Case{"qf_bunny_5k.obj", true}, Case{"t2q_bunny_hr_33k.obj", true},
                       Case{"vox_armadillo_225k.ply", false}}) {
    const std::filesystem::path path = corpus / c.file;
    if (!std::filesystem::exists(path)) {
      std::printf("%s: missing, skipped\n", path.c_str());
      continue;
    }
    const core::PolygonSoup soup = core::readMesh(path.string());
    const bake::BakeAtlas atlas = c.gmcg ? gmcgAtlas(soup) : bake::facePatchAtlas(soup, 4);
    bake::TexelSamples cpu, dev;
    const double cpuSeconds = bestOf3([&] { cpu = bake::computeTexelSamples(atlas); });
    render::DeviceSamplesStats stats, best;
    best.seconds = 1e30;
    for (int r = 0; r < 3; ++r) {
      dev = render::deviceTexelSamples(ctx, rasterizer, atlas, &stats);
      if (stats.seconds < best.seconds) best = stats;
    }
    bake::Image image(atlas.width, atlas.height, 4);
    for (uint32_t texel : cpu.bakeList)
      for (int k = 0; k < 3; ++k) image.texel(texel)[k] = cpu.position[texel][k];
    const double dilate = bestOf3([&] {
      bake::Image copy = image;
      bake::finishTexels(atlas, cpu, copy);
    });
    const double ratio = best.seconds / cpuSeconds, ratioSetup = (best.seconds + setup) / cpuSeconds;
    const std::string name = std::string(c.file) + (c.gmcg ? " GMCG" : " face 4");
    std::printf("%-34s %5ux%-5u %9.4f %9.4f %9.4f %7.1fx %7.1fx %8.4f  %s / %s (covered cpu %u, device %u)\n",
                name.c_str(), atlas.width, atlas.height, cpuSeconds, best.seconds, best.rasterSeconds, ratio,
                ratioSetup, dilate, ratio < 1 ? "device" : "cpu", ratioSetup < 1 ? "device" : "cpu", cpu.covered,
                dev.covered);
  }
  render::destroyTexelRasterizer(ctx, rasterizer);
  render::destroyContext(ctx);
  return 0;
}
