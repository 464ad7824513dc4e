// glTF 2.0 reader through tinygltf (.gltf with embedded or external buffers, .glb).
//
// The default scene's node tree is walked with node transforms applied (no scene: every mesh
// with the identity). Every TRIANGLES primitive becomes its own vertices and triangles, as the
// file has them: nothing is welded. Accessors are bounds-checked here, since a file's offsets
// and counts are not trusted. Images are not decoded, and file access goes through callbacks
// that read regular files only and never expand the path (tinygltf's default expansion runs
// wordexp(), i.e. shell word expansion, on a URI taken from the file).
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <tiny_gltf.h>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace {

// Bounds on the corners (and vertices) one file may produce. Node instancing multiplies a mesh,
// so a small file could otherwise ask for gigabytes. Without instancing every corner takes at
// least one byte of buffer data (an unsigned-byte index), so a file may produce up to
// kCornersPerBufferByte corners per buffer byte (modest instancing) plus kBaseCorners, and never
// more than kMaxGltfCorners (22M triangles, far above any mesh rectatlas targets).
constexpr uint64_t kMaxGltfCorners = uint64_t{1} << 26;
constexpr uint64_t kBaseCorners = uint64_t{1} << 20;
constexpr uint64_t kCornersPerBufferByte = 8;

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores it

constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
      r[col * 4 + row] = s;
    }
  return r;
}

Vec3d transformPoint(const Mat4& m, const Vec3d& p) {
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

// Normals transform by the inverse transpose of the linear part: the cofactor matrix, which is
// that times the determinant; normalizing removes the factor but not its sign, so a mirroring
// transform (negative determinant) negates the result back.
Vec3d transformNormal(const Mat4& m, const Vec3d& n) {
  Vec3d c0{m[0], m[1], m[2]};
  Vec3d c1{m[4], m[5], m[6]};
  Vec3d c2{m[8], m[9], m[10]};
  Vec3d r0 = cross(c1, c2);
  Vec3d r1 = cross(c2, c0);
  Vec3d r2 = cross(c0, c1);
  Vec3d t = r0 * n.x + r1 * n.y + r2 * n.z;
  double length = norm(t);
  if (dot(c0, r0) < 0) length = -length;  // dot(c0, c1 x c2) is the determinant
  return length != 0 ? t * (1 / length) : t;
}

double determinant3(const Mat4& m) {
  return dot(Vec3d{m[0], m[1], m[2]}, cross(Vec3d{m[4], m[5], m[6]}, Vec3d{m[8], m[9], m[10]}));
}

Mat4 localTransform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    Mat4 m;
    for (int i = 0; i < 16; ++i) m[i] = node.matrix[i];
    return m;
  }
  Mat4 t = kIdentity;
  if (node.translation.size() == 3) {
    t[12] = node.translation[0];
    t[13] = node.translation[1];
    t[14] = node.translation[2];
  }
  Mat4 r = kIdentity;
  if (node.rotation.size() == 4) {
    double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
    r[0] = 1 - 2 * (y * y + z * z);
    r[1] = 2 * (x * y + z * w);
    r[2] = 2 * (x * z - y * w);
    r[4] = 2 * (x * y - z * w);
    r[5] = 1 - 2 * (x * x + z * z);
    r[6] = 2 * (y * z + x * w);
    r[8] = 2 * (x * z + y * w);
    r[9] = 2 * (y * z - x * w);
    r[10] = 1 - 2 * (x * x + y * y);
  }
  Mat4 s = kIdentity;
  if (node.scale.size() == 3) {
    s[0] = node.scale[0];
    s[5] = node.scale[1];
    s[10] = node.scale[2];
  }
  return multiply(t, multiply(r, s));
}

// ---- file callbacks: regular files only, paths used as they are ----

bool isRegularFile(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

bool fileExists(const std::string& path, void*) { return isRegularFile(path); }

std::string expandPath(const std::string& path, void*) { return path; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void*) {
  if (!isRegularFile(path)) {
    if (err) *err += "not a regular file: " + path + "; ";
    return false;
  }
  try {
    std::string bytes = io::readFileBytes(path);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const IoError& e) {
    if (err) *err += std::string(e.what()) + "; ";
    return false;
  }
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err += "writing is disabled; ";
  return false;
}

// Keeps image bytes undecoded: rectatlas reads geometry only.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// tinygltf's messages come as several lines; a message here is one line.
std::string oneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.pop_back();
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  return io::printableToken(out, 400);
}

