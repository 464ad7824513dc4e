// OBJ writer: v, vt and vn (when the mesh has them), polygon faces in the matching v, v/t, v//n
// or v/t/n form, and optionally an MTL file beside the OBJ. The text is built in one buffer and
// written with one call; numbers go through std::to_chars, so output does not depend on the locale.
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <string>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace {

class TextBuffer {
 public:
  explicit TextBuffer(int precision) : precision_(precision) {}

  TextBuffer& operator<<(std::string_view s) {
    text_.append(s);
    return *this;
  }
  TextBuffer& operator<<(char c) {
    text_.push_back(c);
    return *this;
  }
  // Coordinates: `precision` significant digits, or the shortest text that reads back to the
  // same double when precision <= 0.
  void number(double value) {
    char digits[64];
    auto result = precision_ > 0
                      ? std::to_chars(digits, digits + sizeof digits, value,
                                      std::chars_format::general, precision_)
                      : std::to_chars(digits, digits + sizeof digits, value);
    text_.append(digits, result.ptr);
  }
  // One element line: the tag ("v", "vt", "vn") and its coordinates.
  void element(std::string_view tag, std::initializer_list<double> values) {
    text_.append(tag);
    for (double value : values) {
      text_.push_back(' ');
      number(value);
    }
    text_.push_back('\n');
  }
  // 1-based OBJ index of a 0-based index.
  void index(uint32_t zeroBased) {
    char digits[16];
    auto result = std::to_chars(digits, digits + sizeof digits, uint64_t{zeroBased} + 1);
    text_.append(digits, result.ptr);
  }
  std::string& text() { return text_; }

 private:
  int precision_;
  std::string text_;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

void writeFile(const std::string& path, const std::string& text) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw IoError(path + ": cannot write: " + std::strerror(errno));
  if (std::fwrite(text.data(), 1, text.size(), file.get()) != text.size())
    throw IoError(path + ": cannot write: " + std::strerror(errno));
  // fclose flushes; a full disk shows up here.
  if (std::fclose(file.release()) != 0) throw IoError(path + ": cannot write: " + std::strerror(errno));
}

std::string siblingPath(const std::string& path, const std::string& name) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? name : path.substr(0, slash + 1) + name;
}

constexpr std::string_view kMaterialName = "rectatlas";

void writeMtl(const std::string& path, const ObjWriteOptions& options) {
  std::string text = "# written by rectatlas\nnewmtl ";
  text += kMaterialName;
  text += "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n";
  if (!options.diffuseMap.empty()) text += "map_Kd " + options.diffuseMap + "\n";
  if (!options.occlusionMap.empty()) text += "map_Ka " + options.occlusionMap + "\n";
  writeFile(path, text);
}

}  // namespace

void writeObj(const PolygonSoup& mesh, const std::string& path, const ObjWriteOptions& options) {
  mesh.validate();
  bool withTexcoords = !mesh.cornerTexcoords.empty();
  bool withNormals = !mesh.cornerNormals.empty();

  TextBuffer out(options.precision);
  // About 40 bytes per vertex line and 10 per corner: one allocation for typical meshes.
  out.text().reserve(40 * (mesh.positions.size() + mesh.texcoords.size() + mesh.normals.size()) +
                     10 * mesh.corners.size() + 256);
  out << "# written by rectatlas\n";
  if (!options.mtlName.empty()) {
    out << "mtllib " << options.mtlName << '\n';
  } else if (!mesh.materialLibrary.empty()) {
    out << "mtllib " << mesh.materialLibrary << '\n';
  }
  for (const Vec3d& v : mesh.positions) out.element("v", {v.x, v.y, v.z});
  if (withTexcoords)
    for (const Vec2d& t : mesh.texcoords) out.element("vt", {t.x, t.y});
  if (withNormals)
    for (const Vec3d& n : mesh.normals) out.element("vn", {n.x, n.y, n.z});

  // With an MTL file every face uses its one material; otherwise the mesh's own materials are
  // kept, a usemtl line wherever the material changes.
  bool ownMaterials = options.mtlName.empty() && !mesh.faceMaterials.empty();
  if (!options.mtlName.empty()) out << "usemtl " << kMaterialName << '\n';
  uint32_t currentMaterial = kInvalidIndex;
  for (uint32_t f = 0; f < mesh.faceCount(); ++f) {
    if (ownMaterials && mesh.faceMaterials[f] != currentMaterial) {
      currentMaterial = mesh.faceMaterials[f];
      const std::string& name = mesh.materialNames[currentMaterial];
      out << "usemtl";
      if (!name.empty()) out << ' ' << name;
      out << '\n';
    }
    out << 'f';
    for (uint32_t c = mesh.faceStart[f]; c < mesh.faceStart[f + 1]; ++c) {
      out << ' ';
      out.index(mesh.corners[c]);
      if (withTexcoords || withNormals) out << '/';
      if (withTexcoords) out.index(mesh.cornerTexcoords[c]);
      if (withNormals) {
        out << '/';
        out.index(mesh.cornerNormals[c]);
      }
    }
    out << '\n';
  }
  writeFile(path, out.text());
  if (!options.mtlName.empty()) writeMtl(siblingPath(path, options.mtlName), options);
}

}  // namespace rectatlas::core
