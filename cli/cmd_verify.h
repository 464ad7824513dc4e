// `rectatlas verify` in-process (issue 6, DESIGN.md "Verification of seam invisibility"): the
// options and the run, so that other commands (bake-all) can verify without a second process,
// and the analytic signal as `bake --maps analytic` bakes it (the same wave as verify's).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::cli {

struct VerifyOptions {
  std::string mesh;             // OBJ with UVs (OBJ convention, v = 0 at the bottom row)
  std::string atlas;            // atlas.json; empty: the whole image is one atlas
  std::string maps;             // folder of baked PNG maps to check in texture space too; empty: none
  std::string outDir;
  std::string size = "512x512"; // atlas size without --atlas
  uint32_t mipLevel = 0;        // l without --atlas
  uint32_t viewport = 256;      // square camera viewport, pixels
  uint32_t camerasPerKind = 2;
  std::vector<uint32_t> pixelsPerTexel{32, 256, 1024};
  float texelsPerPeriod = 24.0f;  // analytic signal: period in texels of the median texel size
  std::string device;
  bool validation = false;
  bool verbose = false;
  bool writeImages = true;      // render, reference and heat-map PNG per camera and level
};

// Exit codes of commands.h: 0 every invisible cut passes, 2 one fails, 1 bad input or no device.
// Bad input throws (core::InvalidInput, core::IoError) as every command does; main maps it to 1.
int runVerify(const VerifyOptions& options);

// The wave vector of the analytic signal for an atlas (radians per object-space unit): one period
// every `texelsPerPeriod` texels of the median triangle's texel size (sqrt(3D area / UV area)),
// along (1, 0.8, 0.6). 24 texels keep the bilinear error of the lookup near one 8-bit code (so the
// interior error is a sharp reference) while a texel shifted across a cut changes the value by
// about 30 codes and a x2 midpoint baked on its own misses the average by about one code.
glm::vec3 analyticWave(const bake::BakeAtlas& atlas, float texelsPerPeriod = 24.0f);
// render::analyticSignal's R, G, B baked at every texel (bake::bakeSurfaceFunction).
bake::Image bakeAnalytic(const bake::BakeAtlas& atlas, const bake::TexelSamples& samples, glm::vec3 wave);

}  // namespace rectatlas::cli
