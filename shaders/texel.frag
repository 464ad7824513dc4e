// Texel G-buffer, fragment stage: surface position, normal, tangent and patch id at the texel
// centre (no perspective: UV space is affine, so interpolation is exact per triangle).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec4 vTangent;
layout(location = 3) flat in uint vPatchId;

layout(location = RA_TEXEL_OUT_POSITION) out vec4 outPosition;
layout(location = RA_TEXEL_OUT_NORMAL) out vec4 outNormal;
layout(location = RA_TEXEL_OUT_TANGENT) out vec4 outTangent;

void main() {
  outPosition = vec4(vPosition, 1.0);  // w = 1: covered (clear value w = 0)
  outNormal = vec4(vNormal, float(vPatchId));
  outTangent = vTangent;
}
