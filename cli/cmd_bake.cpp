// `rectatlas bake LOW [--high HIGH] [--atlas atlas.json | --uv-image WxH | --face-atlas N]
// [--texels N | --texels-per-unit X] [--mip-level l] [--layout gmcg|mcg] --maps ao,normal
// --samples N -o DIR` (issue 5): bakes ambient occlusion and high-to-low normals into a texture
// atlas with Embree (bake/). The atlas, by the options:
//   none: computed from LOW like `rectatlas atlas` does (T-layout §3, sizing §4, parametrization
//     and packing §5) and converted by bakeAtlasOf (bake/atlas_bake.h: invisible x1 cuts with
//     their texel copies, MIP level l padding);
//   --atlas atlas.json: a description written by an earlier bake (bake/atlas_json.h) and its OBJ;
//   --uv-image WxH (deprecated spelling --atlas WxH): LOW's own UVs (or --atlas-obj's), OBJ
//   convention, as one patch covering the image;
//   --face-atlas N: a trivial atlas of one N x N patch per face.
// Writes DIR/mesh.obj (the atlas triangles with vt in OBJ convention, v = 0 at the bottom row, and
// vn), DIR/atlas.json, DIR/atlas.png (patch rectangles coloured as `rectatlas atlas --png` draws
// them), DIR/ao.png, DIR/normal.png, DIR/analytic.png (--maps analytic: verify's reference
// signal) and DIR/report.json (texels, rays, rays_per_second, seconds, misses, samples, per-map
// figures, the atlas and its cuts; with a computed atlas also the atlas stage's figures and
// "layout"). --transfer-from OLD.obj resamples OLD's base-colour texture (its MTL's map_Kd, or
// --transfer-texture) into the atlas: DIR/basecolor.png, map_Kd of DIR/mesh.mtl, and report key
// "transfer" {old_occupancy, new_occupancy, misses, seconds, ...} (paper §6.1, Fig. 21). Options
// are checked before anything is read or written. --texel-samples cpu|device picks where the texel
// sample points come from (bake/texel_samples.h on the CPU, the default as the faster on lavapipe,
// or the Vulkan texel G-buffer, render/device_texel_samples.h); report key "texel_samples"
// {path, requested, seconds, fallback} (issue 6 item 6). --dilation cpu|device likewise picks where
// the dilation of every map runs (bake/bake_image.h dilateTexels, or the compute shader of
// render/device_dilation.h: the same texels; cpu the default, the faster on lavapipe,
// tests/bench/bench_dilation); report key "dilation" {path, requested, seconds (all dilations of
// the bake), calls, setup_seconds (device context and pipeline), fallback}.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cmd_bake.h"
#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/cmd_verify.h"
#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/atlas_image.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/normal_map.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/bake/texture_transfer.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/device_dilation.h"
#include "rectatlas/render/device_texel_samples.h"

namespace rectatlas::cli {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bake::TriangleMesh trianglesOf(const core::PolygonSoup& soup) {
  bake::TriangleMesh mesh;
  for (const core::Vec3d& p : soup.positions) mesh.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  for (uint32_t f = 0; f < soup.faceCount(); ++f)
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k)
      mesh.triangles.push_back({soup.faceCorners(f)[0], soup.faceCorners(f)[k], soup.faceCorners(f)[k + 1]});
  return mesh;
}

// "WxH" with decimal W and H: the size of an atlas of LOW's own UVs.
bool isAtlasSize(const std::string& text) {
  const size_t x = text.find('x');
  return x != std::string::npos && x > 0 && x + 1 < text.size() &&
         text.find_first_not_of("0123456789") == x &&
         text.find_first_not_of("0123456789", x + 1) == std::string::npos;
}

// What the atlas stage reported (computed atlas only).
struct ComputedAtlas {
  bake::BakeAtlas atlas;
  bake::AtlasBakeReport cuts;
  nlohmann::json layoutReport, atlasReport;
  std::string problem;  // the invalid layout or atlas, "" when valid
};

