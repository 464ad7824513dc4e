// libFuzzer target: parseGltf on arbitrary bytes, as .glb when they start with the magic "glTF"
// and as JSON otherwise. Only rectatlas's typed exceptions are expected.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // A source in a directory of its own: external URIs resolve inside it, not next to the seeds.
  static const std::string kSource = "/nonexistent-fuzz-dir/fuzz.gltf";
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  try {
    rectatlas::core::parseGltf(bytes, kSource, binary);
  } catch (const rectatlas::core::IoError&) {
  } catch (const rectatlas::core::InvalidInput&) {
  }
  return 0;
}
