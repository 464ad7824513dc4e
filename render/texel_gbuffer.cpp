// Texel G-buffer: the mesh rasterized in UV space, edges as lines first, triangles over them.
#include "rectatlas/render/texel_gbuffer.h"

#include <chrono>
#include <cstddef>
#include <cstring>

#include "pipeline_util.h"
#include "rectatlas/core/check.h"
#include "rectatlas/render/resources.h"
#include "rectatlas/render/vk_check.h"
// clang-format off: the generated SPIR-V headers use uint32_t and expect it declared
#include <cstdint>
#include "rectatlas/shaders/texel.frag.h"
#include "rectatlas/shaders/texel.vert.h"
// clang-format on
#include "shared.h"

namespace rectatlas::render {

static_assert(RA_TEXEL_OUT_COUNT == 4, "TexelGBuffer has four images");
static_assert(sizeof(shader::TexelPushConstants) == 16, "push constants must match GLSL's std430 layout");

// A centre this far (texels) from a corner or edge is on it (texel_gbuffer.h). computeTexelSamples
// uses 1e-4 in double; the device's float UVs at 1024 texels carry about 1e-4 texel of rounding.
constexpr float kEdgeTolerance = 1e-3f;

std::vector<TexelVertex> flatTexelVertices(const DisplayMesh& mesh) {
  std::vector<TexelVertex> out;
  out.reserve(mesh.indices.size());
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const MeshVertex& a = mesh.vertices[mesh.indices[t]];
    const MeshVertex& b = mesh.vertices[mesh.indices[t + 1]];
    const MeshVertex& c = mesh.vertices[mesh.indices[t + 2]];
    const glm::vec3 e1 = b.position - a.position, e2 = c.position - a.position;
    const glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
    glm::vec3 n = glm::cross(e1, e2);
    const float nl = glm::length(n);
    n = nl > 0.0f ? n / nl : glm::vec3(0.0f);
    glm::vec4 tangent(0.0f);
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (det != 0.0f && nl > 0.0f) {
      const glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
      const glm::vec3 dpdv = (e2 * d1.x - e1 * d2.x) / det;
      const glm::vec3 tu = dpdu - n * glm::dot(n, dpdu);
      const float tl = glm::length(tu);
      if (tl > 0.0f) {
        const glm::vec3 tn = tu / tl;
        tangent = glm::vec4(tn, glm::dot(glm::cross(n, tn), dpdv) < 0.0f ? -1.0f : 1.0f);
      }
    }
    for (const MeshVertex* v : {&a, &b, &c}) out.push_back({v->position, n, tangent, v->uv, v->patchId});
  }
  return out;
}

namespace {

VkPipeline createTexelPipeline(Context& context, const TexelRasterizer& r, VkPolygonMode mode) {
  const VkVertexInputAttributeDescription attributes[5] = {
      {RA_TEXEL_LOCATION_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(TexelVertex, position))},
      {RA_TEXEL_LOCATION_NORMAL, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(TexelVertex, normal))},
      {RA_TEXEL_LOCATION_TANGENT, 0, VK_FORMAT_R32G32B32A32_SFLOAT, uint32_t(offsetof(TexelVertex, tangent))},
      {RA_TEXEL_LOCATION_UV, 0, VK_FORMAT_R32G32_SFLOAT, uint32_t(offsetof(TexelVertex, uv))},
      {RA_TEXEL_LOCATION_PATCH, 0, VK_FORMAT_R32_UINT, uint32_t(offsetof(TexelVertex, patchId))},
  };
  detail::GraphicsPipelineDesc desc;
  desc.vertSpirv = kTexelVertSpirv;
  desc.vertBytes = sizeof(kTexelVertSpirv);
  desc.fragSpirv = kTexelFragSpirv;
  desc.fragBytes = sizeof(kTexelFragSpirv);
  desc.vertexStride = sizeof(TexelVertex);
  desc.attributes = attributes;
  desc.polygonMode = mode;
  desc.depthTest = false;
  desc.colorCount = RA_TEXEL_OUT_COUNT;
  desc.layout = r.pipelineLayout;
  desc.renderPass = r.renderPass;
  return detail::createGraphicsPipeline(context, desc);
}

}  // namespace

TexelRasterizer createTexelRasterizer(Context& context) {
  TexelRasterizer r;
  r.renderPass = detail::createColorRenderPass(context, RA_TEXEL_OUT_COUNT, false);
  const VkPushConstantRange range{VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(shader::TexelPushConstants)};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.pushConstantRangeCount = 1;
  layoutInfo.pPushConstantRanges = &range;
  RA_VK_CHECK(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &r.pipelineLayout));
  r.fill = createTexelPipeline(context, r, VK_POLYGON_MODE_FILL);
  if (context.enabledFeatures.fillModeNonSolid) {
    r.lines = createTexelPipeline(context, r, VK_POLYGON_MODE_LINE);
    r.points = createTexelPipeline(context, r, VK_POLYGON_MODE_POINT);
  }
  return r;
}

