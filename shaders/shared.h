// The one header shared by the C++ of render/ and the GLSL of shaders/ (niagara style): binding
// numbers, vertex locations, attachment locations, the push-constant block and the analytic
// reference signal. Any change here changes both sides at once; static_asserts in render/ pin the
// C++ layout to the std430 layout GLSL gives the push-constant block.
#ifndef RECTATLAS_SHADERS_SHARED_H
#define RECTATLAS_SHADERS_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace rectatlas::render::shader {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using mat4 = glm::mat4;
using uint = uint32_t;
using glm::dot;
using glm::sin;
#define RA_SHARED_FN inline
#else
#define RA_SHARED_FN
#endif

// Descriptor set 0.
#define RA_BINDING_TEXTURE 0  // combined image sampler: the atlas (or any texture) to look up

// Vertex attributes (render::MeshVertex).
#define RA_LOCATION_POSITION 0  // vec3, object space = world space
#define RA_LOCATION_UV 1        // vec2, texture space: (0,0) is the first texel row's left edge
#define RA_LOCATION_PATCH 2     // uint, the patch id (flat)

// Colour attachments written by one draw (render::Frame).
#define RA_OUT_TEXTURED 0  // texture(uv), bilinear; MIP level pinned or free
#define RA_OUT_ANALYTIC 1  // analyticSignal(interpolated position, k)
#define RA_OUT_PATCH 2     // (patch id, u, v, 1); the clear value (-1, 0, 0, 0) marks background
#define RA_OUT_COUNT 3

// Texel G-buffer pass (render::TexelVertex, render::TexelGBuffer): the mesh drawn in UV space.
#define RA_TEXEL_LOCATION_POSITION 0  // vec3
#define RA_TEXEL_LOCATION_NORMAL 1    // vec3
#define RA_TEXEL_LOCATION_TANGENT 2   // vec4, w = bitangent sign
#define RA_TEXEL_LOCATION_UV 3        // vec2, texture space
#define RA_TEXEL_LOCATION_PATCH 4     // uint
#define RA_TEXEL_OUT_POSITION 0       // (position, 1); clear (0, 0, 0, 0) = no surface
#define RA_TEXEL_OUT_NORMAL 1         // (normal, patch id)
#define RA_TEXEL_OUT_TANGENT 2        // tangent
#define RA_TEXEL_OUT_BARYCENTRIC 3    // (barycentric of the triangle's corners, triangle index)
#define RA_TEXEL_OUT_COUNT 4

// Texel G-buffer push constants. The point and line passes rasterize every texel within half a
// texel of a corner or edge, but only a texel whose centre lies ON it (within edgeTolerance texels
// of the interpolated UV, which for a line is the centre's projection onto it) keeps the sample.
struct TexelPushConstants {
  vec2 targetSize;      // width, height of the G-buffer in texels
  float edgeTolerance;  // texels
  float pad0;
};

// Dilation on the device (render::dilateOnDevice, shaders/dilate.comp): bake's layered dilation
// (bake/bake_image.h dilateTexels) on work lists, each layer the list of texels its predecessor
// queued, the lists ping-ponging between two buffers.
#define RA_DILATE_BINDING_VALUES 0    // float[texels * channels], written in place (see dilate.comp)
#define RA_DILATE_BINDING_FILLED 1    // uint per texel: the layer that filled it, 0 given, ~0u none
#define RA_DILATE_BINDING_QUEUED 2    // uint per texel: 1 filled or in a list, 0 neither
#define RA_DILATE_BINDING_OWNER 3     // uint per texel: patch whose rectangle holds it, or RA_NO_PATCH
#define RA_DILATE_BINDING_LIST_IN 4   // uint[]: the texels of this layer
#define RA_DILATE_BINDING_LIST_OUT 5  // uint[]: the texels of the next layer
#define RA_DILATE_BINDING_COUNTS 6    // uint per layer of a submission: the length of its list
#define RA_DILATE_BINDING_ARGS 7      // VkDispatchIndirectCommand per layer of a submission
#define RA_DILATE_GROUP 64            // invocations per work group (x)
#define RA_NO_PATCH 0xffffffffu       // bake::kNoPatch
// DilatePushConstants::mode, one dispatch each (see dilate.comp).
#define RA_DILATE_SEED 0     // whole image: the first layer of a phase into listOut, counts[slot]
#define RA_DILATE_ARGS 1     // one invocation: args[slot] from counts[slot]
#define RA_DILATE_LAYER 2    // listIn: the mean of the allowed neighbours filled before this
                             // layer, filled, and the unqueued allowed neighbours into listOut
#define RA_DILATE_UNQUEUE 3  // listIn: back to not queued (a phase cut short by maxLayers)

struct DilatePushConstants {
  uint width, height, channels;
  uint anywhere;  // 0: only neighbours of the texel's own patch (phase 1), 1: any neighbour
  uint slot;      // this layer's index in counts and args
  uint mode;      // RA_DILATE_*
  uint layer;     // this layer's number, counted over both phases from 1 (0: the given texels)
};

// Bits of PushConstants::flags.
#define RA_FLAG_NONE 0u

struct PushConstants {
  mat4 viewProjection;  // object space to Vulkan clip space (y down, depth 0..1)
  vec4 analyticK;       // xyz: wave vector of analyticSignal in radians per object-space unit
  float mipLevel;       // >= 0: textureLod at this level; < 0: texture() with implicit LOD
  uint flags;           // RA_FLAG_* bits
  float pad0;
  float pad1;
};

// The smooth reference signal of the seam verification (DESIGN.md, "Verification of seam
// invisibility"): three phase-shifted plane waves over the 3D position p, values in [0, 1].
// Evaluated per fragment at the interpolated position, and by the CPU (same formula, float) both
// for the known-answer tests and to bake the `analytic` map into an atlas.
RA_SHARED_FN vec4 analyticSignal(vec3 p, vec3 k) {
  return vec4(0.5f + 0.5f * sin(dot(k, p)),
              0.5f + 0.5f * sin(dot(k, vec3(p.y, p.z, p.x)) + 1.0f),
              0.5f + 0.5f * sin(dot(k, vec3(p.z, p.x, p.y)) + 2.0f),
              1.0f);
}

#ifdef __cplusplus
}  // namespace rectatlas::render::shader
#endif
#undef RA_SHARED_FN

#endif  // RECTATLAS_SHADERS_SHARED_H
