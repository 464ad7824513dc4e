// `rectatlas atlas IN -o OUT.obj [--report R.json] [--texels N | --texels-per-unit X]
// [--atlas WxH] [--max-size N] [--mip-level l] [--layout gmcg|mcg] [--png ATLAS.png]
// [--layout-json L.json] [--seam-threshold E] [--ratio-selection R] [--patch-bound R] [--split] [-v]`: the T-layout (paper §3), integer sizes (§4),
// parametrization and packing (§5) of a mesh. Writes the layout mesh split into the atlas's
// triangles (each quad by its recorded diagonal) with one texture coordinate per patch vertex,
// v = 0 at the image's bottom row, and the JSON report (the layout keys plus the atlas's);
// --png draws the atlas with each patch rectangle in its own colour (its border texels darker) and
// the cuts over the borders (visible red, invisible green, x2 blue); --layout-json writes the
// patches and cuts (core/atlas.h atlasLayoutJson).
// Exit code 2 when the layout or the atlas fails its validation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <utility>

#include "cli/commands.h"
#include "cli/json_file.h"
#include "rectatlas/bake/atlas_image.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::cli {

namespace {

struct AtlasCommandOptions {
  std::string input;
  std::string output;
  std::string report;  // empty: print the report to stdout
  std::string mode = "gmcg";
  std::string png;           // empty: no image
  std::string layoutJson;    // empty: no layout JSON
  double texels = 0;         // N_T; 0: the default of sizing::TargetOptions
  double texelsPerUnit = 0;  // 0: use texels
  uint32_t mipLevel = 0;
  std::string atlasSize;     // "WxH": fill exactly this level-0 atlas; empty: budget mode
  uint32_t maxSize = 0;      // largest atlas side (level 0); 0: pack::PackOptions' default
  double seamThreshold = 50;  // §5 parametrization energy threshold (0: off)
  bool split = false;         // patch splitting into x2 cuts (§4.5)
  double splitRatio = 0;      // 0: sizing::SplitOptions' default
  double ratioSelection = -1; // §4.4 ratio selection bound (with reweighting); 0: off; < 0: SizeOptions' default (2 at MIP level 0, off above)
  double patchBound = -1;     // patch-level bound r (SizeOptions::setPatchBound); 0: off; < 0: the default (off)
  bool verbose = false;
};

// "WxH" with decimal W, H (0 and too large are rejected by computeAtlas with the reason).
std::pair<uint32_t, uint32_t> parseAtlasSize(const std::string& text) {
  const size_t x = text.find_first_of("xX");
  auto number = [&](const std::string& part) {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
      throw core::InvalidInput("--atlas " + text + ": expected WxH with decimal W and H, e.g. 2048x1024");
    return uint32_t(std::stoul(part));
  };
  if (x == std::string::npos)
    throw core::InvalidInput("--atlas " + text + ": expected WxH with decimal W and H, e.g. 2048x1024");
  return {number(text.substr(0, x)), number(text.substr(x + 1))};
}

// The layout mesh as triangles of the atlas, texture coordinates per local vertex.
core::PolygonSoup atlasMesh(const core::LayoutResult& layout, const core::AtlasResult& atlas) {
  const core::HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  core::PolygonSoup soup;
  soup.positions = mesh.positions();
  soup.texcoords = atlas.uv;
  for (const auto& tri : atlas.maps.triangles) {
    for (int c = 0; c < 3; ++c) {
      soup.corners.push_back(atlas.maps.vertexOf[tri[c]]);
      soup.cornerTexcoords.push_back(tri[c]);
    }
    soup.faceStart.push_back(static_cast<uint32_t>(soup.corners.size()));
  }
  return soup;
}

// The atlas as a level-0 image (bake/atlas_image.h, shared with `rectatlas bake`): patch p's
// level-0 rectangle in a colour hashed from p (deterministic), its border texels at level l
// (2^l level-0 texels thick) at half brightness, free texels black. Row 0 of the image is the top
// (v = 1).
// Cuts are drawn over the patches' border texels (issue 4 item 6): visible red, invisible green,
// x2 blue, each half-arc's run of texels in its own patch.
bake::Image atlasImage(const core::LayoutResult& layout, const core::AtlasResult& atlas) {
  std::vector<bake::PatchRect> patches;
  for (uint32_t p = 0; p < atlas.patchCount(); ++p) {
    const core::AtlasRect at = atlas.patchRect0(p);
    patches.push_back({at.x, atlas.height() - at.y - at.h, at.w, at.h});
  }
  bake::Image image = bake::patchImage(atlas.width(), atlas.height(), patches, atlas.levelScale());
  const float colour[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // CutType order
  const int64_t W = image.width, H = image.height;
  for (const core::AtlasCut& cut : core::atlasCuts(layout, atlas))
    for (const core::AtlasCutSegment& seg : cut.segments) {
      const double len = std::max(std::abs(seg.to.x - seg.from.x), std::abs(seg.to.y - seg.from.y));
      const int steps = std::max(1, int(std::ceil(len)));
      for (int k = 0; k <= steps; ++k) {
        const double t = double(k) / steps;
        const int64_t i = int64_t(std::lround(seg.from.x + t * (seg.to.x - seg.from.x)));
        const int64_t j = int64_t(std::lround(seg.from.y + t * (seg.to.y - seg.from.y)));
        if (i < 0 || j < 0 || i >= W || j >= H) continue;
        float* px = image.texel(uint32_t((H - 1 - j) * W + i));
        for (uint32_t c = 0; c < std::min(3u, image.channels); ++c) px[c] = colour[size_t(cut.type)][c];
      }
    }
  return image;
}


int runAtlas(const AtlasCommandOptions& o) {
  using namespace core;
  if (o.texels > 0 && o.texelsPerUnit > 0)
    throw InvalidInput("--texels and --texels-per-unit exclude each other");
  if (!o.atlasSize.empty() && (o.texels > 0 || o.texelsPerUnit > 0))
    throw InvalidInput("--atlas fixes the atlas size and chooses the texel scale to fill it: it "
                       "excludes --texels and --texels-per-unit");
  LayoutOptions layoutOptions;
  layoutOptions.mode = o.mode == "mcg" ? LayoutMode::Mcg : LayoutMode::Gmcg;
  AtlasOptions options;
  if (o.texels > 0) options.targets.texels = o.texels;
  options.targets.texelsPerUnit = o.texelsPerUnit;
  options.targets.mipLevel = o.mipLevel;
  if (!o.atlasSize.empty())
    std::tie(options.fill.width, options.fill.height) = parseAtlasSize(o.atlasSize);
  if (o.maxSize > 0) options.packing.maxSize = o.maxSize;
  options.seams.threshold = o.seamThreshold;
  options.split.enabled = o.split;
  if (o.splitRatio > 0) options.split.splitRatio = o.splitRatio;
  if (o.ratioSelection >= 0) options.sizes.setRatioSelection(o.ratioSelection);
  if (o.patchBound >= 0) options.sizes.setPatchBound(o.patchBound);

  const PolygonSoup soup = readMesh(o.input);
  const HalfedgeMesh mesh = HalfedgeMesh::build(soup);
  const LayoutResult layout = computeLayout(mesh, layoutOptions);
  nlohmann::json report = layoutReportJson(layout);
  report["file"] = o.input;
  report["file_faces"] = soup.faceCount();
  if (!report["valid"].get<bool>()) {
    emitReport(report, o.report);
    std::fprintf(stderr, "rectatlas: layout of %s is invalid: %s\n", o.input.c_str(),
                 report["problem"].get<std::string>().c_str());
    return kExitCheckFailed;
  }
  const AtlasResult atlas = computeAtlas(layout, options);
  report.update(atlasReportJson(atlas));
  if (o.verbose)
    std::fprintf(stderr,
                 "atlas %u x %u, utilization %.3f, flipped %u, R10 %.3f R90 %.3f, MIPS %.3f; "
                 "sizing %.3f s, param %.3f s, pack %.3f s; fill %s, %u rounds, %.3f s\n",
                 atlas.width(), atlas.height(), atlas.packing.utilization(),
                 atlas.stats.flipped, atlas.stats.r10, atlas.stats.r90, atlas.stats.mipsMean,
                 atlas.sizes.seconds, atlas.maps.seconds, atlas.packSeconds,
                 core::toString(atlas.fill.mode), atlas.fill.rounds, atlas.fill.seconds);
  ObjWriteOptions objOptions;
  objOptions.precision = 0;  // shortest round-trip text: the checker sees our exact UVs
  writeObj(atlasMesh(layout, atlas), o.output, objOptions);
  if (!o.png.empty()) bake::writeImage(atlasImage(layout, atlas), o.png, bake::PixelFormat::kUint8);
  if (!o.layoutJson.empty()) writeJson(atlasLayoutJson(layout, atlas), o.layoutJson);
  emitReport(report, o.report);
  if (!report["atlas_valid"].get<bool>()) {
    std::fprintf(stderr, "rectatlas: atlas of %s is invalid: %s\n", o.input.c_str(),
                 report["atlas_problem"].get<std::string>().c_str());
    return kExitCheckFailed;
  }
  return kExitOk;
}

}  // namespace

Command addAtlasCommand(CLI::App& app) {
  auto options = std::make_shared<AtlasCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "atlas",
      "Texture atlas of a mesh (paper sections 4-5): T-layout, integer patch sizes, each patch\n"
      "mapped onto its rectangle (corners and sides on texel centres), max-rects packing.\n"
      "Writes the mesh as triangles with texture coordinates (OBJ, v = 0 at the bottom row)\n"
      "and a JSON report (layout keys, flipped, atlas size and utilization, R10/R90, MIPS,\n"
      "visible cut ratio, solver status). Exit code 2 when the layout or atlas is invalid.");
  cmd->add_option("input", options->input, "mesh file (.obj, .ply, .gltf, .glb)")->required();
  cmd->add_option("-o,--output", options->output, "the OBJ with texture coordinates")->required();
  cmd->add_option("--report", options->report,
                  "write the JSON report here (default: print it to stdout)");
  cmd->add_option("--texels", options->texels,
                  "texel budget N_T: the texel scale fills the largest power-of-two atlas of at "
                  "most N_T texels at MIP level 0 (default 2^20)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--atlas", options->atlasSize,
                  "WxH: fill exactly this atlas (level 0; powers of two or not), the texel scale "
                  "chosen to fill it");
  cmd->add_option("--max-size", options->maxSize,
                  "largest atlas side in texels at MIP level 0 (default 16384)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--texels-per-unit", options->texelsPerUnit,
                  "texels per unit of 3D length at MIP level 0 (instead of --texels)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mip-level", options->mipLevel,
                  "MIP level l: sizes solved and packed at level l (lengths divided by 2^l), the "
                  "atlas scaled back by 2^l (report and PNG at level 0)")
      ->check(CLI::Range(0u, 15u));
  cmd->add_option("--layout", options->mode, "layout mode: gmcg (default) or mcg")
      ->check(CLI::IsMember({"gmcg", "mcg"}));
  cmd->add_option("--png", options->png,
                  "write the atlas image here: each patch rectangle in its own colour, visible "
                  "cuts red, invisible cuts green, x2 cuts blue");
  cmd->add_option("--layout-json", options->layoutJson,
                  "write the atlas layout here: patches (rectangle, size, faces) and cuts (type "
                  "visible / invisible / x2, length, segments in the atlas)");
  cmd->add_option("--seam-threshold", options->seamThreshold,
                  "parametrization energy threshold (paper section 5, default 50): a patch whose "
                  "energy exceeds it gets its longest side as a visible cut; 0 turns it off")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--ratio-selection", options->ratioSelection,
                  "paper section 4.4: before solving the sizes, drop the least 3D length of arc "
                  "constraints that lets every length lie within [t/R, t R] of its target, and "
                  "reweight (up to 3 solves) before the ratio rule drops a side; default 2, the "
                  "ratio rule's own bound, at MIP level 0 and off at --mip-level 1 or more "
                  "(smaller: less distortion, more visible cuts); 0: the ratio rule alone; given, "
                  "R applies at every MIP level (report: solver.ratio_selection, relaxed_selected, "
                  "reweight_rounds)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--patch-bound", options->patchBound,
                  "paper section 4.4's ratio threshold for a whole patch: its width, height and "
                  "aspect (width / target width over height / target height) stay within [1/R, R] "
                  "(default 0: off; given, R applies at every MIP level; report: solver.patch_bound, bounded_patches, relaxed_bound, "
                  "patch_bound_relaxed, patch_bound_skipped, patch_bound_violations)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--split", options->split,
                "patch splitting (paper section 4.5): patches whose internal paths differ too much "
                "are split into sub-patches joined by invisible x2 cuts (report: splits, x2_cuts)");
  cmd->add_option("--split-ratio", options->splitRatio,
                  "with --split: the longest / shortest internal path of a patch that makes it a "
                  "candidate for splitting (default 2)")
      ->check(CLI::Range(1.0, 1e9));
  cmd->add_flag("-v,--verbose", options->verbose, "print the atlas summary to stderr");
  return {cmd, [options] { return runAtlas(*options); }};
}

}  // namespace rectatlas::cli
