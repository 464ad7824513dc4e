// Helpers shared by the pipelines of render/ (private to the target).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "rectatlas/render/context.h"

namespace rectatlas::render::detail {

// A shader module from embedded SPIR-V (shaders/*.h arrays); `bytes` = sizeof the array.
VkShaderModule createShaderModule(Context& context, const uint32_t* code, size_t bytes);

// A render pass with `colorCount` RGBA32F colour attachments (cleared, stored, then
// TRANSFER_SRC_OPTIMAL for read-back) and, when withDepth, a cleared D32 depth attachment.
VkRenderPass createColorRenderPass(Context& context, uint32_t colorCount, bool withDepth);

// What differs between the graphics pipelines of render/: shaders, vertex layout, polygon mode,
// depth test and the number of colour attachments. Everything else is fixed: triangle lists, no
// culling (charts may be mirrored in UV space), one sample, no blending, dynamic viewport and
// scissor.
struct GraphicsPipelineDesc {
  const uint32_t* vertSpirv = nullptr;
  size_t vertBytes = 0;
  const uint32_t* fragSpirv = nullptr;
  size_t fragBytes = 0;
  uint32_t vertexStride = 0;  // one interleaved vertex buffer, binding 0, per-vertex rate
  std::span<const VkVertexInputAttributeDescription> attributes;  // binding 0 each
  VkPolygonMode polygonMode = VK_POLYGON_MODE_FILL;
  bool depthTest = false;  // LESS_OR_EQUAL, with writes
  uint32_t colorCount = 1;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkRenderPass renderPass = VK_NULL_HANDLE;
};

// The pipeline of `desc`; its shader modules are destroyed before return.
VkPipeline createGraphicsPipeline(Context& context, const GraphicsPipelineDesc& desc);

}  // namespace rectatlas::render::detail
