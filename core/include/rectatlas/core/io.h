// Mesh readers and writers (core/io). Every reader returns the file's polygons as they are
// (PolygonSoup) or throws IoError / InvalidInput with a one-line message naming the file, the line
// or element, and the problem. No reader crashes, hangs or allocates without bound on bad input:
// counts announced by a header are checked against the file size before anything is reserved.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rectatlas/core/polygon_soup.h"

namespace rectatlas::core {

// Wavefront OBJ: v / vt / vn, polygon f with every index form (v, v/t, v//n, v/t/n, negative
// indices), o / g / s / usemtl / mtllib tolerated, comments, CRLF line ends, line continuation.
PolygonSoup readObj(const std::string& path);
PolygonSoup parseObj(std::string_view text, const std::string& source);

// Stanford PLY: ascii, binary_little_endian and binary_big_endian; vertex x/y/z of any numeric
// type (optional s/t or u/v, nx/ny/nz); face vertex_indices (or vertex_index) lists with any
// integer count and index types; unknown elements and properties skipped.
PolygonSoup readPly(const std::string& path);
PolygonSoup parsePly(std::string_view bytes, const std::string& source);

// glTF 2.0 (.gltf with external or embedded buffers, .glb) through tinygltf: every triangle
// primitive of every mesh, node transforms applied, kept as triangles; TEXCOORD_0 and NORMAL kept.
PolygonSoup readGltf(const std::string& path);
// The same from bytes in memory (binary: a .glb); external buffers resolve next to source.
PolygonSoup parseGltf(std::string_view bytes, const std::string& source, bool binary);

// Chooses the reader by file extension (case-insensitive): .obj, .ply, .gltf, .glb.
PolygonSoup readMesh(const std::string& path);

// Wavefront MTL, only what the texture transfer needs (bake/texture_transfer.h): each material's
// name (newmtl) and base-colour texture (map_Kd, the file name as written, relative to the MTL's
// folder, options such as -s / -o skipped, -clamp on kept). Other statements are skipped.
// \throw IoError naming the file and line (map_Kd before newmtl, map_Kd without a file name).
struct MtlMaterial {
  std::string name;
  std::string diffuseMap;     // empty when the material has no map_Kd
  bool diffuseClamp = false;  // map_Kd -clamp on: texture coordinates clamp instead of repeating
};
std::vector<MtlMaterial> readMtl(const std::string& path);
std::vector<MtlMaterial> parseMtl(std::string_view text, const std::string& source);

// Writes OBJ with v, vt (when present), vn (when present) and polygon faces, plus an MTL file
// next to it when mtlName is not empty (material "rectatlas" with map_Kd / map_Ka set to the
// given texture file names when not empty).
struct ObjWriteOptions {
  std::string mtlName;        // e.g. "mesh.mtl"; empty: no MTL and no mtllib line
  std::string diffuseMap;     // map_Kd in the MTL, e.g. "basecolor.png"
  std::string occlusionMap;   // map_Ka in the MTL, e.g. "ao.png"
  int precision = 9;          // significant digits of coordinates
};
void writeObj(const PolygonSoup& mesh, const std::string& path, const ObjWriteOptions& options = {});

}  // namespace rectatlas::core
