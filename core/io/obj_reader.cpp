// Wavefront OBJ reader: one pass over the whole file in memory, no per-line allocation.
//
// Statements are parsed token by token. A backslash right before a line end continues the
// statement on the next line; '\r' counts as blank, so CRLF files read like LF files. Messages
// name the line where the statement starts. Positive indices may refer forward (a vertex defined
// after the face); they are checked once the whole file is read, still with the face's line.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace {

// Statement keywords of the OBJ specification that carry nothing a polygon soup keeps
// (free-form geometry, display attributes, grouping). They are skipped rather than rejected so
// that a valid file never fails; anything else at the start of a statement is an error.
constexpr std::string_view kSkippedKeywords[] = {
    "vp",     "l",        "p",        "o",         "g",         "s",    "cstype", "deg",
    "bmat",   "step",     "curv",     "curv2",     "surf",      "parm", "trim",   "hole",
    "scrv",   "sp",       "end",      "con",       "mg",        "bevel", "c_interp",
    "d_interp", "lod",    "usemap",   "maplib",    "shadow_obj", "trace_obj", "ctech", "stech",
    "call",   "csh"};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Bytes that never occur in a text OBJ: C0 controls other than blanks and '\n', and DEL.
// Bytes >= 0x80 are allowed (UTF-8 names and comments).
bool isBinaryByte(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\r' && c != '\n' && c != '\f' && c != '\v') || c == 0x7f;
}

class ObjParser {
 public:
  ObjParser(std::string_view text, const std::string& source)
      : p_(text.data()), end_(text.data() + text.size()), source_(source) {
    soup_.source = source;
  }

  PolygonSoup parse() {
    if (p_ == end_) throw IoError(source_ + ": empty file");
    bool anyStatement = false;
    while (true) {
      skipBlanks();
      if (p_ == end_) break;
      statementLine_ = line_;
      if (*p_ == '\n') {
        ++p_;
        ++line_;
        continue;
      }
      if (*p_ == '#') {
        skipToLineEnd();
        continue;
      }
      anyStatement = true;
      std::string_view keyword = token();
      if (keyword == "v") {
        parseVertex();
      } else if (keyword == "vt") {
        parseTexcoord();
      } else if (keyword == "vn") {
        parseNormal();
      } else if (keyword == "f") {
        parseFace();
      } else if (keyword == "usemtl") {
        useMaterial(restOfLine());
      } else if (keyword == "mtllib") {
        std::string_view name = restOfLine();
        if (soup_.materialLibrary.empty()) soup_.materialLibrary = std::string(name);
      } else if (isSkippedKeyword(keyword)) {
        skipToLineEnd();
      } else {
        failIo(statementLine_, "unknown statement '" + io::printableToken(keyword) + "'");
      }
    }
    if (!anyStatement) throw IoError(source_ + ": empty file (no vertices and no faces)");
    if (soup_.faceCount() == 0)
      throw InvalidInput(source_ + ": no faces (" + std::to_string(soup_.positions.size()) +
                         " vertices)");
    checkForwardReferences();
    if (!faceHasTexcoords_) soup_.texcoords.clear();
    if (!faceHasNormals_) soup_.normals.clear();
    soup_.validate();
    return std::move(soup_);
  }