ComputedAtlas computeBakeAtlas(const core::PolygonSoup& low, const BakeOptions& o) {
  ComputedAtlas c;
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(low);
  core::LayoutOptions layoutOptions;
  layoutOptions.mode = o.layout == "mcg" ? core::LayoutMode::Mcg : core::LayoutMode::Gmcg;
  const core::LayoutResult layout = core::computeLayout(mesh, layoutOptions);
  c.layoutReport = core::layoutReportJson(layout);
  if (!c.layoutReport["valid"].get<bool>()) {
    c.problem = "layout of " + o.low + " is invalid: " + c.layoutReport["problem"].get<std::string>();
    return c;
  }
  core::AtlasOptions options;
  if (o.texels > 0) options.targets.texels = o.texels;
  options.targets.texelsPerUnit = o.texelsPerUnit;
  options.targets.mipLevel = o.mipLevel;
  if (o.ratioSelection >= 0) options.sizes.setRatioSelection(o.ratioSelection);
  const core::AtlasResult atlas = core::computeAtlas(layout, options);
  c.atlasReport = core::atlasReportJson(atlas);
  if (const std::string problem = atlas.validate(); !problem.empty()) {
    c.problem = "atlas of " + o.low + " is invalid: " + problem;
    return c;
  }
  c.atlas = bake::bakeAtlasOf(layout, atlas, &c.cuts);
  return c;
}

// The texel sample points by the path asked for; "device" without a usable Vulkan device falls
// back to the CPU and says why in *fallback.
bake::TexelSamples texelSamplesOf(const bake::BakeAtlas& atlas, const std::string& path, std::string* used,
                                  std::string* fallback) {
  if (path == "device") {
    render::Context ctx;
    std::string message;
    const render::Status status = render::createContext(ctx, {}, &message);
    if (status == render::Status::Ok) {
      render::TexelRasterizer rasterizer = render::createTexelRasterizer(ctx);
      render::DeviceSamplesStats stats;
      bake::TexelSamples samples = render::deviceTexelSamples(ctx, rasterizer, atlas, &stats);
      render::destroyTexelRasterizer(ctx, rasterizer);
      render::destroyContext(ctx);
      if (stats.boundaryTexels) {
        *used = "device";
        return samples;
      }
      *fallback = "the Vulkan device lacks fillModeNonSolid (boundary texels)";
    } else {
      *fallback = std::string(render::statusName(status)) + ": " + message;
    }
    std::fprintf(stderr, "rectatlas: bake: --texel-samples device: %s; using the CPU\n", fallback->c_str());
  }
  *used = "cpu";
  return bake::computeTexelSamples(atlas);
}

// The dilation of every finishTexels of the bake, on the path asked for, timed; "device" without a
// usable Vulkan device falls back to the CPU and says why in fallback. Lives as long as the bake.
class BakeDilation {
 public:
  explicit BakeDilation(const std::string& requested) {
    if (requested == "device") {
      const auto t0 = std::chrono::steady_clock::now();
      std::string message;
      const render::Status status = render::createContext(ctx_, {}, &message);
      if (status == render::Status::Ok) {
        dilator_ = render::createTexelDilator(ctx_);
        path = "device";
      } else {
        fallback = std::string(render::statusName(status)) + ": " + message;
        std::fprintf(stderr, "rectatlas: bake: --dilation device: %s; using the CPU\n", fallback.c_str());
      }
      setupSeconds = secondsSince(t0);
    }
    scope_ = std::make_unique<bake::ScopedDilator>([this](const bake::DilationInput& input, bake::Image& image) {
      const auto t0 = std::chrono::steady_clock::now();
      if (path == "device") render::dilateOnDevice(ctx_, dilator_, input, image);
      else bake::dilateTexels(input, image);
      seconds += secondsSince(t0);
      ++calls;
    });
  }
  ~BakeDilation() {
    scope_.reset();
    if (ctx_.device != VK_NULL_HANDLE) render::destroyTexelDilator(ctx_, dilator_);
    render::destroyContext(ctx_);
  }
  BakeDilation(const BakeDilation&) = delete;
  BakeDilation& operator=(const BakeDilation&) = delete;