class GltfConverter {
 public:
  GltfConverter(const tinygltf::Model& model, const std::string& source)
      : model_(model), source_(source) {
    soup_.source = source;
  }

  PolygonSoup convert() {
    uint64_t bufferBytes = 0;
    for (const tinygltf::Buffer& b : model_.buffers) bufferBytes += b.data.size();
    cornerLimit_ = std::min(kMaxGltfCorners, kBaseCorners + kCornersPerBufferByte * bufferBytes);
    collectInstances();
    // Attributes are kept only when every triangle primitive has them.
    keepNormals_ = keepTexcoords_ = !instances_.empty();
    bool anyTriangles = false;
    for (const Instance& inst : instances_)
      for (const tinygltf::Primitive& prim : model_.meshes[inst.mesh].primitives) {
        if (!isTriangles(prim)) continue;
        anyTriangles = true;
        keepNormals_ = keepNormals_ && prim.attributes.count("NORMAL");
        keepTexcoords_ = keepTexcoords_ && prim.attributes.count("TEXCOORD_0");
      }
    if (!anyTriangles) throw InvalidInput(source_ + ": no faces (no triangle primitives)");
    for (const Instance& inst : instances_) {
      const tinygltf::Mesh& mesh = model_.meshes[inst.mesh];
      for (size_t p = 0; p < mesh.primitives.size(); ++p)
        if (isTriangles(mesh.primitives[p])) addPrimitive(inst, p);
    }
    if (soup_.faceCount() == 0) throw InvalidInput(source_ + ": no faces");
    if (keepNormals_) soup_.cornerNormals = soup_.corners;
    if (keepTexcoords_) soup_.cornerTexcoords = soup_.corners;
    soup_.validate();
    return std::move(soup_);
  }

 private:
  struct Instance {
    size_t mesh;
    Mat4 transform;
  };

  [[noreturn]] void fail(const std::string& what) const { throw IoError(source_ + ": " + what); }

  static bool isTriangles(const tinygltf::Primitive& prim) {
    return prim.mode == -1 || prim.mode == TINYGLTF_MODE_TRIANGLES;
  }

  void collectInstances() {
    if (model_.scenes.empty()) {
      for (size_t m = 0; m < model_.meshes.size(); ++m) instances_.push_back({m, kIdentity});
      return;
    }
    int scene = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (static_cast<size_t>(scene) >= model_.scenes.size())
      fail("default scene " + std::to_string(scene) + " does not exist");
    visited_.assign(model_.nodes.size(), false);
    for (int node : model_.scenes[scene].nodes) visitNode(node, kIdentity);
  }

  // Each node is visited once: a node with two parents, or a cycle, is invalid glTF and would
  // otherwise multiply the work without bound.
  void visitNode(int node, const Mat4& parent) {
    if (node < 0 || static_cast<size_t>(node) >= model_.nodes.size())
      fail("node " + std::to_string(node) + " does not exist");
    if (visited_[node]) fail("node " + std::to_string(node) + " is reached twice (a cycle or two parents)");
    visited_[node] = true;
    const tinygltf::Node& n = model_.nodes[node];
    Mat4 world = multiply(parent, localTransform(n));
    if (n.mesh >= 0) {
      if (static_cast<size_t>(n.mesh) >= model_.meshes.size())
        fail("node " + std::to_string(node) + " refers to mesh " + std::to_string(n.mesh) +
             ", which does not exist");
      instances_.push_back({static_cast<size_t>(n.mesh), world});
    }
    for (int child : n.children) visitNode(child, world);
  }

  // The bytes of an accessor's elements after every bound is checked; returns the element count.
  struct View {
    const unsigned char* data = nullptr;
    size_t count = 0;
    size_t stride = 0;
    int componentType = 0;
    int components = 0;
    bool normalized = false;
  };

