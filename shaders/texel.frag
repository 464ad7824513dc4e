// Texel G-buffer, fragment stage: surface position, normal, tangent and patch id at the texel
// centre, and the barycentric coordinates and index of the triangle holding it (no perspective: UV space is affine, so interpolation is exact per triangle).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec4 vTangent;
layout(location = 3) flat in uint vPatchId;
layout(location = 4) in vec3 vBarycentric;
layout(location = 5) flat in uint vTriangle;
layout(location = 6) in vec2 vUv;

layout(push_constant) uniform Push { TexelPushConstants push; };

layout(location = RA_TEXEL_OUT_POSITION) out vec4 outPosition;
layout(location = RA_TEXEL_OUT_NORMAL) out vec4 outNormal;
layout(location = RA_TEXEL_OUT_TANGENT) out vec4 outTangent;
layout(location = RA_TEXEL_OUT_BARYCENTRIC) out vec4 outBarycentric;

void main() {
  // Point and line passes: a texel whose centre is not on the corner or edge keeps no sample (for
  // the fill pass the interpolated UV is the centre itself).
  if (length(vUv * push.targetSize - gl_FragCoord.xy) > push.edgeTolerance) discard;
  outPosition = vec4(vPosition, 1.0);  // w = 1: covered (clear value w = 0)
  outNormal = vec4(vNormal, float(vPatchId));
  outTangent = vTangent;
  // The triangle index as a float is exact below 2^24 (rasterizeTexels checks the count).
  outBarycentric = vec4(vBarycentric, float(vTriangle));
}