  std::string path = "cpu", fallback;
  double seconds = 0, setupSeconds = 0;
  uint32_t calls = 0;

 private:
  render::Context ctx_;
  render::TexelDilator dilator_;
  std::unique_ptr<bake::ScopedDilator> scope_;
};

bake::ProgressFn terminalProgress(const char* what) {
  if (!isatty(fileno(stderr))) return {};
  return [what](double fraction) {
    std::fprintf(stderr, "\rbake %s %3d%%%s", what, int(fraction * 100 + 0.5), fraction >= 1 ? "\n" : "");
    std::fflush(stderr);
  };
}

}  // namespace

int runBake(const BakeOptions& o) {
  using namespace bake;
  namespace fs = std::filesystem;
  // Conflicting or missing options first, before any work.
  bool wantAo = false, wantNormal = false, wantAnalytic = false;
  for (const std::string& m : o.maps) {
    if (m == "ao") wantAo = true;
    else if (m == "normal") wantNormal = true;
    else if (m == "analytic") wantAnalytic = true;  // verify's reference signal (cmd_verify.h)
    else if (m == "basecolor") continue;            // the transfer; needs --transfer-from
    else throw core::InvalidInput("bake: unknown map '" + m + "' (ao, normal, analytic, basecolor)");
  }
  const bool wantTransfer = !o.transferFrom.empty();
  if (!wantTransfer && std::find(o.maps.begin(), o.maps.end(), "basecolor") != o.maps.end())
    throw core::InvalidInput("bake: --maps basecolor is the texture transfer; give --transfer-from OLD.obj");
  if (!wantTransfer && !o.transferTexture.empty())
    throw core::InvalidInput("bake: --transfer-texture needs --transfer-from OLD.obj");
  if (o.bits != 8 && o.bits != 16) throw core::InvalidInput("bake: --bits must be 8 or 16");
  if (o.normalSpace != "tangent" && o.normalSpace != "object")
    throw core::InvalidInput("bake: --normal-space must be tangent or object");
  if (o.texelSamples != "cpu" && o.texelSamples != "device")
    throw core::InvalidInput("bake: --texel-samples must be cpu or device");
  if (o.dilation != "cpu" && o.dilation != "device")
    throw core::InvalidInput("bake: --dilation must be cpu or device");
  if (o.layout != "gmcg" && o.layout != "mcg") throw core::InvalidInput("bake: --layout must be gmcg or mcg");
  if (o.outDir.empty()) throw core::InvalidInput("bake: give the output directory (-o DIR)");
  const bool sizeMode = isAtlasSize(o.atlas);
  const bool jsonMode = !o.atlas.empty() && !sizeMode;
  const bool computed = o.atlas.empty() && o.faceAtlas == 0;
  if (o.faceAtlas != 0 && (!o.atlas.empty() || !o.atlasObj.empty()))
    throw core::InvalidInput("bake: --face-atlas makes its own atlas; it excludes --atlas and --atlas-obj");
  if (!o.atlasObj.empty() && !sizeMode)
    throw core::InvalidInput("bake: --atlas-obj gives UVs to bake into; it needs the image size --uv-image WxH");
  if (!computed && (o.texels > 0 || o.texelsPerUnit > 0 || o.mipLevel != 0 || o.layout != "gmcg" ||
                    o.ratioSelection >= 0))
    throw core::InvalidInput("bake: --texels, --texels-per-unit, --mip-level, --layout and --ratio-selection "
                             "size the atlas bake computes; they exclude --atlas and --face-atlas");
  if (o.ratioSelection > 0 && o.ratioSelection < 1)
    throw core::InvalidInput("bake: --ratio-selection must be 0 (off) or at least 1");
  if (o.texels > 0 && o.texelsPerUnit > 0)
    throw core::InvalidInput("bake: --texels and --texels-per-unit exclude each other");
  if (o.mipLevel > 15) throw core::InvalidInput("bake: --mip-level must be at most 15");
  uint32_t width = 0, height = 0;
  if (sizeMode) {
    char x = 0;
    std::istringstream in(o.atlas);
    if (!(in >> width >> x >> height) || x != 'x' || width == 0 || height == 0 || width > 32768 ||
        height > 32768 || !in.eof())
      throw core::InvalidInput("bake: --uv-image WxH needs 1 <= W, H <= 32768, got '" + o.atlas + "'");
  }
  if (jsonMode && !fs::is_regular_file(o.atlas))
    throw core::InvalidInput("bake: --atlas '" + o.atlas +
                             "' is neither an image size WxH nor an atlas.json file (no such file)");

  const auto t0 = std::chrono::steady_clock::now();
  const core::PolygonSoup low = core::readMesh(o.low);
  // OLD is read before anything is written, so its bad input leaves no directory behind.
  TexturedMesh old;
  if (wantTransfer) old = readTexturedObj(o.transferFrom, o.transferTexture);
  BakeAtlas atlas;
  ComputedAtlas computedAtlas;
  const char* source = "computed";
  if (o.faceAtlas != 0) {
    source = "face";
    atlas = facePatchAtlas(low, o.faceAtlas);
  } else if (sizeMode) {
    source = "uvs";
    const core::PolygonSoup withUvs = o.atlasObj.empty() ? low : core::readMesh(o.atlasObj);
    if (withUvs.vertexCount() != low.vertexCount() || withUvs.faceCount() != low.faceCount())
      throw core::InvalidInput(o.atlasObj + ": the atlas mesh must be LOW with UVs (same vertices and faces)");
    atlas = atlasFromSoup(withUvs, {width, height, {}, {}});
  } else if (jsonMode) {
    source = "json";
    atlas = loadAtlas(o.atlas);
  } else {
    computedAtlas = computeBakeAtlas(low, o);
    if (!computedAtlas.problem.empty()) {
      std::fprintf(stderr, "rectatlas: bake: %s\n", computedAtlas.problem.c_str());
      return kExitCheckFailed;
    }
    atlas = std::move(computedAtlas.atlas);
  }
  if (const std::string problem = atlas.validate(); !problem.empty())
    throw core::InvalidInput("bake: the atlas is not usable: " + problem);
  const auto tSamples = std::chrono::steady_clock::now();
  std::string samplesPath, samplesFallback;
  const TexelSamples samples = texelSamplesOf(atlas, o.texelSamples, &samplesPath, &samplesFallback);
  const double samplesSeconds = secondsSince(tSamples);
  const double prepareSeconds = secondsSince(t0);

  fs::create_directories(o.outDir);
  const fs::path dir(o.outDir);
  const PixelFormat format = o.exr ? PixelFormat::kFloat32 : (o.bits == 16 ? PixelFormat::kUint16 : PixelFormat::kUint8);
  const std::string ext = o.exr ? ".exr" : ".png";

  std::unique_ptr<RayScene> highScene;
  if (!o.high.empty()) highScene = std::make_unique<RayScene>(trianglesOf(core::readMesh(o.high)));
  std::unique_ptr<RayScene> lowScene;
  if (!highScene || (wantAo && o.high.empty()))
    lowScene = std::make_unique<RayScene>(TriangleMesh{atlas.positions, atlas.triangles, {}});
  const RayScene& occluders = highScene ? *highScene : *lowScene;

  nlohmann::json report;
  report["low"] = o.low;
  if (computed) {
    report.update(computedAtlas.atlasReport);  // flipped, R10, R90, solver, ... and "atlas"
    report["layout"] = computedAtlas.layoutReport;
  }
  nlohmann::json& atlasInfo = report["atlas"];
  if (!atlasInfo.is_object()) atlasInfo = nlohmann::json::object();
  atlasInfo["source"] = source;
  atlasInfo["width"] = atlas.width;
  atlasInfo["height"] = atlas.height;
  atlasInfo["mip_level"] = atlas.mipLevel;
  atlasInfo["patches"] = atlas.patches.size();
  atlasInfo["triangles"] = atlas.triangleCount();
  atlasInfo["covered_texels"] = samples.covered;
  uint64_t copies = 0, midpoints = 0;
  uint32_t kinds[3] = {0, 0, 0};
  for (const Cut& cut : atlas.cuts) {
    ++kinds[size_t(cut.kind)];
    copies += cut.copies.size();
    midpoints += cut.midpoints.size();
  }
  report["cuts"] = {{"x1", kinds[size_t(CutKind::kInvisibleX1)]},
                    {"x2", kinds[size_t(CutKind::kInvisibleX2)]},
                    {"visible", kinds[size_t(CutKind::kVisible)]},
                    {"copies", copies},
                    {"midpoints", midpoints}};
  if (computed) {
    report["cuts"]["snapped_vertices"] = computedAtlas.cuts.snappedVertices;
    report["cuts"]["unpaired_arcs"] = computedAtlas.cuts.unpairedArcs;
    report["cuts"]["length_mismatches"] = computedAtlas.cuts.lengthMismatches;
    report["cuts"]["extended_ends"] = computedAtlas.cuts.extendedEnds;
    report["cuts"]["valence3_nodes"] = computedAtlas.cuts.valence3Nodes;
    report["cuts"]["node_relations"] = computedAtlas.cuts.nodeRelations;
    report["cuts"]["node_relations_skipped"] = computedAtlas.cuts.nodeRelationsSkipped;
  }
  report["texel_samples"] = {{"path", samplesPath},
                             {"requested", o.texelSamples},
                             {"seconds", samplesSeconds},
                             {"pads", samples.pads.size()},
                             {"pad_feet_missed", samples.padFeetMissed},
                             {"fallback", samplesFallback.empty() ? nlohmann::json(nullptr) : nlohmann::json(samplesFallback)}};
  report["samples"] = o.samples;
  BakeDilation dilation(o.dilation);
  BakeStats total;
  if (wantAo) {
    AoOptions ao;
    ao.samples = o.samples;
    ao.maxDistance = o.aoDistance;
    ao.seed = o.seed;
    BakeStats stats;
    const Image image = bakeAmbientOcclusion(atlas, samples, occluders, ao, &stats, terminalProgress("ao"));
    writeImage(image, (dir / ("ao" + ext)).string(), format, &samples);
    report["ao"] = {{"texels", stats.texels}, {"rays", stats.rays}, {"seconds", stats.seconds},
                    {"rays_per_second", stats.raysPerSecond()}};
    total.texels = std::max(total.texels, stats.texels);
    total.rays += stats.rays;
    total.seconds += stats.seconds;
  }
  if (wantNormal) {
    NormalMapOptions nm;
    nm.cageDistance = o.cage;
    nm.space = o.normalSpace == "object" ? NormalSpace::kObject : NormalSpace::kTangent;
    BakeStats stats;
    const Image image = bakeNormalMap(atlas, samples, highScene ? *highScene : *lowScene, nm, &stats,
                                      terminalProgress("normal"));
    writeImage(image, (dir / ("normal" + ext)).string(), format, &samples);
    report["normal"] = {{"texels", stats.texels}, {"rays", stats.rays}, {"misses", stats.misses},
                        {"seconds", stats.seconds}, {"rays_per_second", stats.raysPerSecond()},
                        {"space", o.normalSpace}};
    total.texels = std::max(total.texels, stats.texels);
    total.rays += stats.rays;
    total.misses += stats.misses;
    total.seconds += stats.seconds;
  }
  if (wantAnalytic) {
    const glm::vec3 wave = analyticWave(atlas);
    writeImage(bakeAnalytic(atlas, samples, wave), (dir / ("analytic" + ext)).string(), format, &samples);
    report["analytic"] = {{"wave", {wave.x, wave.y, wave.z}}};
  }
  if (wantTransfer) {
    const auto t1 = std::chrono::steady_clock::now();
    const TransferResult r = transferTexture(atlas, samples, old, {}, terminalProgress("basecolor"));
    writeImage(r.image, (dir / ("basecolor" + ext)).string(), format, &samples);
    report["transfer"] = {{"from", o.transferFrom},
                          {"old_texture", old.texturePath},
                          {"old_width", old.texture.width},
                          {"old_height", old.texture.height},
                          {"old_occupancy", r.oldOccupancy},
                          {"new_occupancy", r.newOccupancy},
                          {"texels", r.stats.texels},
                          {"rays", r.stats.rays},
                          {"misses", r.stats.misses},
                          {"seconds", secondsSince(t1)},
                          {"seconds_rays", r.stats.seconds}};
    total.texels = std::max(total.texels, r.stats.texels);
    total.rays += r.stats.rays;
    total.seconds += r.stats.seconds;
  }
  report["dilation"] = {{"path", dilation.path},
                         {"requested", o.dilation},
                         {"seconds", dilation.seconds},
                         {"calls", dilation.calls},
                         {"setup_seconds", dilation.setupSeconds},
                         {"fallback", dilation.fallback.empty() ? nlohmann::json(nullptr) : nlohmann::json(dilation.fallback)}};
  core::ObjWriteOptions objOptions;
  objOptions.mtlName = "mesh.mtl";
  if (wantTransfer && !o.exr) objOptions.diffuseMap = "basecolor.png";
  objOptions.precision = 0;  // shortest round-trip text: --atlas DIR/atlas.json rebuilds the same UVs
  if (wantAo && !o.exr) objOptions.occlusionMap = "ao.png";
  core::writeObj(atlasSoup(atlas), (dir / "mesh.obj").string(), objOptions);
  writeAtlasJson(describeAtlas(atlas), "mesh.obj", (dir / "atlas.json").string());
  writeImage(patchImage(atlas), (dir / "atlas.png").string(), PixelFormat::kUint8);

  report["texels"] = total.texels;
  report["rays"] = total.rays;
  report["rays_per_second"] = total.raysPerSecond();
  report["seconds"] = total.seconds;
  report["misses"] = total.misses;
  report["seconds_prepare"] = prepareSeconds;
  writeJson(report, (dir / "report.json").string());
  if (o.verbose)
    std::fprintf(stderr, "atlas %u x %u (%s, %zu patches), prepare %.3f s, bake %.3f s, %llu rays, %.3g rays/s\n",
                 atlas.width, atlas.height, source, atlas.patches.size(), prepareSeconds, total.seconds,
                 static_cast<unsigned long long>(total.rays), total.raysPerSecond());
  return kExitOk;
}

