// The mesh pass of DESIGN.md's seam verification: one draw writes three RGBA32F attachments,
// (a) the texture at the mesh's UVs, (b) the analytic reference at the interpolated 3D position,
// (c) the patch id, then reads all three back. No MSAA, a fixed viewport, depth test on, no
// culling (inputs are not guaranteed to be consistently oriented).
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "rectatlas/render/context.h"
#include "rectatlas/render/host_image.h"
#include "rectatlas/render/resources.h"

namespace rectatlas::render {

// One vertex as the shaders read it (shaders/shared.h RA_LOCATION_*). uv is in texture space as
// Vulkan samples it: v = 0 is the top edge of the first row in memory (OBJ's v = 0 is the bottom:
// meshVerticesFromSoup flips it).
struct MeshVertex {
  glm::vec3 position;
  glm::vec2 uv;
  uint32_t patchId;
};
static_assert(sizeof(MeshVertex) == 24);

struct GpuMesh {
  Buffer vertices;
  Buffer indices;
  uint32_t indexCount = 0;
};
// Triangle list; indices into vertices.
GpuMesh uploadMesh(Context& context, std::span<const MeshVertex> vertices, std::span<const uint32_t> indices);
void destroyMesh(Context& context, GpuMesh& mesh);

// Pipeline state of the mesh pass; created once per context.
struct Renderer {
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
  VkDescriptorSet descriptorSet = VK_NULL_HANDLE;
  VkSampler bilinear = VK_NULL_HANDLE;   // linear, mipmapMode NEAREST, clamp to edge
  VkSampler trilinear = VK_NULL_HANDLE;  // linear, mipmapMode LINEAR, clamp to edge
};
Renderer createRenderer(Context& context);
void destroyRenderer(Context& context, Renderer& renderer);

// The attachments of one viewport size.
struct RenderTarget {
  Image color[3];  // RA_OUT_TEXTURED, RA_OUT_ANALYTIC, RA_OUT_PATCH; RGBA32F
  Image depth;     // D32
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  uint32_t width = 0, height = 0;
};
RenderTarget createRenderTarget(Context& context, const Renderer& renderer, uint32_t width, uint32_t height);
void destroyRenderTarget(Context& context, RenderTarget& target);

struct DrawParams {
  glm::mat4 viewProjection{1.0f};     // object space -> Vulkan clip space (cameras in camera.h)
  float mipLevel = -1.0f;             // >= 0: textureLod at this level; < 0: free texture()
  bool trilinear = false;             // free level only: blend levels (else nearest level)
  glm::vec3 analyticK{1.0f};          // wave vector of analyticSignal, radians per unit
};

// The three attachments read back; each has the target's size, rows top first.
struct Frame {
  HostImage textured;  // texture lookup; (0, 0, 0, 0) where no surface was drawn
  HostImage analytic;  // shader::analyticSignal(position, k); (0, 0, 0, 0) on background
  HostImage patch;     // (patch id, u, v, 1); (-1, 0, 0, 0) on background
  double seconds = 0;  // wall time of record + submit + wait + read-back
};

// Draws `mesh` with `texture` bound (any Image in SHADER_READ_ONLY_OPTIMAL) and reads back.
Frame renderFrame(Context& context, Renderer& renderer, RenderTarget& target, const GpuMesh& mesh,
                  const Image& texture, const DrawParams& params);

}  // namespace rectatlas::render
