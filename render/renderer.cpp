// The mesh pass: render pass with three RGBA32F attachments and depth, one pipeline, read-back.
#include "rectatlas/render/renderer.h"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "rectatlas/core/check.h"
#include "pipeline_util.h"
#include "rectatlas/render/vk_check.h"
// clang-format off: the generated SPIR-V headers use uint32_t and expect it declared
#include <cstdint>
#include "rectatlas/shaders/mesh.frag.h"
#include "rectatlas/shaders/mesh.vert.h"
// clang-format on
#include "shared.h"

namespace rectatlas::render {

using shader::PushConstants;
static_assert(sizeof(PushConstants) == 96, "push constants must match GLSL's std430 layout");
static_assert(offsetof(PushConstants, analyticK) == 64);
static_assert(offsetof(PushConstants, mipLevel) == 80);
static_assert(offsetof(PushConstants, flags) == 84);
static_assert(RA_OUT_COUNT == 3, "RenderTarget::color has three attachments");

namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

VkSampler createSampler(Context& context, VkSamplerMipmapMode mipmapMode) {
  VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  info.magFilter = VK_FILTER_LINEAR;
  info.minFilter = VK_FILTER_LINEAR;
  info.mipmapMode = mipmapMode;
  info.addressModeU = info.addressModeV = info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  info.minLod = 0.0f;
  info.maxLod = VK_LOD_CLAMP_NONE;
  VkSampler sampler = VK_NULL_HANDLE;
  RA_VK_CHECK(vkCreateSampler(context.device, &info, nullptr, &sampler));
  return sampler;
}

VkPipeline createPipeline(Context& context, const Renderer& renderer) {
  const VkVertexInputAttributeDescription attributes[3] = {
      {RA_LOCATION_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(MeshVertex, position))},
      {RA_LOCATION_UV, 0, VK_FORMAT_R32G32_SFLOAT, uint32_t(offsetof(MeshVertex, uv))},
      {RA_LOCATION_PATCH, 0, VK_FORMAT_R32_UINT, uint32_t(offsetof(MeshVertex, patchId))},
  };

  detail::GraphicsPipelineDesc desc;
  desc.vertSpirv = kMeshVertSpirv;
  desc.vertBytes = sizeof(kMeshVertSpirv);
  desc.fragSpirv = kMeshFragSpirv;
  desc.fragBytes = sizeof(kMeshFragSpirv);
  desc.vertexStride = sizeof(MeshVertex);
  desc.attributes = attributes;
  desc.polygonMode = VK_POLYGON_MODE_FILL;
  desc.depthTest = true;
  desc.colorCount = RA_OUT_COUNT;
  desc.layout = renderer.pipelineLayout;
  desc.renderPass = renderer.renderPass;
  return detail::createGraphicsPipeline(context, desc);
}

}  // namespace

GpuMesh uploadMesh(Context& context, std::span<const MeshVertex> vertices, std::span<const uint32_t> indices) {
  RA_CHECK(!vertices.empty() && !indices.empty());
  RA_CHECK_EQ(indices.size() % 3, 0u);
  for (uint32_t i : indices) RA_CHECK_LT(i, vertices.size());
  GpuMesh mesh;
  mesh.vertices = createBufferWithData(context, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, std::as_bytes(vertices));
  mesh.indices = createBufferWithData(context, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, std::as_bytes(indices));
  mesh.indexCount = uint32_t(indices.size());
  return mesh;
}

void destroyMesh(Context& context, GpuMesh& mesh) {
  destroyBuffer(context, mesh.vertices);
  destroyBuffer(context, mesh.indices);
  mesh = GpuMesh{};
}

Renderer createRenderer(Context& context) {
  Renderer r;
  r.renderPass = detail::createColorRenderPass(context, RA_OUT_COUNT, true);

  const VkDescriptorSetLayoutBinding binding{RA_BINDING_TEXTURE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                                             VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  setInfo.bindingCount = 1;
  setInfo.pBindings = &binding;
  RA_VK_CHECK(vkCreateDescriptorSetLayout(context.device, &setInfo, nullptr, &r.setLayout));

  const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                 sizeof(PushConstants)};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &r.setLayout;
  layoutInfo.pushConstantRangeCount = 1;
  layoutInfo.pPushConstantRanges = &push;
  RA_VK_CHECK(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &r.pipelineLayout));
  r.pipeline = createPipeline(context, r);

  const VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.maxSets = 1;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &poolSize;
  RA_VK_CHECK(vkCreateDescriptorPool(context.device, &poolInfo, nullptr, &r.descriptorPool));
  VkDescriptorSetAllocateInfo allocInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  allocInfo.descriptorPool = r.descriptorPool;
  allocInfo.descriptorSetCount = 1;
  allocInfo.pSetLayouts = &r.setLayout;
  RA_VK_CHECK(vkAllocateDescriptorSets(context.device, &allocInfo, &r.descriptorSet));

  r.bilinear = createSampler(context, VK_SAMPLER_MIPMAP_MODE_NEAREST);
  r.trilinear = createSampler(context, VK_SAMPLER_MIPMAP_MODE_LINEAR);
  return r;
}

