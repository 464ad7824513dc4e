// `rectatlas bake LOW [--high HIGH] (--atlas WxH | --face-atlas N) --maps ao,normal -o DIR`:
// bakes ambient occlusion and high-to-low normals into an atlas (bake/, issue 5). Until the atlas
// stage lands, the atlas is the UVs of an OBJ (LOW itself or --atlas-obj, OBJ convention) taken as
// one patch covering the image, or a trivial atlas of one square patch per face (--face-atlas).
// Writes DIR/ao.png, DIR/normal.png, DIR/mesh.obj (the triangulated mesh with the UVs that were
// baked into, OBJ convention: v = 0 at the image's bottom row) and DIR/report.json.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/cmd_verify.h"
#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/normal_map.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::cli {

namespace {

struct BakeOptions {
  std::string low;
  std::string high;
  std::string atlasObj;
  std::string atlasSize;          // "WxH"
  uint32_t faceAtlas = 0;         // texels per side of each face's patch; 0: off
  std::vector<std::string> maps{"ao", "normal"};
  uint32_t samples = 64;
  float aoDistance = 0;           // world units, 0: default fraction of the diagonal
  float cage = 0;                 // world units, 0: default fraction of the diagonal
  std::string normalSpace = "tangent";
  uint32_t bits = 8;
  bool exr = false;
  uint64_t seed = 0;
  std::string outDir;
  bool verbose = false;
};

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

// The baked mesh: one triangle per atlas triangle, vt and vn per corner.
core::PolygonSoup bakedMesh(const bake::BakeAtlas& atlas) {
  core::PolygonSoup soup;
  soup.source = "mesh.obj";
  for (const glm::vec3& p : atlas.positions) soup.positions.push_back({p.x, p.y, p.z});
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    soup.addFace({atlas.triangles[t][0], atlas.triangles[t][1], atlas.triangles[t][2]});
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
      const glm::vec3 n = atlas.cornerNormals[3 * t + k];
      soup.cornerTexcoords.push_back(uint32_t(soup.texcoords.size()));
      soup.texcoords.push_back({(double(uv.x) + 0.5) / atlas.width, 1.0 - (double(uv.y) + 0.5) / atlas.height});
      soup.cornerNormals.push_back(uint32_t(soup.normals.size()));
      soup.normals.push_back({n.x, n.y, n.z});
    }
  }
  return soup;
}

bake::ProgressFn terminalProgress(const char* what) {
  if (!isatty(fileno(stderr))) return {};
  return [what](double fraction) {
    std::fprintf(stderr, "\rbake %s %3d%%%s", what, int(fraction * 100 + 0.5), fraction >= 1 ? "\n" : "");
    std::fflush(stderr);
  };
}

