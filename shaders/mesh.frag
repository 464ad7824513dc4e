// The mesh pass, fragment stage: in ONE draw, (a) the texture looked up with the mesh's UVs
// (bilinear; level pinned by textureLod or free), (b) the analytic reference at the interpolated
// 3D position, (c) the patch id, from which the CPU computes the screen distance to the nearest cut.
// No MSAA and float targets, so every value is the one evaluated at the pixel centre.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(set = 0, binding = RA_BINDING_TEXTURE) uniform sampler2D atlas;
layout(push_constant) uniform PushBlock { PushConstants pc; };

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec2 vUv;
layout(location = 2) flat in uint vPatchId;

layout(location = RA_OUT_TEXTURED) out vec4 outTextured;
layout(location = RA_OUT_ANALYTIC) out vec4 outAnalytic;
layout(location = RA_OUT_PATCH) out vec4 outPatch;

void main() {
  // pc.mipLevel is uniform over the draw, so texture()'s implicit derivatives stay defined.
  if (pc.mipLevel < 0.0)
    outTextured = texture(atlas, vUv);
  else
    outTextured = textureLod(atlas, vUv, pc.mipLevel);
  outAnalytic = analyticSignal(vPosition, pc.analyticK.xyz);
  // Patch ids up to 2^24 are exact in a float.
  outPatch = vec4(float(vPatchId), vUv, 1.0);
}