void destroyTexelRasterizer(Context& context, TexelRasterizer& r) {
  if (r.points) vkDestroyPipeline(context.device, r.points, nullptr);
  if (r.lines) vkDestroyPipeline(context.device, r.lines, nullptr);
  if (r.fill) vkDestroyPipeline(context.device, r.fill, nullptr);
  if (r.pipelineLayout) vkDestroyPipelineLayout(context.device, r.pipelineLayout, nullptr);
  if (r.renderPass) vkDestroyRenderPass(context.device, r.renderPass, nullptr);
  r = TexelRasterizer{};
}

TexelGBuffer rasterizeTexels(Context& context, const TexelRasterizer& rasterizer,
                             std::span<const TexelVertex> triangles, uint32_t width, uint32_t height) {
  RA_CHECK_EQ(triangles.size() % 3, 0u);
  RA_CHECK(triangles.size() / 3 < (size_t(1) << 24));
  RA_CHECK(width > 0 && height > 0);
  const auto t0 = std::chrono::steady_clock::now();
  TexelGBuffer out;
  out.boundaryTexels = rasterizer.lines != VK_NULL_HANDLE && rasterizer.points != VK_NULL_HANDLE;

  Image images[RA_TEXEL_OUT_COUNT];
  VkImageView views[RA_TEXEL_OUT_COUNT];
  for (int i = 0; i < RA_TEXEL_OUT_COUNT; ++i) {
    images[i] = createImage(context, {width, height, 1, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
    views[i] = images[i].view;
  }
  VkFramebufferCreateInfo fbInfo{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fbInfo.renderPass = rasterizer.renderPass;
  fbInfo.attachmentCount = RA_TEXEL_OUT_COUNT;
  fbInfo.pAttachments = views;
  fbInfo.width = width;
  fbInfo.height = height;
  fbInfo.layers = 1;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  RA_VK_CHECK(vkCreateFramebuffer(context.device, &fbInfo, nullptr, &framebuffer));
  Buffer vertices;
  if (!triangles.empty())
    vertices = createBufferWithData(context, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, std::as_bytes(triangles));
  const VkDeviceSize planeBytes = VkDeviceSize(width) * height * 16;
  Buffer readback = createBuffer(context, planeBytes * RA_TEXEL_OUT_COUNT, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

  VkCommandBuffer cmd = beginCommands(context);
  VkClearValue clears[RA_TEXEL_OUT_COUNT]{};
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = rasterizer.renderPass;
  begin.framebuffer = framebuffer;
  begin.renderArea = {{0, 0}, {width, height}};
  begin.clearValueCount = RA_TEXEL_OUT_COUNT;
  begin.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0.0f, 0.0f, float(width), float(height), 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {width, height}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  if (!triangles.empty()) {
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices.buffer, &offset);
    const shader::TexelPushConstants push{glm::vec2(float(width), float(height)), kEdgeTolerance, 0.0f};
    vkCmdPushConstants(cmd, rasterizer.pipelineLayout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
    // Corners, then edges, then triangles over them: a texel centre on an edge or a corner keeps
    // the point or line sample only where no triangle covers it.
    for (VkPipeline pipeline : {rasterizer.points, rasterizer.lines}) {
      if (!pipeline) continue;
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
      vkCmdDraw(cmd, uint32_t(triangles.size()), 1, 0, 0);
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, rasterizer.fill);
    vkCmdDraw(cmd, uint32_t(triangles.size()), 1, 0, 0);
  }
  vkCmdEndRenderPass(cmd);
  for (int i = 0; i < RA_TEXEL_OUT_COUNT; ++i) {
    images[i].layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    VkBufferImageCopy region{};
    region.bufferOffset = planeBytes * i;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    vkCmdCopyImageToBuffer(cmd, images[i].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &region);
  }
  submitAndWait(context, cmd);

  HostImage* planes[RA_TEXEL_OUT_COUNT] = {&out.position, &out.normal, &out.tangent, &out.barycentric};
  for (int i = 0; i < RA_TEXEL_OUT_COUNT; ++i) {
    *planes[i] = HostImage(width, height);
    std::memcpy(planes[i]->texels.data(), static_cast<const std::byte*>(readback.mapped) + planeBytes * i, planeBytes);
  }
  destroyBuffer(context, readback);
  destroyBuffer(context, vertices);
  vkDestroyFramebuffer(context.device, framebuffer, nullptr);
  for (Image& image : images) destroyImage(context, image);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace rectatlas::render