Command addBakeCommand(CLI::App& app) {
  auto options = std::make_shared<BakeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bake",
      "Bake ambient occlusion and high-to-low normals into a texture atlas with Embree.\n"
      "Without an atlas option the atlas is computed from LOW (T-layout, integer sizes,\n"
      "parametrization, packing; invisible cuts get their texel copies). --atlas atlas.json\n"
      "bakes into an atlas an earlier bake described, --uv-image WxH into LOW's own UVs (the\n"
      "whole image one patch; --atlas WxH is its deprecated spelling), --face-atlas N into one\n"
      "square patch per face. Writes DIR/mesh.obj,\n"
      "DIR/atlas.json, DIR/atlas.png, DIR/ao.png, DIR/normal.png and DIR/report.json;\n"
      "--transfer-from OLD.obj also DIR/basecolor.png, OLD's texture resampled into the atlas.");
  cmd->add_option("low", options->low, "the low mesh (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("--high", options->high, "high mesh: normal-map source and AO occluders (default: LOW)");
  cmd->add_option("--atlas-obj", options->atlasObj, "LOW with the UVs to bake into (default: LOW's own)");
  // --uv-image WxH names what --atlas WxH meant (LOW's own UVs in an image of that size), which
  // `rectatlas atlas --atlas WxH` (fill an atlas of that size) does not: --atlas WxH stays as a
  // deprecated alias, with a warning.
  CLI::Option* atlasOption =
      cmd->add_option("--atlas", options->atlas,
                      "atlas.json of an earlier bake (default: compute the atlas); WxH is the "
                      "deprecated spelling of --uv-image WxH")
          ->each([](const std::string& value) {
            if (isAtlasSize(value))
              std::fprintf(stderr,
                           "rectatlas: bake: --atlas WxH is deprecated (it is not `rectatlas atlas "
                           "--atlas WxH`, which fills an atlas of that size): use --uv-image %s\n",
                           value.c_str());
          });
  cmd->add_option_function<std::string>(
         "--uv-image",
         [options](const std::string& value) {
           if (!isAtlasSize(value))
             throw CLI::ValidationError("--uv-image", "expects an image size WxH, got '" + value + "'");
           options->atlas = value;
         },
         "WxH: bake into LOW's own UVs (or --atlas-obj's) in a W x H image, the whole image one "
         "patch")
      ->excludes(atlasOption);
  cmd->add_option("--face-atlas", options->faceAtlas, "one N x N texel patch per face instead of UVs");
  cmd->add_option("--texels", options->texels, "computed atlas: texel budget N_T at MIP level 0 (default 2^20)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--texels-per-unit", options->texelsPerUnit,
                  "computed atlas: texels per unit of 3D length at MIP level 0 (instead of --texels)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mip-level", options->mipLevel, "computed atlas: sizes solved at MIP level l, scaled by 2^l")
      ->check(CLI::Range(0u, 15u));
  cmd->add_option("--layout", options->layout, "computed atlas: layout mode gmcg (default) or mcg")
      ->check(CLI::IsMember({"gmcg", "mcg"}));
  cmd->add_option("--ratio-selection", options->ratioSelection,
                  "computed atlas: the section 4.4 ratio selection bound R, 0 turns it off (default: 2 "
                  "at MIP level 0, off above; as `rectatlas atlas --ratio-selection`)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--maps", options->maps, "maps to bake: ao, normal, analytic (basecolor: see --transfer-from)")
      ->delimiter(',');
  cmd->add_option("--samples", options->samples, "AO rays per texel (default 64)");
  cmd->add_option("--ao-distance", options->aoDistance, "AO ray length, world units (default 0.25 x diagonal)");
  cmd->add_option("--cage", options->cage, "normal rays reach this far each way (default 0.02 x diagonal)");
  cmd->add_option("--normal-space", options->normalSpace, "tangent (default) or object");
  cmd->add_option("--bits", options->bits, "PNG bits per channel: 8 (default) or 16");
  cmd->add_flag("--exr", options->exr, "write 32-bit float EXR instead of PNG");
  cmd->add_option("--seed", options->seed, "seed of the AO directions (default 0)");
  cmd->add_option("--transfer-from", options->transferFrom,
                  "OLD.obj (vt + mtllib with map_Kd): resample its base-colour texture into DIR/basecolor.png");
  cmd->add_option("--transfer-texture", options->transferTexture, "the old texture instead of OLD's map_Kd");
  cmd->add_option("--texel-samples", options->texelSamples,
                  "texel sample points: cpu (default, faster on lavapipe) or device (Vulkan texel G-buffer)")
      ->check(CLI::IsMember({"cpu", "device"}));
  cmd->add_option("--dilation", options->dilation,
                  "where the dilation runs: cpu (default, faster on lavapipe) or device (Vulkan compute)")
      ->check(CLI::IsMember({"cpu", "device"}));
  cmd->add_option("-o,--output", options->outDir, "output directory")->required();
  cmd->add_flag("-v,--verbose", options->verbose, "print timings to stderr");
  return {cmd, [options] { return runBake(*options); }};
}

}  // namespace rectatlas::cli
