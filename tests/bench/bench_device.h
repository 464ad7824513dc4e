// The Vulkan device of the device-vs-CPU benchmarks of tests/bench (bench_dilation,
// bench_texel_samples): the first device render::createContext takes, or a printed reason.
#pragma once

#include <cstdio>
#include <string>

#include "rectatlas/render/context.h"

namespace rectatlas::bench {

// False (after printing why) when no Vulkan device can be opened.
inline bool openDevice(render::Context& ctx) {
  std::string message;
  if (render::createContext(ctx, {}, &message) == render::Status::Ok) return true;
  std::printf("no Vulkan device: %s\n", message.c_str());
  return false;
}

}  // namespace rectatlas::bench