void destroyRenderer(Context& context, Renderer& r) {
  VkDevice d = context.device;
  if (r.bilinear) vkDestroySampler(d, r.bilinear, nullptr);
  if (r.trilinear) vkDestroySampler(d, r.trilinear, nullptr);
  if (r.descriptorPool) vkDestroyDescriptorPool(d, r.descriptorPool, nullptr);
  if (r.pipeline) vkDestroyPipeline(d, r.pipeline, nullptr);
  if (r.pipelineLayout) vkDestroyPipelineLayout(d, r.pipelineLayout, nullptr);
  if (r.setLayout) vkDestroyDescriptorSetLayout(d, r.setLayout, nullptr);
  if (r.renderPass) vkDestroyRenderPass(d, r.renderPass, nullptr);
  r = Renderer{};
}

RenderTarget createRenderTarget(Context& context, const Renderer& renderer, uint32_t width, uint32_t height) {
  RenderTarget t;
  t.width = width;
  t.height = height;
  VkImageView views[RA_OUT_COUNT + 1];
  for (int i = 0; i < RA_OUT_COUNT; ++i) {
    t.color[i] = createImage(context, {width, height, 1, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT});
    views[i] = t.color[i].view;
  }
  t.depth = createImage(context, {width, height, 1, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT});
  views[RA_OUT_COUNT] = t.depth.view;
  VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  info.renderPass = renderer.renderPass;
  info.attachmentCount = RA_OUT_COUNT + 1;
  info.pAttachments = views;
  info.width = width;
  info.height = height;
  info.layers = 1;
  RA_VK_CHECK(vkCreateFramebuffer(context.device, &info, nullptr, &t.framebuffer));
  return t;
}

void destroyRenderTarget(Context& context, RenderTarget& t) {
  if (t.framebuffer) vkDestroyFramebuffer(context.device, t.framebuffer, nullptr);
  for (Image& image : t.color) destroyImage(context, image);
  destroyImage(context, t.depth);
  t = RenderTarget{};
}

Frame renderFrame(Context& context, Renderer& renderer, RenderTarget& target, const GpuMesh& mesh,
                  const Image& texture, const DrawParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  RA_CHECK_EQ(int(texture.layout), int(VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL));
  // The set is rewritten per frame; safe because every frame waits for the device before returning.
  VkDescriptorImageInfo imageInfo{params.trilinear ? renderer.trilinear : renderer.bilinear, texture.view,
                                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  write.dstSet = renderer.descriptorSet;
  write.dstBinding = RA_BINDING_TEXTURE;
  write.descriptorCount = 1;
  write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  write.pImageInfo = &imageInfo;
  vkUpdateDescriptorSets(context.device, 1, &write, 0, nullptr);

  const VkDeviceSize planeBytes = VkDeviceSize(target.width) * target.height * 16;
  Buffer readback = createBuffer(context, planeBytes * RA_OUT_COUNT, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

  VkCommandBuffer cmd = beginCommands(context);
  VkClearValue clears[RA_OUT_COUNT + 1]{};
  clears[RA_OUT_PATCH].color = {{-1.0f, 0.0f, 0.0f, 0.0f}};
  clears[RA_OUT_COUNT].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = renderer.renderPass;
  begin.framebuffer = target.framebuffer;
  begin.renderArea = {{0, 0}, {target.width, target.height}};
  begin.clearValueCount = RA_OUT_COUNT + 1;
  begin.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0.0f, 0.0f, float(target.width), float(target.height), 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {target.width, target.height}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, renderer.pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, renderer.pipelineLayout, 0, 1,
                          &renderer.descriptorSet, 0, nullptr);
  PushConstants push{};
  push.viewProjection = params.viewProjection;
  push.analyticK = glm::vec4(params.analyticK, 0.0f);
  push.mipLevel = params.mipLevel;
  push.flags = RA_FLAG_NONE;
  vkCmdPushConstants(cmd, renderer.pipelineLayout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof(push), &push);
  const VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(cmd, 0, 1, &mesh.vertices.buffer, &offset);
  vkCmdBindIndexBuffer(cmd, mesh.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cmd, mesh.indexCount, 1, 0, 0, 0);
  vkCmdEndRenderPass(cmd);
  for (int i = 0; i < RA_OUT_COUNT; ++i) {
    target.color[i].layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    VkBufferImageCopy region{};
    region.bufferOffset = planeBytes * i;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {target.width, target.height, 1};
    vkCmdCopyImageToBuffer(cmd, target.color[i].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1,
                           &region);
  }
  target.depth.layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  submitAndWait(context, cmd);

  Frame frame;
  HostImage* planes[RA_OUT_COUNT] = {&frame.textured, &frame.analytic, &frame.patch};
  for (int i = 0; i < RA_OUT_COUNT; ++i) {
    *planes[i] = HostImage(target.width, target.height);
    std::memcpy(planes[i]->texels.data(), static_cast<const std::byte*>(readback.mapped) + planeBytes * i,
                planeBytes);
  }
  destroyBuffer(context, readback);
  frame.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return frame;
}

}  // namespace rectatlas::render
