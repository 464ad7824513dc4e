// libFuzzer target: parseObj on arbitrary bytes. Only rectatlas's typed exceptions are expected;
// anything else (another exception, a crash, a sanitizer report, a hang) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string kSource = "fuzz.obj";
  try {
    rectatlas::core::parseObj(std::string_view(reinterpret_cast<const char*>(data), size), kSource);
  } catch (const rectatlas::core::IoError&) {
  } catch (const rectatlas::core::InvalidInput&) {
  }
  return 0;
}
