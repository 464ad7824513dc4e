// `rectatlas export DIR [-o OUT.glb | OUT.gltf]`: the glTF 2.0 asset of a bake (issue 7).
// DIR is what `rectatlas bake` wrote: mesh.obj (the triangulated mesh with the baked UVs),
// report.json (the atlas size), ao.png / normal.png / basecolor.png when baked. The mesh is
// rebuilt as the bake saw it and written with the bake's tangent frames (bake/export_mesh.h).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.h"
#include "rectatlas/bake/export_mesh.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/gltf_export.h"
#include "rectatlas/core/io.h"

namespace rectatlas::cli {

namespace {

struct ExportOptions {
  std::string bakeDir;
  std::string output;  // default DIR/model.glb
};

int runExport(const ExportOptions& o) {
  namespace fs = std::filesystem;
  const fs::path dir(o.bakeDir);
  const fs::path reportFile = dir / "report.json";
  const fs::path meshFile = dir / "mesh.obj";
  for (const fs::path& f : {reportFile, meshFile})
    if (!fs::is_regular_file(f))
      throw core::IoError(f.string() + ": missing (export reads the folder `rectatlas bake -o` wrote)");
  nlohmann::json report;
  try {
    std::ifstream in(reportFile);
    report = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw core::IoError(reportFile.string() + ": not a bake report: " + e.what());
  }
  const nlohmann::json atlasInfo = report.value("atlas", nlohmann::json::object());
  const uint32_t width = atlasInfo.value("width", 0u), height = atlasInfo.value("height", 0u);
  if (width == 0 || height == 0)
    throw core::InvalidInput(reportFile.string() + ": no atlas width and height");

  const bake::BakeAtlas atlas = bake::atlasFromSoup(core::readMesh(meshFile.string()), {width, height, {}, {}});
  if (const std::string problem = atlas.validate(); !problem.empty())
    throw core::InvalidInput(meshFile.string() + ": not a baked mesh: " + problem);
  const core::ExportMesh mesh = bake::exportMeshOf(atlas);

  core::ExportTextures textures;
  auto present = [&](const char* name) {
    return fs::is_regular_file(dir / name) ? (dir / name).string() : std::string();
  };
  textures.occlusion = present("ao.png");
  textures.baseColor = present("basecolor.png");
  const std::string normalSpace = report.contains("normal") ? report["normal"].value("space", "tangent") : "";
  // An object-space map is no glTF normalTexture (that is tangent space by definition).
  if (normalSpace == "tangent") textures.normal = present("normal.png");

  const std::string output = o.output.empty() ? (dir / "model.glb").string() : o.output;
  core::writeGltf(mesh, textures, output);
  nlohmann::json summary = {{"output", output},
                            {"vertices", mesh.positions.size()},
                            {"triangles", mesh.indices.size() / 3},
                            {"occlusion", !textures.occlusion.empty()},
                            {"normal", !textures.normal.empty()},
                            {"basecolor", !textures.baseColor.empty()}};
  std::printf("%s\n", summary.dump().c_str());
  return kExitOk;
}

}  // namespace

Command addExportCommand(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "glTF 2.0 asset of a bake: positions, normals, TANGENT (the bake's frames), TEXCOORD_0 and\n"
      "indices of the triangulation that was baked, a material with occlusionTexture (AO in red),\n"
      "normalTexture (tangent-space maps only) and baseColorTexture when present. Reads the folder\n"
      "`rectatlas bake -o DIR` wrote. .glb by default; .gltf writes .bin and the PNGs beside it.");
  cmd->add_option("dir", options->bakeDir, "the bake's output folder")->required();
  cmd->add_option("-o,--output", options->output, "OUT.glb or OUT.gltf (default DIR/model.glb)");
  return {cmd, [options] { return runExport(*options); }};
}

}  // namespace rectatlas::cli
