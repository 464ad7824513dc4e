// The mesh pass, vertex stage: object-space position, texture-space UV and patch id in; clip
// position out, with the position, UV and patch id passed on for the three attachments.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(location = RA_LOCATION_POSITION) in vec3 inPosition;
layout(location = RA_LOCATION_UV) in vec2 inUv;
layout(location = RA_LOCATION_PATCH) in uint inPatchId;

layout(push_constant) uniform PushBlock { PushConstants pc; };

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec2 vUv;
layout(location = 2) flat out uint vPatchId;

void main() {
  vPosition = inPosition;
  vUv = inUv;
  vPatchId = inPatchId;
  gl_Position = pc.viewProjection * vec4(inPosition, 1.0);
}
