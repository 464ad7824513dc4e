// glTF 2.0 export (core/io): one triangle mesh with its material and PNG textures, written
// through tinygltf as .glb (everything in one file) or .gltf + .bin + the PNG files beside it.
//
// The output is meant to pass the Khronos glTF validator with no error and no warning: POSITION
// carries min / max, NORMAL and TANGENT are checked unit length (TANGENT w = +-1), every
// bufferView that holds vertex or index data has its target, accessors are 4-byte aligned, and
// the textures are PNG files given by path (their bytes are copied, never re-encoded).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace rectatlas::core {

// A mesh ready for a GPU: one vertex per distinct corner attribute set, triangles by index.
struct ExportMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 3>> normals;    // unit length; empty: none
  std::vector<std::array<float, 4>> tangents;   // xyz unit, w = +1 or -1; empty: none
  std::vector<std::array<float, 2>> texcoords;  // TEXCOORD_0, glTF convention (v down); empty: none
  std::vector<uint32_t> indices;                // three per triangle
};

// PNG files for the material; an empty path leaves the texture out.
struct ExportTextures {
  std::string baseColor;   // baseColorTexture (sRGB)
  std::string occlusion;   // occlusionTexture, AO in the red channel
  std::string normal;      // normalTexture, tangent space
};

struct GltfExportOptions {
  std::string name = "rectatlas";  // mesh, node and material name
  float occlusionStrength = 1.0f;  // occlusionTexture.strength
  bool doubleSided = false;        // material.doubleSided
};

// Writes PATH as .glb or .gltf (chosen by its extension, case-insensitive). For .gltf the buffer
// goes to PATH's stem + ".bin" and each texture is copied beside it under its own file name.
// \throw InvalidInput for an inconsistent mesh (attribute counts, index out of range, non-unit
//        normal or tangent, non-finite value, no triangle); IoError when a texture is not a
//        readable PNG or a file cannot be written.
void writeGltf(const ExportMesh& mesh, const ExportTextures& textures, const std::string& path,
               const GltfExportOptions& options = {});

}  // namespace rectatlas::core
