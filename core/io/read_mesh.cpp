// readMesh: picks the reader by file extension; and the file helpers every reader shares.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "io_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {

namespace io {

namespace {

[[noreturn]] void cannotOpen(const std::string& path, int error) {
  throw IoError(path + ": cannot open: " + std::strerror(error));
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::string readFileBytes(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) cannotOpen(path, errno);
  // fopen succeeds on a directory on Linux; fstat tells it apart (and gives the size to read).
  struct stat info {};
  if (fstat(fileno(file.get()), &info) != 0) cannotOpen(path, errno);
  if (S_ISDIR(info.st_mode)) cannotOpen(path, EISDIR);
  std::string bytes;
  if (S_ISREG(info.st_mode)) {
    bytes.resize(static_cast<size_t>(info.st_size));
    size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), file.get());
    if (got != bytes.size()) {
      if (std::ferror(file.get())) throw IoError(path + ": read error: " + std::strerror(errno));
      bytes.resize(got);  // the file shrank while being read
    }
    return bytes;
  }
  // Pipes and character devices have no size: read in chunks, bounded so that /dev/zero cannot
  // exhaust memory.
  constexpr size_t kMaxStreamBytes = size_t{1} << 32;
  char chunk[1 << 16];
  while (size_t got = std::fread(chunk, 1, sizeof chunk, file.get())) {
    bytes.append(chunk, got);
    if (bytes.size() > kMaxStreamBytes)
      throw IoError(path + ": cannot open: stream larger than 4 GiB");
  }
  if (std::ferror(file.get())) throw IoError(path + ": read error: " + std::strerror(errno));
  return bytes;
}

std::string hexByte(unsigned char byte) {
  char text[5];
  std::snprintf(text, sizeof text, "0x%02x", byte);
  return text;
}

std::string printableToken(std::string_view token, size_t maxChars) {
  std::string out;
  for (size_t i = 0; i < token.size(); ++i) {
    if (out.size() >= maxChars) {
      out += "...";
      break;
    }
    unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char text[5];
      std::snprintf(text, sizeof text, "\\x%02x", c);
      out += text;
    }
  }
  return out;
}

}  // namespace io

PolygonSoup readMesh(const std::string& path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  std::string extension;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
    for (char c : std::string_view(path).substr(dot))
      extension += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  if (extension == ".obj") return readObj(path);
  if (extension == ".ply") return readPly(path);
  if (extension == ".gltf" || extension == ".glb") return readGltf(path);
  throw IoError(path + ": unknown mesh format '" + io::printableToken(extension) +
                "' (expected .obj, .ply, .gltf or .glb)");
}

}  // namespace rectatlas::core
