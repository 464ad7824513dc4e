// glTF 2.0 writer (Khronos glTF 2.0 specification, sections 3.6 buffers/accessors, 3.9
// materials, 4.4 GLB) through tinygltf. One buffer: vertex attributes, indices, then (for .glb)
// the PNG images, every bufferView 4-byte aligned.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <tiny_gltf.h>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/gltf_export.h"

namespace rectatlas::core {

namespace {

constexpr int kArrayBuffer = 34962;         // GL_ARRAY_BUFFER
constexpr int kElementArrayBuffer = 34963;  // GL_ELEMENT_ARRAY_BUFFER
constexpr double kUnitTolerance = 1e-4;     // the validator flags |length - 1| > 5e-4

[[noreturn]] void invalid(const std::string& path, const std::string& what) {
  throw InvalidInput(path + ": cannot export: " + what);
}

template <size_t N>
void checkFinite(const std::vector<std::array<float, N>>& values, const char* what,
                 const std::string& path) {
  for (size_t i = 0; i < values.size(); ++i)
    for (float x : values[i])
      if (!std::isfinite(x)) invalid(path, std::string(what) + " " + std::to_string(i) + " is not finite");
}

void checkUnit(const float* v, size_t i, const char* what, const std::string& path) {
  const double len = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
  if (std::abs(len - 1.0) > kUnitTolerance)
    invalid(path, std::string(what) + " " + std::to_string(i) + " has length " + std::to_string(len) +
                      " (must be 1)");
}

void checkMesh(const ExportMesh& m, const std::string& path) {
  const size_t n = m.positions.size();
  if (n == 0 || m.indices.empty()) invalid(path, "the mesh has no triangle");
  if (m.indices.size() % 3) invalid(path, "index count is not a multiple of 3");
  if (!m.normals.empty() && m.normals.size() != n) invalid(path, "normal count differs from vertex count");
  if (!m.texcoords.empty() && m.texcoords.size() != n) invalid(path, "texcoord count differs from vertex count");
  if (!m.tangents.empty() && m.tangents.size() != n) invalid(path, "tangent count differs from vertex count");
  if (!m.tangents.empty() && m.normals.empty()) invalid(path, "tangents need normals");
  for (size_t i = 0; i < m.indices.size(); ++i)
    if (m.indices[i] >= n)
      invalid(path, "index " + std::to_string(i) + " refers to vertex " + std::to_string(m.indices[i]) +
                        " of " + std::to_string(n));
  checkFinite(m.positions, "position", path);
  checkFinite(m.normals, "normal", path);
  checkFinite(m.tangents, "tangent", path);
  checkFinite(m.texcoords, "texcoord", path);
  for (size_t i = 0; i < m.normals.size(); ++i) checkUnit(m.normals[i].data(), i, "normal", path);
  for (size_t i = 0; i < m.tangents.size(); ++i) {
    checkUnit(m.tangents[i].data(), i, "tangent", path);
    if (m.tangents[i][3] != 1.0f && m.tangents[i][3] != -1.0f)
      invalid(path, "tangent " + std::to_string(i) + " has w other than +1 or -1");
  }
}

// Appends bytes to the buffer at a 4-byte aligned offset and adds a bufferView for them.
int addBufferView(tinygltf::Model& model, const void* data, size_t bytes, int target) {
  std::vector<unsigned char>& buffer = model.buffers[0].data;
  buffer.resize((buffer.size() + 3) & ~size_t(3), 0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  view.byteLength = bytes;
  if (target) view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buffer.insert(buffer.end(), p, p + bytes);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

template <size_t N>
int addAttribute(tinygltf::Model& model, const std::vector<std::array<float, N>>& values,
                 bool withBounds) {
  tinygltf::Accessor a;
  a.bufferView = addBufferView(model, values.data(), values.size() * N * sizeof(float), kArrayBuffer);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = values.size();
  a.type = N == 2 ? TINYGLTF_TYPE_VEC2 : N == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
  if (withBounds) {
    a.minValues.assign(N, 1e300);
    a.maxValues.assign(N, -1e300);
    for (const auto& v : values)
      for (size_t k = 0; k < N; ++k) {
        a.minValues[k] = std::min(a.minValues[k], double(v[k]));
        a.maxValues[k] = std::max(a.maxValues[k], double(v[k]));
      }
  }
  model.accessors.push_back(a);
  return int(model.accessors.size() - 1);
}

bool hasExtension(const std::string& path, const char* ext) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ext;
}

std::string readPng(const std::string& file) {
  std::string bytes = io::readFileBytes(file);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0)
    throw IoError(file + ": not a PNG file");
  return bytes;
}

// The image writer for .gltf output: the PNGs are copied by writeGltf, tinygltf only names them.
bool keepImageUri(const std::string*, const std::string* filename, const tinygltf::Image*, bool,
                  std::string* outUri, void*) {
  *outUri = *filename;
  return true;
}

}  // namespace

void writeGltf(const ExportMesh& mesh, const ExportTextures& textures, const std::string& path,
               const GltfExportOptions& options) {
  const bool binary = hasExtension(path, ".glb");
  if (!binary && !hasExtension(path, ".gltf"))
    throw IoError(path + ": unknown glTF extension (expected .glb or .gltf)");
  checkMesh(mesh, path);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "rectatlas 0.1.0";
  model.buffers.emplace_back();

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = addAttribute(model, mesh.positions, true);
  if (!mesh.normals.empty()) prim.attributes["NORMAL"] = addAttribute(model, mesh.normals, false);
  if (!mesh.tangents.empty()) prim.attributes["TANGENT"] = addAttribute(model, mesh.tangents, false);
  if (!mesh.texcoords.empty()) prim.attributes["TEXCOORD_0"] = addAttribute(model, mesh.texcoords, false);
  {
    tinygltf::Accessor a;
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = mesh.indices.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    if (mesh.positions.size() <= 65535) {  // 16-bit indices where they suffice
      std::vector<uint16_t> small(mesh.indices.begin(), mesh.indices.end());
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      a.bufferView = addBufferView(model, small.data(), small.size() * 2, kElementArrayBuffer);
    } else {
      a.bufferView = addBufferView(model, mesh.indices.data(), mesh.indices.size() * 4, kElementArrayBuffer);
    }
    model.accessors.push_back(a);
    prim.indices = int(model.accessors.size() - 1);
  }

  tinygltf::Material material;
  material.name = options.name;
  material.doubleSided = options.doubleSided;
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);

