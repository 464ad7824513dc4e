// Benchmark of the dilation (issue 6, item 6): bake/'s CPU layered dilation (bake/bake_image.h
// dilateTexels, finishTexels' step 3) against the device's (render/device_dilation.h: one compute
// dispatch per layer, lavapipe here), in the same process on the same inputs: seconds of each
// (best of 3), the ratio device / CPU, which is faster, and whether the texels are bit-identical.
// The device's one-time setup (instance, device, pipeline) is printed apart, and its per-call cost
// without any layer (buffers, upload, read-back). Input: the covered
// texels of the atlas hold their surface position (x, y, z, x + y + z), 4 channels, or x alone.
// Atlases: the GMCG atlas `rectatlas bake` computes (default budget 2^20 texels, about 1024^2) of
// qf_bunny_5k and t2q_bunny_hr_33k.
// Usage: bench_dilation [CORPUS_DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/device_dilation.h"

#include "bench_device.h"
#include "bench_timing.h"

namespace {

using namespace rectatlas;
using bench::bestOf3;
using bench::Clock;
using bench::secondsSince;

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path corpus = argc > 1 ? argv[1] : std::filesystem::path(RA_SHARED_DIR) / "corpus";
  const auto s0 = Clock::now();
  render::Context ctx;
  if (!bench::openDevice(ctx)) return 1;
  render::TexelDilator dilator = render::createTexelDilator(ctx);
  const double setup = secondsSince(s0);
  std::printf("device %s; setup (instance, device, dilation pipeline) %.3f s\n", ctx.properties.deviceName, setup);
  std::printf("%-24s %11s %3s %8s %9s %9s %9s %8s %8s  %s\n", "atlas", "texels", "ch", "empty", "layers",
              "cpu s", "device s", "ratio", "+setup", "faster (per call / with setup), texels");
  for (const char* file : {"qf_bunny_5k.obj", "t2q_bunny_hr_33k.obj"}) {
    const std::filesystem::path path = corpus / file;
    if (!std::filesystem::exists(path)) {
      std::printf("%s: missing, skipped\n", path.c_str());
      continue;
    }
    const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(core::readMesh(path.string()));
    const core::LayoutResult layout = core::computeLayout(mesh, {});
    const core::AtlasResult result = core::computeAtlas(layout, {});
    if (const std::string problem = result.validate(); !problem.empty()) {
      std::printf("%s: GMCG atlas invalid (%s), skipped\n", file, problem.c_str());
      continue;
    }
    const bake::BakeAtlas atlas = bake::bakeAtlasOf(layout, result);
    const bake::TexelSamples s = bake::computeTexelSamples(atlas);
    const bake::DilationInput input = bake::dilationInput(atlas, s);
    const size_t empty = std::count(input.filled.begin(), input.filled.end(), uint8_t(0));
    for (const uint32_t channels : {4u, 1u}) {
      bake::Image image(atlas.width, atlas.height, channels);
      for (uint32_t t = 0; t < atlas.texelCount(); ++t) {
        if (!input.filled[t]) continue;
        const glm::vec3 p = s.position[t];
        const float v[4] = {p.x, p.y, p.z, p.x + p.y + p.z};
        for (uint32_t c = 0; c < channels; ++c) image.texel(t)[c] = v[c];
      }
      bake::Image cpu, dev;
      bake::DilationLayers layers;
      const double cpuSeconds = bestOf3([&] {
        cpu = image;
        layers = bake::dilateTexels(input, cpu);
      });
      render::DeviceDilationStats stats;
      const double devSeconds = bestOf3([&] {
        dev = image;
        render::dilateOnDevice(ctx, dilator, input, dev, &stats);
      });
      // The device's cost without any layer: buffers, upload, read-back (maxLayers 0).
      const double fixedSeconds = bestOf3([&] {
        bake::Image copy = image;
        render::dilateOnDevice(ctx, dilator, input, copy, nullptr, 0);
      });
      size_t differing = 0;
      for (size_t k = 0; k < cpu.pixels.size(); ++k)
        differing += std::memcmp(&cpu.pixels[k], &dev.pixels[k], sizeof(float)) != 0;
      const double ratio = devSeconds / cpuSeconds, ratioSetup = (devSeconds + setup) / cpuSeconds;
      char layerText[32];
      std::snprintf(layerText, sizeof(layerText), "%u+%u", layers.withinPatch, layers.anywhere);
      std::printf("%-24s %5ux%-5u %3u %8zu %9s %9.4f %9.4f %7.2fx %7.2fx  %s / %s, %s (%u dispatches, %u "
                  "submissions, %.4f s of buffers and copies)\n",
                  file, atlas.width, atlas.height, channels, empty, layerText, cpuSeconds, devSeconds, ratio,
                  ratioSetup, ratio < 1 ? "device" : "cpu", ratioSetup < 1 ? "device" : "cpu",
                  differing == 0 ? "bit-identical" : (std::to_string(differing) + " values differ").c_str(),
                  stats.dispatches, stats.submissions, fixedSeconds);
    }
  }
  render::destroyTexelDilator(ctx, dilator);
  render::destroyContext(ctx);
  return 0;
}