  View accessorView(int index, const std::string& what) const {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[index];
    std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (a.sparse.isSparse) fail(name + ": sparse accessors are not supported");
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model_.bufferViews.size())
      fail(name + ": no valid bufferView");
    const tinygltf::BufferView& bv = model_.bufferViews[a.bufferView];
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model_.buffers.size())
      fail(name + ": bufferView refers to a missing buffer");
    const std::vector<unsigned char>& buffer = model_.buffers[bv.buffer].data;
    int componentSize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    int components = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    if (componentSize <= 0 || components <= 0) fail(name + ": unknown component or element type");
    uint64_t elementSize = uint64_t(componentSize) * uint64_t(components);
    uint64_t stride = bv.byteStride == 0 ? elementSize : bv.byteStride;
    if (stride < elementSize) fail(name + ": byteStride smaller than an element");
    if (uint64_t(bv.byteOffset) > buffer.size() || uint64_t(bv.byteLength) > buffer.size() - bv.byteOffset)
      fail(name + ": bufferView runs past the end of its buffer");
    View v;
    v.count = a.count;
    if (a.count > 0) {
      // Last element's end: byteOffset + (count - 1) * stride + elementSize, without overflow.
      uint64_t span = bv.byteLength;
      if (uint64_t(a.byteOffset) > span || a.count - 1 > (span - a.byteOffset) / stride ||
          uint64_t(a.byteOffset) + (a.count - 1) * stride + elementSize > span)
        fail(name + ": " + std::to_string(a.count) + " elements run past the end of the bufferView");
      v.data = buffer.data() + bv.byteOffset + a.byteOffset;
    }
    v.stride = static_cast<size_t>(stride);
    v.componentType = a.componentType;
    v.components = components;
    v.normalized = a.normalized;
    return v;
  }

  // The c-th component of an element, read unaligned as a T.
  template <class T>
  static T load(const unsigned char* element, int c) {
    T x;
    std::memcpy(&x, element + sizeof(T) * size_t(c), sizeof(T));
    return x;
  }

  // Component c of an element as a double; normalized integers map to [0, 1] or [-1, 1]
  // (glTF 2.0 normalized accessors; signed values clamped at -1).
  static double component(const View& v, size_t element, int c) {
    const unsigned char* p = v.data + element * v.stride;
    switch (v.componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return v.normalized ? std::max(load<int8_t>(p, c) / 127.0, -1.0) : load<int8_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return v.normalized ? load<uint8_t>(p, c) / 255.0 : load<uint8_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        return v.normalized ? std::max(load<int16_t>(p, c) / 32767.0, -1.0) : load<int16_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return v.normalized ? load<uint16_t>(p, c) / 65535.0 : load<uint16_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_INT:
        return load<int32_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return load<uint32_t>(p, c);
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return load<float>(p, c);
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return load<double>(p, c);
    }
    return 0;
  }

  View attribute(const tinygltf::Primitive& prim, const char* name, int components,
                 const std::string& where, size_t expectedCount) const {
    View v = accessorView(prim.attributes.at(name), where + " " + name);
    if (v.components != components)
      fail(where + " " + name + ": expected " + std::to_string(components) + " components, got " +
           std::to_string(v.components));
    if (expectedCount != SIZE_MAX && v.count != expectedCount)
      fail(where + " " + name + ": " + std::to_string(v.count) + " elements for " +
           std::to_string(expectedCount) + " positions");
    return v;
  }

  void addPrimitive(const Instance& inst, size_t p) {
    const tinygltf::Primitive& prim = model_.meshes[inst.mesh].primitives[p];
    std::string where = "mesh " + std::to_string(inst.mesh) + " primitive " + std::to_string(p);
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) fail(where + ": no POSITION attribute");
    View positions = attribute(prim, "POSITION", 3, where, SIZE_MAX);
    size_t cornerCount = positions.count;
    View indices;
    if (prim.indices >= 0) {
      indices = accessorView(prim.indices, where + " indices");
      if (indices.components != 1) fail(where + " indices: not a SCALAR accessor");
      if (indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
          indices.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE)
        fail(where + " indices: component type must be an integer type");
      cornerCount = indices.count;
    }
    if (cornerCount % 3 != 0)
      fail(where + ": " + std::to_string(cornerCount) + " corners is not a multiple of 3");
    if (soup_.corners.size() + cornerCount > cornerLimit_ ||
        soup_.positions.size() + positions.count > cornerLimit_)
      fail(where + ": more than " + std::to_string(cornerLimit_) +
           " corners in all (the reader's limit for this file's " +
           "buffer size; node instancing multiplies meshes)");

    uint32_t base = static_cast<uint32_t>(soup_.positions.size());
    for (size_t i = 0; i < positions.count; ++i) {
      Vec3d v{component(positions, i, 0), component(positions, i, 1), component(positions, i, 2)};
      if (!isFinite(v))
        throw InvalidInput(source_ + ": " + where + " POSITION " + std::to_string(i) +
                           ": non-finite coordinate");
      soup_.positions.push_back(transformPoint(inst.transform, v));
    }
    if (keepNormals_) {
      View normals = attribute(prim, "NORMAL", 3, where, positions.count);
      for (size_t i = 0; i < normals.count; ++i) {
        Vec3d n{component(normals, i, 0), component(normals, i, 1), component(normals, i, 2)};
        soup_.normals.push_back(transformNormal(inst.transform, n));
      }
    }
    if (keepTexcoords_) {
      View uv = attribute(prim, "TEXCOORD_0", 2, where, positions.count);
      for (size_t i = 0; i < uv.count; ++i) {
        Vec2d t{component(uv, i, 0), component(uv, i, 1)};
        if (!std::isfinite(t.x) || !std::isfinite(t.y))
          throw InvalidInput(source_ + ": " + where + " TEXCOORD_0 " + std::to_string(i) +
                             ": non-finite texture coordinate");
        soup_.texcoords.push_back(t);
      }
    }
    // A mirroring transform turns the winding around; swapping two corners keeps the faces
    // facing the way the file meant.
    bool flip = determinant3(inst.transform) < 0;
    for (size_t t = 0; t < cornerCount; t += 3) {
      uint32_t tri[3];
      for (int k = 0; k < 3; ++k) {
        double index = indices.data ? component(indices, t + k, 0) : double(t + k);
        if (index < 0 || index >= double(positions.count))
          throw InvalidInput(source_ + ": " + where + " triangle " + std::to_string(t / 3) +
                             ": vertex index " + std::to_string(int64_t(index)) +
                             " out of range (" + std::to_string(positions.count) + " vertices)");
        tri[k] = base + static_cast<uint32_t>(index);
      }
      if (flip) std::swap(tri[1], tri[2]);
      soup_.addFace({tri[0], tri[1], tri[2]});
    }
  }

  const tinygltf::Model& model_;
  const std::string& source_;
  std::vector<Instance> instances_;
  std::vector<bool> visited_;
  uint64_t cornerLimit_ = 0;
  bool keepNormals_ = false;
  bool keepTexcoords_ = false;
  PolygonSoup soup_;
};

