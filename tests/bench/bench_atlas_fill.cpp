// bench_atlas_fill: the atlas fill (paper §5 packing; issue 4 §5 budget mode) on corpus meshes,
// with the layout's merge cap summed and shrunk (fenced_regions.h, mergeShrunkCap) and track
// removal's size cap of the atlas commands (layout.h kAtlasMaxPatchSide): patches, atlas size,
// utilization, packing utilization, fill rounds, fallback and atlas seconds, each with the
// packer's variants (max_rects.h) and, as the baseline in the same process, without them
// (PackOptions::variantLimit 0: the default placement only).
// Usage: bench_atlas_fill [--texels N] [--cap summed|shrunk|both] [--max-side X] [--history]
//        [--scale X] MESH...
// (mesh names are file stems in ../shared/corpus; default the four meshes of AtlasCorpus;
// --scale: scale mode at X texels per unit, printing the rectangles).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

using namespace rectatlas::core;

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  double texels = 1 << 18;
  std::string cap = "both";
  bool history = false;
  double maxSide = kAtlasMaxPatchSide;  // LayoutOptions::maxPatchSide
  double scale = 0;  // > 0: scale mode at this texels per unit, and print the rectangles
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--texels") && i + 1 < argc) texels = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--cap") && i + 1 < argc) cap = argv[++i];
    else if (!std::strcmp(argv[i], "--history")) history = true;
    else if (!std::strcmp(argv[i], "--max-side") && i + 1 < argc) maxSide = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--scale") && i + 1 < argc) scale = std::atof(argv[++i]);
    else meshes.push_back(argv[i]);
  }
  if (meshes.empty())
    meshes = {"spot_quadrangulated", "fandisk_quads", "qf_bunny_5k", "qf_stanford_bunny_holes_4k"};
  std::printf("%-28s %-6s %7s %11s %6s %6s %6s %4s %7s   %6s %6s %7s  %6s\n", "mesh", "cap",
              "patches", "atlas", "util", "p_util", "rounds", "fb", "seconds", "b_util", "b_rnd",
              "b_secs", "util_x");
  for (const std::string& name : meshes) {
    fs::path path = fs::path(RA_SHARED_DIR) / "corpus" / (name + ".obj");
    if (!fs::exists(path)) path.replace_extension(".ply");
    const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(path.string()));
    for (int shrunk = 0; shrunk < 2; ++shrunk) {
      if ((cap == "summed" && shrunk) || (cap == "shrunk" && !shrunk)) continue;
      LayoutOptions lo;
      lo.fencedRegions.mergeShrunkCap = shrunk;
      lo.maxPatchSide = maxSide;
      const LayoutResult layout = computeLayout(mesh, lo);
      AtlasOptions o;
      o.targets.texels = texels;
      o.targets.texelsPerUnit = scale;
      o.packing.variantLimit = 256;
      const AtlasResult A = computeAtlas(layout, o);
      AtlasOptions baseline = o;
      baseline.packing.variantLimit = 0;
      const AtlasResult B = computeAtlas(layout, baseline);
      const std::string problem = A.validate();
      std::printf("%-28s %-6s %7u %5ux%-5u %6.3f %6.3f %6u %4d %7.2f   %6.3f %6u %7.2f  %6.3f%s%s\n",
                  name.c_str(), shrunk ? "shrunk" : "summed", A.patchCount(), A.width(),
                  A.height(), A.packing.utilization(), A.packing.packingUtilization(),
                  A.fill.rounds, int(A.fill.fallback), A.seconds, B.packing.utilization(),
                  B.fill.rounds, B.seconds, A.packing.utilization() / B.packing.utilization(),
                  problem.empty() ? "" : " INVALID: ", problem.c_str());
      if (history)
        for (const AtlasFillRound& r : A.fill.history)
          std::printf("    scale %.4f texels %llu (%.3f) %s\n", r.texelsPerUnit,
                      (unsigned long long)r.patchTexels,
                      double(r.patchTexels) / (double(A.width()) * A.height()),
                      r.packed ? "packed" : "failed");
      if (scale > 0)
        for (const pack::RectSize& r : A.rects) std::printf("    rect %u %u\n", r.w, r.h);
      std::fflush(stdout);
    }
  }
  return 0;
}
