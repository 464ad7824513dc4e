// Helpers shared by the pipelines of render/ (private to the target).
#pragma once

#include <cstddef>
#include <cstdint>

#include "rectatlas/render/context.h"

namespace rectatlas::render::detail {

// A shader module from embedded SPIR-V (shaders/*.h arrays); `bytes` = sizeof the array.
VkShaderModule createShaderModule(Context& context, const uint32_t* code, size_t bytes);

// A render pass with `colorCount` RGBA32F colour attachments (cleared, stored, then
// TRANSFER_SRC_OPTIMAL for read-back) and, when withDepth, a cleared D32 depth attachment.
VkRenderPass createColorRenderPass(Context& context, uint32_t colorCount, bool withDepth);

}  // namespace rectatlas::render::detail
