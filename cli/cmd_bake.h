// `rectatlas bake` as a function (issue 5), so other commands (the lead's `bake-all`) can run it
// in-process: the options of the command line and the function that runs it. See cmd_bake.cpp for
// what it writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rectatlas::cli {

struct BakeOptions {
  std::string low;                // LOW: the mesh to bake into
  std::string high;               // normal-map source and AO occluders; empty: LOW's atlas mesh
  // The atlas. "" (default): computed from LOW (T-layout §3, sizing, parametrization and packing
  // §4-5) with the options below; "WxH": LOW's own UVs (or atlasObj's) as one patch covering a
  // W x H image; anything else: an atlas.json (bake/atlas_json.h) and the OBJ it names.
  std::string atlas;
  std::string atlasObj;           // with --atlas WxH: LOW with the UVs to bake into
  uint32_t faceAtlas = 0;         // > 0: one N x N texel patch per face instead
  // Computed atlas only (as `rectatlas atlas` takes them).
  double texels = 0;              // N_T (budget); 0: the atlas stage's default
  double texelsPerUnit = 0;       // 0: use texels
  uint32_t mipLevel = 0;
  std::string layout = "gmcg";    // gmcg or mcg
  double ratioSelection = -1;     // §4.4 selection bound (SizeOptions::setRatioSelection); < 0: default
  // The bake.
  std::vector<std::string> maps{"ao", "normal"};
  uint32_t samples = 64;
  float aoDistance = 0;           // world units, 0: default fraction of the diagonal
  float cage = 0;                 // world units, 0: default fraction of the diagonal
  std::string normalSpace = "tangent";
  uint32_t bits = 8;
  bool exr = false;
  uint64_t seed = 0;
  // Texture transfer (bake/texture_transfer.h): OLD's base colour into DIR/basecolor.png.
  std::string transferFrom;       // OLD.obj with vt and a mtllib whose map_Kd is the texture
  std::string transferTexture;    // the old texture instead of OLD's map_Kd
  // Where the texel sample points come from (issue 6 item 6): "cpu", bake/'s point location
  // (computeTexelSamples, the default: faster on lavapipe, tests/bench/bench_texel_samples), or
  // "device", the texel G-buffer rasterized by Vulkan (render/device_texel_samples.h); without a
  // Vulkan device "device" falls back to "cpu", counted in the report.
  std::string texelSamples = "cpu";
  // Where finishTexels' dilation runs (issue 6 item 6): "cpu", bake/bake_image.h dilateTexels, or
  // "device", the compute shader of render/device_dilation.h (the same texels); without a Vulkan
  // device "device" falls back to "cpu", counted in the report.
  std::string dilation = "cpu";
  std::string outDir;
  bool verbose = false;
};

// Runs the bake; returns the exit code (0, or 2 when the computed layout or atlas is invalid).
// \throw core::InvalidInput for bad options or input (before anything is written), core::IoError,
// core::SolverError.
int runBake(const BakeOptions& options);

}  // namespace rectatlas::cli
