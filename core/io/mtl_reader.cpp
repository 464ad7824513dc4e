// Wavefront MTL reader, only as far as the bake needs it (issue 5, texture transfer): each
// material's name (newmtl) and its base-colour texture (map_Kd) with the -clamp option. Every
// other statement (Kd, Ns, illum, other maps, PBR extensions) is skipped, so any valid file reads.
#include <string>
#include <string_view>
#include <vector>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view nextToken(std::string_view& s) {
  s = trim(s);
  size_t n = 0;
  while (n < s.size() && !isBlank(s[n])) ++n;
  std::string_view token = s.substr(0, n);
  s.remove_prefix(n);
  return token;
}

bool isNumber(std::string_view t) {
  if (t.empty()) return false;
  for (char c : t)
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')) return false;
  return true;
}

// The number of arguments of a texture-map option (MTL specification, "Options for texture map
// statements"); -o, -s and -t take one to three numbers, -1 stands for that.
int optionArguments(std::string_view option) {
  if (option == "-blendu" || option == "-blendv" || option == "-cc" || option == "-clamp" ||
      option == "-bm" || option == "-boost" || option == "-texres" || option == "-imfchan" ||
      option == "-type")
    return 1;
  if (option == "-mm") return 2;
  if (option == "-o" || option == "-s" || option == "-t") return -1;
  return 0;
}

}  // namespace

std::vector<MtlMaterial> parseMtl(std::string_view text, const std::string& source) {
  std::vector<MtlMaterial> materials;
  size_t lineNumber = 0;
  while (!text.empty()) {
    ++lineNumber;
    const size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const std::string_view keyword = nextToken(line);
    const auto fail = [&](const std::string& what) {
      throw IoError(source + ":" + std::to_string(lineNumber) + ": " + what);
    };
    if (keyword == "newmtl") {
      const std::string_view name = trim(line);
      if (name.empty()) fail("newmtl without a name");
      materials.push_back({std::string(name), {}, false});
    } else if (keyword == "map_Kd") {
      if (materials.empty()) fail("map_Kd before any newmtl");
      MtlMaterial& m = materials.back();
      // Options first, then the file name: the rest of the line (names may hold blanks).
      while (true) {
        std::string_view rest = trim(line);
        std::string_view probe = rest;
        const std::string_view option = nextToken(probe);
        if (option.empty() || option[0] != '-') break;
        const int count = optionArguments(option);
        if (count == 0) break;  // not an option: a file name starting with '-'
        line = probe;
        if (count < 0) {
          for (int k = 0; k < 3; ++k) {
            std::string_view ahead = line;
            if (!isNumber(nextToken(ahead))) break;
            line = ahead;
          }
        } else {
          for (int k = 0; k < count; ++k) {
            const std::string_view value = nextToken(line);
            if (value.empty()) fail("map_Kd option " + std::string(option) + " without its value");
            if (option == "-clamp") m.diffuseClamp = value == "on";
          }
        }
      }
      const std::string_view file = trim(line);
      if (file.empty()) fail("map_Kd without a file name");
      m.diffuseMap = std::string(file);
    }
  }
  return materials;
}

std::vector<MtlMaterial> readMtl(const std::string& path) { return parseMtl(io::readFileBytes(path), path); }

}  // namespace rectatlas::core
