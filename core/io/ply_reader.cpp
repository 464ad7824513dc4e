// Stanford PLY reader (ascii, binary_little_endian, binary_big_endian).
//
// The header is parsed strictly, then every element is read in header order. Before anything is
// reserved, the counts the header announces are checked against the bytes that follow it (each
// element needs at least its fixed-size properties, or two characters per value in ascii), so a
// header that lies cannot make the reader allocate or loop beyond the file's size.
// Element numbers in messages are 0-based, like the vertex indices a PLY face refers to.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct TypeName {
  std::string_view name;
  PlyType type;
};
constexpr TypeName kTypeNames[] = {
    {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
    {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
    {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
    {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
    {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
    {"float64", PlyType::kFloat64}};

size_t typeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

bool isIntegerType(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

// What a property means to the reader; everything else is skipped.
enum class Role { kSkip, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kFaceIndices };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the item type for a list
  bool isList = false;
  PlyType countType = PlyType::kUint8;
  Role role = Role::kSkip;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  size_t line = 0;
};

enum class Format { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

bool isBinaryByte(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\r' && c != '\n' && c != '\f' && c != '\v') || c == 0x7f;
}

template <typename T>
T loadScalar(const char* p, bool swap) {
  T value;
  if constexpr (sizeof(T) == 1) {
    std::memcpy(&value, p, 1);
  } else {
    using U = std::conditional_t<sizeof(T) == 2, uint16_t,
                                 std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
    U bits;
    std::memcpy(&bits, p, sizeof bits);
    if (swap) {
      if constexpr (sizeof(T) == 2) bits = __builtin_bswap16(bits);
      if constexpr (sizeof(T) == 4) bits = __builtin_bswap32(bits);
      if constexpr (sizeof(T) == 8) bits = __builtin_bswap64(bits);
    }
    value = std::bit_cast<T>(bits);
  }
  return value;
}

class PlyParser {
 public:
  PlyParser(std::string_view bytes, const std::string& source)
      : bytes_(bytes), source_(source) {
    soup_.source = source;
  }

  PolygonSoup parse() {
    if (bytes_.empty()) throw IoError(source_ + ": empty file");
    parseHeader();
    checkCountsAgainstSize();
    for (size_t e = 0; e < elements_.size(); ++e) readElement(elements_[e]);
    if (soup_.faceCount() == 0) throw InvalidInput(source_ + ": no faces");
    if (hasNormals_) soup_.cornerNormals = soup_.corners;
    if (hasTexcoords_) soup_.cornerTexcoords = soup_.corners;
    soup_.validate();
    return std::move(soup_);
  }

 private:
  // ---- messages ----
  [[noreturn]] void failHeader(size_t line, const std::string& what) const {
    throw IoError(source_ + ":" + std::to_string(line) + ": " + what);
  }
  std::string where(const PlyElement& e, uint64_t i) const {
    std::string at = source_ + ":";
    if (format_ == Format::kAscii) at += std::to_string(line_) + ":";
    return at + " element '" + e.name + "' " + std::to_string(i) + ": ";
  }
  [[noreturn]] void failElement(const PlyElement& e, uint64_t i, const std::string& what) const {
    throw IoError(where(e, i) + what);
  }
  [[noreturn]] void failElementInput(const PlyElement& e, uint64_t i,
                                     const std::string& what) const {
    throw InvalidInput(where(e, i) + what);
  }
  [[noreturn]] void failTruncated(const PlyElement& e, uint64_t i) const {
    throw IoError(source_ + ": truncated: " + e.name + " " + std::to_string(i) + " of " +
                  std::to_string(e.count) + " ends past the end of the file");
  }

  // ---- header ----
  static std::vector<std::string_view> words(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > start) out.push_back(line.substr(start, i - start));
    }
    return out;
  }

  bool parseType(std::string_view word, PlyType& type) const {
    for (const TypeName& t : kTypeNames)
      if (t.name == word) {
        type = t.type;
        return true;
      }
    return false;
  }

  void parseHeader() {
    size_t pos = 0;
    size_t line = 0;
    bool sawFormat = false;
    while (true) {
      ++line;
      size_t newline = bytes_.find('\n', pos);
      if (newline == std::string_view::npos)
        failHeader(line, line == 1 ? "not a PLY file (the first line must be 'ply')"
                                   : "truncated header (no end_header line)");
      std::string_view text = bytes_.substr(pos, newline - pos);
      pos = newline + 1;
      if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
      if (line == 1) {
        if (text != "ply") failHeader(1, "not a PLY file (the first line must be 'ply')");
        continue;
      }
      for (char c : text)
        if (isBinaryByte(static_cast<unsigned char>(c)))
          failHeader(line, "unexpected byte " + io::hexByte(static_cast<unsigned char>(c)) +
                               " in the header (binary data in a text header?)");
      std::vector<std::string_view> w = words(text);
      if (w.empty()) continue;
      if (w[0] == "comment" || w[0] == "obj_info") continue;
      if (w[0] == "format") {
        if (sawFormat) failHeader(line, "second format line");
        if (w.size() != 3) failHeader(line, "format line must be 'format TYPE 1.0'");
        if (w[1] == "ascii") {
          format_ = Format::kAscii;
        } else if (w[1] == "binary_little_endian") {
          format_ = Format::kBinaryLittleEndian;
        } else if (w[1] == "binary_big_endian") {
          format_ = Format::kBinaryBigEndian;
        } else {
          failHeader(line, "unknown format '" + io::printableToken(w[1]) + "'");
        }
        if (w[2] != "1.0") failHeader(line, "unsupported version '" + io::printableToken(w[2]) + "'");
        sawFormat = true;
        continue;
      }
      if (!sawFormat && w[0] != "end_header") failHeader(line, "the format line must come first");
      if (w[0] == "element") {
        parseElementLine(w, line);
      } else if (w[0] == "property") {
        parsePropertyLine(w, line);
      } else if (w[0] == "end_header") {
        if (w.size() != 1) failHeader(line, "unexpected text after end_header");
        if (!sawFormat) failHeader(line, "no format line");
        break;
      } else {
        failHeader(line, "unknown header line '" + io::printableToken(w[0]) + "'");
      }
    }
    body_ = bytes_.substr(pos);
    line_ = line + 1;
    finishHeader();
  }

  void parseElementLine(const std::vector<std::string_view>& w, size_t line) {
    if (w.size() != 3) failHeader(line, "element line must be 'element NAME COUNT'");
    PlyElement e;
    e.name = std::string(w[1]);
    e.line = line;
    auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
    if (ec != std::errc() || ptr != w[2].data() + w[2].size())
      failHeader(line, "malformed element count '" + io::printableToken(w[2]) + "'");
    for (const PlyElement& other : elements_)
      if (other.name == e.name) failHeader(line, "second element '" + e.name + "'");
    elements_.push_back(std::move(e));
  }

  void parsePropertyLine(const std::vector<std::string_view>& w, size_t line) {
    if (elements_.empty()) failHeader(line, "property before any element");
    PlyProperty p;
    if (w.size() >= 2 && w[1] == "list") {
      if (w.size() != 5) failHeader(line, "list property must be 'property list COUNT_T ITEM_T NAME'");
      if (!parseType(w[2], p.countType))
        failHeader(line, "unknown type '" + io::printableToken(w[2]) + "'");
      if (!isIntegerType(p.countType))
        failHeader(line, "list count type '" + std::string(w[2]) + "' must be an integer type");
      if (!parseType(w[3], p.type)) failHeader(line, "unknown type '" + io::printableToken(w[3]) + "'");
      p.isList = true;
      p.name = std::string(w[4]);
    } else {
      if (w.size() != 3) failHeader(line, "property line must be 'property TYPE NAME'");
      if (!parseType(w[1], p.type)) failHeader(line, "unknown type '" + io::printableToken(w[1]) + "'");
      p.name = std::string(w[2]);
    }
    PlyElement& e = elements_.back();
    for (const PlyProperty& other : e.properties)
      if (other.name == p.name)
        failHeader(line, "second property '" + p.name + "' in element '" + e.name + "'");
    p.role = roleOf(e.name, p.name);
    if (p.role == Role::kFaceIndices) {
      if (!p.isList) failHeader(line, "face property '" + p.name + "' must be a list");
      if (!isIntegerType(p.type))
        failHeader(line, "list index type of '" + p.name + "' must be an integer type");
    } else if (p.role != Role::kSkip && p.isList) {
      failHeader(line, "vertex property '" + p.name + "' must not be a list");
    }
    e.properties.push_back(std::move(p));
  }

  static Role roleOf(std::string_view element, std::string_view name) {
    if (element == "vertex") {
      if (name == "x") return Role::kX;
      if (name == "y") return Role::kY;
      if (name == "z") return Role::kZ;
      if (name == "nx") return Role::kNx;
      if (name == "ny") return Role::kNy;
      if (name == "nz") return Role::kNz;
      if (name == "s" || name == "u" || name == "texture_u" || name == "texture_s") return Role::kU;
      if (name == "t" || name == "v" || name == "texture_v" || name == "texture_t") return Role::kV;
    } else if (element == "face") {
      if (name == "vertex_indices" || name == "vertex_index") return Role::kFaceIndices;
    }
    return Role::kSkip;
  }

  // Decides which attributes are kept; a second texture-coordinate spelling is skipped.
  void finishHeader() {
    const PlyElement* vertex = nullptr;
    const PlyElement* face = nullptr;
    for (PlyElement& e : elements_) {
      bool seen[10] = {};
      for (PlyProperty& p : e.properties) {
        int r = static_cast<int>(p.role);
        if (seen[r]) p.role = Role::kSkip;  // e.g. both s/t and u/v: keep the first
        seen[r] = true;
      }
      if (e.name == "vertex") {
        vertex = &e;
        if (!seen[static_cast<int>(Role::kX)] || !seen[static_cast<int>(Role::kY)] ||
            !seen[static_cast<int>(Role::kZ)])
          failHeader(e.line, "element 'vertex' needs x, y and z properties");
        hasNormals_ = seen[static_cast<int>(Role::kNx)] && seen[static_cast<int>(Role::kNy)] &&
                      seen[static_cast<int>(Role::kNz)];
        hasTexcoords_ = seen[static_cast<int>(Role::kU)] && seen[static_cast<int>(Role::kV)];
        vertexCount_ = e.count;
      } else if (e.name == "face") {
        face = &e;
        if (!seen[static_cast<int>(Role::kFaceIndices)])
          failHeader(e.line, "element 'face' has no 'vertex_indices' list property");
      }
    }
    if (vertex == nullptr) throw IoError(source_ + ": no 'vertex' element");
    if (face == nullptr) throw InvalidInput(source_ + ": no faces (no 'face' element)");
  }

  // Smallest number of bytes one element can take in the body.
  size_t minimumBytes(const PlyElement& e) const {
    size_t bytes = 0;
    for (const PlyProperty& p : e.properties)
      bytes += format_ == Format::kAscii ? 2 : typeSize(p.isList ? p.countType : p.type);
    return bytes;
  }

  // Rejects counts the remaining bytes cannot hold, before anything is reserved. The running
  // total catches a header whose every count is plausible alone but not together.
  void checkCountsAgainstSize() const {
    // In ascii the last value needs no separator after it.
    uint64_t available = body_.size() + (format_ == Format::kAscii ? 1 : 0);
    for (const PlyElement& e : elements_) {
      uint64_t each = minimumBytes(e);
      if (each == 0 || e.count == 0) continue;
      if (e.count > available / each)
        throw IoError(source_ + ":" + std::to_string(e.line) + ": element '" + e.name +
                      "' announces " + std::to_string(e.count) + " elements, but the " +
                      std::to_string(body_.size()) + " bytes after the header hold at most " +
                      std::to_string(available / each));
      available -= e.count * each;
      if ((e.name == "vertex" || e.name == "face") && e.count > kInvalidIndex - 1)
        throw IoError(source_ + ":" + std::to_string(e.line) + ": too many " + e.name +
                      " elements for 32-bit indices");
    }
  }

  // ---- body ----
  void readElement(const PlyElement& e) {
    if (e.properties.empty()) return;  // takes no bytes, however large the count
    bool isVertex = e.name == "vertex";
    bool isFace = e.name == "face";
    if (isVertex) {
      soup_.positions.reserve(e.count);
      if (hasNormals_) soup_.normals.reserve(e.count);
      if (hasTexcoords_) soup_.texcoords.reserve(e.count);
    }
    if (isFace) {
      soup_.faceStart.reserve(e.count + 1);
      soup_.corners.reserve(e.count * 3);
    }
    if (format_ != Format::kAscii && !isVertex && !isFace && fixedSize(e)) {
      // The header check assumed the minimum size of earlier elements; their lists may have
      // taken more, so what is left is checked again.
      size_t size = minimumBytes(e);
      uint64_t fit = (body_.size() - cursor_) / size;
      if (e.count > fit) failTruncated(e, fit);
      cursor_ += e.count * size;
      return;
    }
    for (uint64_t i = 0; i < e.count; ++i) {
      double values[10] = {};
      for (const PlyProperty& p : e.properties) {
        if (p.isList) {
          readList(e, i, p);
        } else if (p.role == Role::kSkip) {
          skipScalar(e, i, p);
        } else {
          values[static_cast<int>(p.role)] = readDouble(e, i, p);
        }
      }
      if (isVertex) storeVertex(e, i, values);
    }
  }

  static bool fixedSize(const PlyElement& e) {
    for (const PlyProperty& p : e.properties)
      if (p.isList) return false;
    return true;
  }

  void storeVertex(const PlyElement& e, uint64_t i, const double* values) {
    auto finite = [&](double a, double b, double c, const char* what) {
      if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c))
        failElementInput(e, i, std::string("non-finite ") + what + " (" + std::to_string(a) +
                                   ", " + std::to_string(b) + ", " + std::to_string(c) + ")");
    };
    Vec3d position{values[static_cast<int>(Role::kX)], values[static_cast<int>(Role::kY)],
                   values[static_cast<int>(Role::kZ)]};
    finite(position.x, position.y, position.z, "coordinate");
    soup_.positions.push_back(position);
    if (hasNormals_) {
      Vec3d n{values[static_cast<int>(Role::kNx)], values[static_cast<int>(Role::kNy)],
              values[static_cast<int>(Role::kNz)]};
      finite(n.x, n.y, n.z, "normal");
      soup_.normals.push_back(n);
    }
    if (hasTexcoords_) {
      Vec2d t{values[static_cast<int>(Role::kU)], values[static_cast<int>(Role::kV)]};
      finite(t.x, t.y, 0.0, "texture coordinate");
      soup_.texcoords.push_back(t);
    }
  }

  void readList(const PlyElement& e, uint64_t i, const PlyProperty& p) {
    int64_t n = readInteger(e, i, p.countType, p.name);
    if (n < 0) failElement(e, i, "negative list length " + std::to_string(n) + " of '" + p.name + "'");
    if (p.role == Role::kFaceIndices) {
      if (n == 0) failElementInput(e, i, "face with no vertex indices");
      if (n < 3)
        failElementInput(e, i, "face has " + std::to_string(n) + (n == 1 ? " vertex" : " vertices") +
                                   "; a face needs at least 3");
      if (n > static_cast<int64_t>(kMaxFaceDegree))
        failElementInput(e, i, "face has " + std::to_string(n) +
                                   " corners, more than the limit of " +
                                   std::to_string(kMaxFaceDegree) + " (kMaxFaceDegree)");
    }
    size_t itemBytes = format_ == Format::kAscii ? 2 : typeSize(p.type);
    // All n items must fit in what is left (the last ascii value needs no separator).
    uint64_t left = format_ == Format::kAscii ? body_.size() - cursor_ + 1 : body_.size() - cursor_;
    if (static_cast<uint64_t>(n) > left / itemBytes) failTruncated(e, i);
    if (p.role != Role::kFaceIndices) {
      if (format_ == Format::kAscii) {
        for (int64_t k = 0; k < n; ++k) asciiToken(e, i);
      } else {
        cursor_ += static_cast<size_t>(n) * itemBytes;
      }
      return;
    }
    for (int64_t k = 0; k < n; ++k) {
      int64_t v = readInteger(e, i, p.type, p.name);
      if (v < 0 || static_cast<uint64_t>(v) >= vertexCount_)
        failElementInput(e, i, "vertex index " + std::to_string(v) + " out of range (the file has " +
                                   std::to_string(vertexCount_) + " vertices)");
      soup_.corners.push_back(static_cast<uint32_t>(v));
    }
    if (soup_.corners.size() > kInvalidIndex - 1)
      failElementInput(e, i, "too many face corners for 32-bit indices");
    soup_.faceStart.push_back(static_cast<uint32_t>(soup_.corners.size()));
  }

  // Binary: the bytes of one value, or a truncation error.
  const char* take(const PlyElement& e, uint64_t i, size_t size) {
    if (body_.size() - cursor_ < size) failTruncated(e, i);
    const char* p = body_.data() + cursor_;
    cursor_ += size;
    return p;
  }

  bool swap() const {
    bool little = format_ == Format::kBinaryLittleEndian;
    return little != (std::endian::native == std::endian::little);
  }

  int64_t readInteger(const PlyElement& e, uint64_t i, PlyType type, const std::string& name) {
    if (format_ == Format::kAscii) return asciiInteger(e, i, type, name);
    const char* p = take(e, i, typeSize(type));
    bool s = swap();
    switch (type) {
      case PlyType::kInt8: return loadScalar<int8_t>(p, s);
      case PlyType::kUint8: return loadScalar<uint8_t>(p, s);
      case PlyType::kInt16: return loadScalar<int16_t>(p, s);
      case PlyType::kUint16: return loadScalar<uint16_t>(p, s);
      case PlyType::kInt32: return loadScalar<int32_t>(p, s);
      case PlyType::kUint32: return loadScalar<uint32_t>(p, s);
      case PlyType::kFloat32:
      case PlyType::kFloat64: break;  // excluded by the header checks
    }
    failElement(e, i, "property '" + name + "' is not an integer");
  }

  double readDouble(const PlyElement& e, uint64_t i, const PlyProperty& p) {
    if (format_ == Format::kAscii) {
      if (isIntegerType(p.type)) return static_cast<double>(asciiInteger(e, i, p.type, p.name));
      return asciiDouble(e, i, p.name);
    }
    if (isIntegerType(p.type)) return static_cast<double>(readInteger(e, i, p.type, p.name));
    const char* bytes = take(e, i, typeSize(p.type));
    if (p.type == PlyType::kFloat32) return loadScalar<float>(bytes, swap());
    return loadScalar<double>(bytes, swap());
  }

  void skipScalar(const PlyElement& e, uint64_t i, const PlyProperty& p) {
    if (format_ == Format::kAscii) {
      asciiToken(e, i);
    } else {
      take(e, i, typeSize(p.type));
    }
  }

  // ---- ascii body ----
  std::string_view asciiToken(const PlyElement& e, uint64_t i) {
    while (cursor_ < body_.size()) {
      char c = body_[cursor_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
        break;
      }
      ++cursor_;
    }
    if (cursor_ == body_.size()) failTruncated(e, i);
    size_t start = cursor_;
    while (cursor_ < body_.size()) {
      unsigned char c = static_cast<unsigned char>(body_[cursor_]);
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') break;
      if (isBinaryByte(c))
        failElement(e, i, "unexpected byte " + io::hexByte(c) + " (binary data in a text file?)");
      ++cursor_;
    }
    return body_.substr(start, cursor_ - start);
  }

  int64_t asciiInteger(const PlyElement& e, uint64_t i, PlyType type, const std::string& name) {
    std::string_view t = asciiToken(e, i);
    int64_t value = 0;
    auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || ptr != t.data() + t.size())
      failElement(e, i, "malformed integer '" + io::printableToken(t) + "' for '" + name + "'");
    int64_t lo = 0;
    int64_t hi = 0;
    switch (type) {
      case PlyType::kInt8: lo = INT8_MIN, hi = INT8_MAX; break;
      case PlyType::kUint8: lo = 0, hi = UINT8_MAX; break;
      case PlyType::kInt16: lo = INT16_MIN, hi = INT16_MAX; break;
      case PlyType::kUint16: lo = 0, hi = UINT16_MAX; break;
      case PlyType::kInt32: lo = INT32_MIN, hi = INT32_MAX; break;
      default: lo = 0, hi = UINT32_MAX; break;
    }
    if (value < lo || value > hi)
      failElement(e, i, "value " + std::to_string(value) + " of '" + name + "' does not fit its type");
    return value;
  }

  double asciiDouble(const PlyElement& e, uint64_t i, const std::string& name) {
    std::string_view t = asciiToken(e, i);
    const char* b = t.data();
    const char* end = b + t.size();
    if (b != end && *b == '+' && b + 1 != end && b[1] != '-') ++b;
    double value = 0;
    auto [ptr, ec] = std::from_chars(b, end, value);
    if (ptr != end || ec == std::errc::invalid_argument)
      failElement(e, i, "malformed number '" + io::printableToken(t) + "' for '" + name + "'");
    if (ec == std::errc::result_out_of_range) {
      std::string copy(b, end);
      value = std::strtod(copy.c_str(), nullptr);  // tells overflow from underflow
    }
    return value;
  }

  std::string_view bytes_;
  const std::string& source_;
  std::vector<PlyElement> elements_;
  Format format_ = Format::kAscii;
  std::string_view body_;
  size_t cursor_ = 0;  // into body_
  size_t line_ = 0;    // ascii: line of the cursor
  uint64_t vertexCount_ = 0;
  bool hasNormals_ = false;
  bool hasTexcoords_ = false;
  PolygonSoup soup_;
};

}  // namespace

PolygonSoup parsePly(std::string_view bytes, const std::string& source) {
  return PlyParser(bytes, source).parse();
}

PolygonSoup readPly(const std::string& path) { return parsePly(io::readFileBytes(path), path); }

}  // namespace rectatlas::core