int runBake(const BakeOptions& o) {
  using namespace bake;
  // Conflicting or missing options first, before any work.
  bool wantAo = false, wantNormal = false, wantAnalytic = false;
  for (const std::string& m : o.maps) {
    if (m == "ao") wantAo = true;
    else if (m == "normal") wantNormal = true;
    else if (m == "analytic") wantAnalytic = true;  // verify's reference signal (cmd_verify.h)
    else throw core::InvalidInput("bake: unknown map '" + m + "' (ao, normal, analytic)");
  }
  if (o.faceAtlas == 0 && o.atlasSize.empty())
    throw core::InvalidInput("bake: give the atlas size (--atlas WxH) of the UVs, or --face-atlas N");
  if (o.faceAtlas != 0 && (!o.atlasSize.empty() || !o.atlasObj.empty()))
    throw core::InvalidInput("bake: --face-atlas makes its own atlas; it excludes --atlas and --atlas-obj");
  if (o.bits != 8 && o.bits != 16) throw core::InvalidInput("bake: --bits must be 8 or 16");
  if (o.normalSpace != "tangent" && o.normalSpace != "object")
    throw core::InvalidInput("bake: --normal-space must be tangent or object");
  uint32_t width = 0, height = 0;
  if (!o.atlasSize.empty()) {
    char x = 0;
    std::istringstream in(o.atlasSize);
    if (!(in >> width >> x >> height) || x != 'x' || width == 0 || height == 0 || width > 32768 ||
        height > 32768 || !in.eof())
      throw core::InvalidInput("bake: --atlas must be WxH with 1 <= W, H <= 32768, got '" + o.atlasSize + "'");
  }

  const auto t0 = std::chrono::steady_clock::now();
  const core::PolygonSoup low = core::readMesh(o.low);
  BakeAtlas atlas;
  if (o.faceAtlas != 0) {
    atlas = facePatchAtlas(low, o.faceAtlas);
  } else {
    const core::PolygonSoup withUvs = o.atlasObj.empty() ? low : core::readMesh(o.atlasObj);
    if (withUvs.vertexCount() != low.vertexCount() || withUvs.faceCount() != low.faceCount())
      throw core::InvalidInput(o.atlasObj + ": the atlas mesh must be LOW with UVs (same vertices and faces)");
    atlas = atlasFromSoup(withUvs, {width, height, {}, {}});
  }
  if (const std::string problem = atlas.validate(); !problem.empty())
    throw core::InvalidInput("bake: the atlas is not usable: " + problem);
  const TexelSamples samples = computeTexelSamples(atlas);
  const double prepareSeconds = secondsSince(t0);

  std::filesystem::create_directories(o.outDir);
  const std::filesystem::path dir(o.outDir);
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
  report["atlas"] = {{"width", atlas.width}, {"height", atlas.height}, {"patches", atlas.patches.size()},
                     {"triangles", atlas.triangleCount()}, {"covered_texels", samples.covered}};
  report["samples"] = o.samples;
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
  core::ObjWriteOptions objOptions;
  objOptions.mtlName = "mesh.mtl";
  if (wantAo && !o.exr) objOptions.occlusionMap = "ao.png";
  core::writeObj(bakedMesh(atlas), (dir / "mesh.obj").string(), objOptions);

  report["texels"] = total.texels;
  report["rays"] = total.rays;
  report["rays_per_second"] = total.raysPerSecond();
  report["seconds"] = total.seconds;
  report["misses"] = total.misses;
  report["seconds_prepare"] = prepareSeconds;
  std::ofstream out(dir / "report.json");
  out << report.dump(1) << "\n";
  if (!out) throw core::IoError((dir / "report.json").string() + ": cannot write the report");
  if (o.verbose)
    std::fprintf(stderr, "prepare %.3f s, bake %.3f s, %llu rays, %.3g rays/s\n", prepareSeconds,
                 total.seconds, static_cast<unsigned long long>(total.rays), total.raysPerSecond());
  return kExitOk;
}

}  // namespace

Command addBakeCommand(CLI::App& app) {
  auto options = std::make_shared<BakeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bake",
      "Bake ambient occlusion and high-to-low normals into a texture atlas with Embree.\n"
      "Until the atlas stage lands the atlas is an OBJ's own UVs (--atlas WxH, the whole image\n"
      "one patch) or one square patch per face (--face-atlas N). Writes DIR/ao.png,\n"
      "DIR/normal.png, DIR/mesh.obj and DIR/report.json.");
  cmd->add_option("low", options->low, "the low mesh (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("--high", options->high, "high mesh: normal-map source and AO occluders (default: LOW)");
  cmd->add_option("--atlas-obj", options->atlasObj, "LOW with the UVs to bake into (default: LOW's own)");
  cmd->add_option("--atlas", options->atlasSize, "atlas size in texels, WxH");
  cmd->add_option("--face-atlas", options->faceAtlas, "one N x N texel patch per face instead of UVs");
  cmd->add_option("--maps", options->maps, "maps to bake: ao, normal, analytic")->delimiter(',');
  cmd->add_option("--samples", options->samples, "AO rays per texel (default 64)");
  cmd->add_option("--ao-distance", options->aoDistance, "AO ray length, world units (default 0.25 x diagonal)");
  cmd->add_option("--cage", options->cage, "normal rays reach this far each way (default 0.02 x diagonal)");
  cmd->add_option("--normal-space", options->normalSpace, "tangent (default) or object");
  cmd->add_option("--bits", options->bits, "PNG bits per channel: 8 (default) or 16");
  cmd->add_flag("--exr", options->exr, "write 32-bit float EXR instead of PNG");
  cmd->add_option("--seed", options->seed, "seed of the AO directions (default 0)");
  cmd->add_option("-o,--output", options->outDir, "output directory")->required();
  cmd->add_flag("-v,--verbose", options->verbose, "print timings to stderr");
  return {cmd, [options] { return runBake(*options); }};
}

}  // namespace rectatlas::cli