std::string directoryOf(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

}  // namespace

PolygonSoup parseGltf(std::string_view bytes, const std::string& source, bool binary) {
  if (bytes.empty()) throw IoError(source + ": empty file");
  if (bytes.size() > 0xffffffffu) throw IoError(source + ": larger than 4 GiB");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skipImage, nullptr);
  loader.SetFsCallbacks({&fileExists, &expandPath, &readWholeFile, &writeWholeFile, nullptr});
  tinygltf::Model model;
  std::string err;
  std::string warn;
  std::string baseDir = directoryOf(source);
  bool ok = binary ? loader.LoadBinaryFromMemory(
                         &model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                         static_cast<unsigned int>(bytes.size()), baseDir)
                   : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                                static_cast<unsigned int>(bytes.size()), baseDir);
  if (!ok) {
    std::string what = err.empty() ? std::string("tinygltf failed without a message") : err;
    if (!warn.empty()) what += "; warnings: " + warn;
    throw IoError(source + ": glTF: " + oneLine(what));
  }
  return GltfConverter(model, source).convert();
}

PolygonSoup readGltf(const std::string& path) {
  std::string bytes = io::readFileBytes(path);
  // A .glb starts with the magic "glTF"; the bytes decide, not the name.
  bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  return parseGltf(bytes, path, binary);
}

}  // namespace rectatlas::core