  namespace fs = std::filesystem;
  const fs::path outDir = fs::path(path).parent_path();
  std::vector<std::pair<std::string, fs::path>> copies;  // .gltf: texture -> destination
  auto addTexture = [&](const std::string& file) {
    const std::string bytes = readPng(file);
    tinygltf::Image image;
    image.name = fs::path(file).stem().string();
    image.mimeType = "image/png";
    if (binary) {
      image.bufferView = addBufferView(model, bytes.data(), bytes.size(), 0);
    } else {
      image.uri = fs::path(file).filename().string();
      copies.emplace_back(file, outDir / image.uri);
    }
    model.images.push_back(image);
    tinygltf::Texture texture;
    texture.source = int(model.images.size() - 1);
    texture.sampler = 0;
    model.textures.push_back(texture);
    return int(model.textures.size() - 1);
  };
  if (!textures.baseColor.empty())
    material.pbrMetallicRoughness.baseColorTexture.index = addTexture(textures.baseColor);
  if (!textures.occlusion.empty()) {
    material.occlusionTexture.index = addTexture(textures.occlusion);
    material.occlusionTexture.strength = options.occlusionStrength;
  }
  if (!textures.normal.empty()) material.normalTexture.index = addTexture(textures.normal);
  if (model.samplers.size() && model.textures.empty()) model.samplers.clear();
  model.materials.push_back(material);
  prim.material = 0;

  tinygltf::Mesh gltfMesh;
  gltfMesh.name = options.name;
  gltfMesh.primitives.push_back(prim);
  model.meshes.push_back(gltfMesh);
  tinygltf::Node node;
  node.name = options.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) & ~size_t(3), 0);

  tinygltf::TinyGLTF writer;
  if (binary) {
    std::ostringstream out;
    if (!writer.WriteGltfSceneToStream(&model, out, false, true))
      throw IoError(path + ": cannot encode the glTF asset");
    const std::string bytes = out.str();
    std::ofstream file(path, std::ios::binary);
    file.write(bytes.data(), std::streamsize(bytes.size()));
    if (!file.flush()) throw IoError(path + ": cannot write: " + std::strerror(errno));
    return;
  }
  for (const auto& [from, to] : copies) {
    std::error_code ec;
    if (fs::exists(to) && fs::equivalent(from, to, ec)) continue;
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec) throw IoError(to.string() + ": cannot write: " + ec.message());
  }
  writer.SetImageWriter(keepImageUri, nullptr);
  if (!writer.WriteGltfSceneToFile(&model, path, false, false, true, false))
    throw IoError(path + ": cannot write the glTF asset or its .bin buffer");
}

}  // namespace rectatlas::core
