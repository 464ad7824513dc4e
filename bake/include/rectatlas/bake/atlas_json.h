// The atlas description file (issue 5): what `rectatlas bake` writes next to its mesh.obj as
// atlas.json, and what `rectatlas verify --atlas`, `bake --atlas atlas.json` and `bake-all` read
// back. Together with the OBJ it names (whose vt are the atlas's UVs, OBJ convention) it rebuilds
// the BakeAtlas the bake used (texel_grid.h conventions; paper §5, Fig. 13): loadAtlas() =
// atlasFromSoup(readMesh(mesh), readAtlasJson(file)).
//
// Format (a contract between the engineers' tools; texel index = row * width + column, row 0 =
// the image's top row):
//   { "format": "rectatlas-atlas", "version": 1,
//     "mesh": "mesh.obj",          // relative to the JSON's folder (or absolute)
//     "width": W, "height": H,     // level-0 texels, multiples of 2^mip_level
//     "mip_level": l,
//     "patches": [ {"x":..,"y":..,"w":..,"h":..}, ... ],   // level-0 texel rectangles
//     "cuts": [ {"kind": "x1"|"x2"|"visible", "patch_a": i, "patch_b": j,
//                "copies": [[a,b],...], "midpoints": [[t,a,b],...],
//                "pads": [[padA,inB,padB,inA],...]} ],   // x1 at mip_level >= 1 (texel_grid.h)
//     "nodes": [ {"slots": s, "fields": f, "coefficients": [s x f ints], "summed": [s 0/1],
//                 "texels": [[texel,base,from],...]} ],    // optional; mip_level >= 1 (NodeRelation)
//     "five_turn_nodes": [ {"corner": patch, "cuts": [c0,c1,c2]} ] }   // optional, an addition:
//        mip_level >= 1, the nodes of five quarter turns (FiveTurnSite: the corner's patch, its
//        three x1 cuts ascending); written by bakeAtlasOf's atlases (empty list: none), absent
//        from older files (BakeAtlas::fiveTurnListed false: found from the texels, five_turn_nodes.h)
// A visible cut has no copies and no midpoints; "copies" / "midpoints" / "pads" may be left out
// when empty (the writer leaves out "pads" then, so files without pads read as before).
// The writer puts one patch and one cut per line.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::bake {

inline constexpr const char* kAtlasFormat = "rectatlas-atlas";
inline constexpr uint32_t kAtlasFormatVersion = 1;

struct AtlasFile {
  std::string mesh;              // as written in the file
  std::string meshPath;          // resolved against the JSON's folder
  AtlasDescription description;  // width, height, mipLevel, patches, cuts
};

// The description of a built atlas (its size, MIP level, patches and cuts).
AtlasDescription describeAtlas(const BakeAtlas& atlas);

// The JSON text of the format above (one patch and one cut per line).
std::string atlasJsonText(const AtlasDescription& description, const std::string& mesh);
// \throw core::IoError when the file cannot be written.
void writeAtlasJson(const AtlasDescription& description, const std::string& mesh,
                    const std::string& path);

// Parses and checks a description: format and version, 1 <= W, H <= 32768 multiples of
// 2^mip_level (mip_level <= 15), patches non-empty inside the image, cut kinds known, patch ids in
// range, copies with a inside patch_a's and b inside patch_b's rectangle, midpoints of three texels
// inside patch_b, no relation on a visible cut. `source` names the file in messages.
// \throw core::InvalidInput naming the source and the element.
AtlasFile parseAtlasJson(const nlohmann::json& json, const std::string& source);
// \throw core::IoError when unreadable, core::InvalidInput when not valid JSON or not the format.
AtlasFile readAtlasJson(const std::string& path);

// readAtlasJson + the OBJ it names through atlasFromSoup; the result passes validate().
// \throw core::IoError, core::InvalidInput (also when the OBJ's UVs leave their patches).
BakeAtlas loadAtlas(const std::string& path);

// The atlas as a triangle soup for writeObj: one face per triangle, vt per corner in OBJ
// convention ((u + 0.5) / W, 1 - (v + 0.5) / H), vn per corner; atlasFromSoup of it gives back the
// same triangles, UVs (to float rounding) and normals.
core::PolygonSoup atlasSoup(const BakeAtlas& atlas);

}  // namespace rectatlas::bake