 private:
  [[noreturn]] void failIo(size_t line, const std::string& what) const {
    throw IoError(source_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void failInput(size_t line, const std::string& what) const {
    throw InvalidInput(source_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void failByte(unsigned char c) const {
    failIo(line_, "unexpected byte " + io::hexByte(c) + " (binary data in a text file?)");
  }

  static bool isSkippedKeyword(std::string_view keyword) {
    for (std::string_view k : kSkippedKeywords)
      if (k == keyword) return true;
    return false;
  }

  // Skips blanks and line continuations (a backslash directly before "\n" or "\r\n").
  void skipBlanks() {
    while (p_ != end_) {
      char c = *p_;
      if (isBlank(c)) {
        ++p_;
      } else if (c == '\\' && continuationAt(p_)) {
        p_ += (p_[1] == '\r') ? 3 : 2;
        ++line_;
      } else {
        return;
      }
    }
  }

  bool continuationAt(const char* q) const {
    if (q + 1 < end_ && q[1] == '\n') return true;
    return q + 2 < end_ && q[1] == '\r' && q[2] == '\n';
  }

  // True at the end of the statement: end of file, line end or a comment.
  bool atStatementEnd() {
    skipBlanks();
    return p_ == end_ || *p_ == '\n' || *p_ == '#';
  }

  // Consumes the rest of the physical line (comments, names of skipped statements), checking
  // every byte, and the '\n' itself.
  void skipToLineEnd() {
    while (p_ != end_) {
      unsigned char c = static_cast<unsigned char>(*p_);
      if (c == '\n') {
        ++p_;
        ++line_;
        return;
      }
      if (c == '\\' && continuationAt(p_)) {
        p_ += (p_[1] == '\r') ? 3 : 2;
        ++line_;
        continue;
      }
      if (isBinaryByte(c)) failByte(c);
      ++p_;
    }
  }

  // The next token: bytes up to a blank, a line end, a continuation or the end of the file.
  // Precondition: skipBlanks() was called and the cursor is not at a line end.
  std::string_view token() {
    const char* begin = p_;
    while (p_ != end_) {
      unsigned char c = static_cast<unsigned char>(*p_);
      if (isBlank(static_cast<char>(c)) || c == '\n') break;
      if (c == '\\' && continuationAt(p_)) break;
      if (isBinaryByte(c)) failByte(c);
      ++p_;
    }
    return {begin, static_cast<size_t>(p_ - begin)};
  }

  // Text of a name statement (usemtl, mtllib): up to a comment or the line end, trimmed.
  std::string_view restOfLine() {
    skipBlanks();
    const char* begin = p_;
    const char* last = p_;  // one past the last non-blank byte
    while (p_ != end_ && *p_ != '\n' && *p_ != '#') {
      unsigned char c = static_cast<unsigned char>(*p_);
      if (isBinaryByte(c)) failByte(c);
      ++p_;
      if (!isBlank(static_cast<char>(c))) last = p_;
    }
    std::string_view name(begin, static_cast<size_t>(last - begin));
    skipToLineEnd();
    return name;
  }

  void expectStatementEnd(const char* what) {
    if (!atStatementEnd())
      failIo(statementLine_, std::string("unexpected '") + io::printableToken(token()) +
                                 "' after " + what);
    skipToLineEnd();
  }

  // Parses one number token. A leading '+' is accepted (from_chars does not); values beyond the
  // double range become +-inf and are rejected by the caller as non-finite.
  double number(const char* what) {
    if (atStatementEnd())
      failIo(statementLine_, std::string("missing ") + what);
    std::string_view t = token();
    const char* b = t.data();
    const char* e = b + t.size();
    if (b != e && *b == '+' && b + 1 != e && b[1] != '-') ++b;
    double value = 0;
    auto [ptr, ec] = std::from_chars(b, e, value);
    if (ptr != e || ec == std::errc::invalid_argument)
      failIo(statementLine_, std::string("malformed number '") + io::printableToken(t) +
                                 "' for " + what);
    if (ec == std::errc::result_out_of_range) {
      // from_chars reports both overflow and underflow this way; strtod tells them apart.
      std::string copy(b, e);
      value = std::strtod(copy.c_str(), nullptr);
    }
    if (!std::isfinite(value))
      failInput(statementLine_, std::string("non-finite ") + what + " '" + io::printableToken(t) +
                                    "'");
    return value;
  }

  void parseVertex() {
    Vec3d v;
    v.x = number("x coordinate");
    v.y = number("y coordinate");
    v.z = number("z coordinate");
    // Optional w, or r g b vertex colours: read and checked, not kept.
    for (int extra = 0; extra < 4 && !atStatementEnd(); ++extra) number("vertex weight or colour");
    expectStatementEnd("the vertex coordinates");
    soup_.positions.push_back(v);
  }

  void parseTexcoord() {
    Vec2d t;
    t.x = number("texture coordinate u");
    if (!atStatementEnd()) t.y = number("texture coordinate v");
    if (!atStatementEnd()) number("texture coordinate w");
    expectStatementEnd("the texture coordinates");
    soup_.texcoords.push_back(t);
  }

  void parseNormal() {
    Vec3d n;
    n.x = number("normal x");
    n.y = number("normal y");
    n.z = number("normal z");
    expectStatementEnd("the normal");
    soup_.normals.push_back(n);
  }

  // Resolves one 1-based or negative (relative) OBJ index against the count defined so far.
  // A positive index past the count is kept and checked at the end (forward reference).
  uint32_t resolveIndex(std::string_view digits, size_t countSoFar, const char* kind,
                        std::string_view corner, bool& forward) {
    int64_t i = 0;
    auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
    if (digits.empty() || ptr != digits.data() + digits.size() || ec == std::errc::invalid_argument)
      failIo(statementLine_, "malformed face corner '" + io::printableToken(corner) + "'");
    constexpr int64_t kLargest = int64_t{kInvalidIndex} - 1;
    if (ec == std::errc::result_out_of_range || i > kLargest || i < -kLargest)
      failInput(statementLine_, std::string(kind) + " index '" + io::printableToken(digits) +
                                    "' out of range");
    if (i == 0)
      failInput(statementLine_,
                std::string(kind) + " index 0 in '" + io::printableToken(corner) +
                    "' (OBJ indices start at 1)");
    if (i > 0) {
      if (static_cast<size_t>(i) > countSoFar) forward = true;
      return static_cast<uint32_t>(i - 1);
    }
    if (static_cast<size_t>(-i) > countSoFar)
      failInput(statementLine_, "relative " + std::string(kind) + " index " + std::to_string(i) +
                                    " goes before the first " + kind + " (" +
                                    std::to_string(countSoFar) + " so far)");
    return static_cast<uint32_t>(static_cast<int64_t>(countSoFar) + i);
  }

  void parseFace() {
    uint32_t degree = 0;
    bool cornerHasT = false;
    bool cornerHasN = false;
    bool forward = false;
    while (!atStatementEnd()) {
      if (degree == kMaxFaceDegree)
        failInput(statementLine_, "face has more than " + std::to_string(kMaxFaceDegree) +
                                      " corners (the limit is kMaxFaceDegree = " +
                                      std::to_string(kMaxFaceDegree) + ")");
      std::string_view corner = token();
      size_t slash1 = corner.find('/');
      std::string_view vPart = corner.substr(0, slash1);
      std::string_view tPart;
      std::string_view nPart;
      bool hasT = false;
      bool hasN = false;
      if (slash1 != std::string_view::npos) {
        std::string_view rest = corner.substr(slash1 + 1);
        size_t slash2 = rest.find('/');
        tPart = rest.substr(0, slash2);
        hasT = !tPart.empty();
        if (slash2 != std::string_view::npos) {
          nPart = rest.substr(slash2 + 1);
          hasN = true;
          if (nPart.empty() || nPart.find('/') != std::string_view::npos)
            failIo(statementLine_, "malformed face corner '" + io::printableToken(corner) + "'");
        } else if (!hasT) {
          failIo(statementLine_, "malformed face corner '" + io::printableToken(corner) + "'");
        }
      }
      if (vPart.empty())
        failIo(statementLine_, "malformed face corner '" + io::printableToken(corner) + "'");
      if (degree == 0) {
        cornerHasT = hasT;
        cornerHasN = hasN;
      } else if (hasT != cornerHasT || hasN != cornerHasN) {
        failIo(statementLine_, "face corner '" + io::printableToken(corner) +
                                   "' uses another index form than the face's first corner");
      }
      soup_.corners.push_back(
          resolveIndex(vPart, soup_.positions.size(), "vertex", corner, forward));
      if (hasT)
        soup_.cornerTexcoords.push_back(
            resolveIndex(tPart, soup_.texcoords.size(), "texcoord", corner, forward));
      if (hasN)
        soup_.cornerNormals.push_back(
            resolveIndex(nPart, soup_.normals.size(), "normal", corner, forward));
      ++degree;
    }
    if (degree == 0) failIo(statementLine_, "face with no vertex indices");
    if (degree < 3)
      failInput(statementLine_, "face has " + std::to_string(degree) + (degree == 1 ? " vertex" : " vertices") +
                                    "; a face needs at least 3");
    skipToLineEnd();
    checkFaceForm(cornerHasT, cornerHasN);
    uint32_t face = soup_.faceCount();
    if (soup_.corners.size() > kInvalidIndex - 1)
      failInput(statementLine_, "too many face corners for 32-bit indices");
    soup_.faceStart.push_back(static_cast<uint32_t>(soup_.corners.size()));
    if (currentMaterial_ != kInvalidIndex) soup_.faceMaterials.push_back(currentMaterial_);
    if (forward) forwardFaces_.emplace_back(face, statementLine_);
  }

  // Texture and normal indices are all-or-nothing over the file: a mesh cannot have UVs on
  // some faces only.
  void checkFaceForm(bool hasT, bool hasN) {
    if (firstFaceLine_ == 0) {
      firstFaceLine_ = statementLine_;
      faceHasTexcoords_ = hasT;
      faceHasNormals_ = hasN;
      return;
    }
    auto mismatch = [&](bool has, const char* what) {
      failIo(statementLine_, std::string("face ") + (has ? "has " : "has no ") + what +
                                 " indices, but the face on line " +
                                 std::to_string(firstFaceLine_) + (has ? " has none" : " has") +
                                 " (every face must have them, or none)");
    };
    if (hasT != faceHasTexcoords_) mismatch(hasT, "texture coordinate");
    if (hasN != faceHasNormals_) mismatch(hasN, "normal");
  }

  // Material names index materialNames; faces before the first usemtl get the material with the
  // empty name, which stands for "no material given".
  void useMaterial(std::string_view name) {
    if (currentMaterial_ == kInvalidIndex && soup_.faceCount() > 0) {
      materialIds_.emplace(std::string(), 0);
      soup_.materialNames.emplace_back();
      soup_.faceMaterials.assign(soup_.faceCount(), 0);
    }
    auto [it, inserted] =
        materialIds_.emplace(std::string(name), static_cast<uint32_t>(soup_.materialNames.size()));
    if (inserted) soup_.materialNames.emplace_back(name);
    currentMaterial_ = it->second;
  }

  static std::string plural(std::string_view kind) {
    return kind == "vertex" ? std::string("vertices") : std::string(kind) + "s";
  }

  void checkForwardReferences() const {
    for (const auto& forward : forwardFaces_) {
      uint32_t face = forward.first;
      size_t line = forward.second;  // a plain variable: lambdas cannot capture bindings in C++20
      for (uint32_t c = soup_.faceStart[face]; c < soup_.faceStart[face + 1]; ++c) {
        auto check = [&](const std::vector<uint32_t>& indices, size_t count, const char* kind) {
          if (!indices.empty() && indices[c] >= count)
            failInput(line, std::string(kind) + " index " + std::to_string(indices[c] + 1) +
                                " out of range (the file has " + std::to_string(count) + " " +
                                (count == 1 ? std::string(kind) : plural(kind)) + ")");
        };
        check(soup_.corners, soup_.positions.size(), "vertex");
        check(soup_.cornerTexcoords, soup_.texcoords.size(), "texcoord");
        check(soup_.cornerNormals, soup_.normals.size(), "normal");
      }
    }
  }

  const char* p_;
  const char* end_;
  const std::string& source_;
  size_t line_ = 1;           // physical line of the cursor
  size_t statementLine_ = 1;  // line where the current statement starts
  PolygonSoup soup_;

  size_t firstFaceLine_ = 0;  // 0 until the first face
  bool faceHasTexcoords_ = false;
  bool faceHasNormals_ = false;
  uint32_t currentMaterial_ = kInvalidIndex;
  std::unordered_map<std::string, uint32_t> materialIds_;
  std::vector<std::pair<uint32_t, size_t>> forwardFaces_;  // (face, line) with forward indices
};

}  // namespace

PolygonSoup parseObj(std::string_view text, const std::string& source) {
  return ObjParser(text, source).parse();
}

PolygonSoup readObj(const std::string& path) { return parseObj(io::readFileBytes(path), path); }

}  // namespace rectatlas::core
