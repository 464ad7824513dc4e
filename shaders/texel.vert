// Texel G-buffer, vertex stage: the mesh laid out in UV space, so that the target's pixel (i, j)
// is the atlas texel (i, j) and every fragment is a texel sample point on the surface.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(location = RA_TEXEL_LOCATION_POSITION) in vec3 inPosition;
layout(location = RA_TEXEL_LOCATION_NORMAL) in vec3 inNormal;
layout(location = RA_TEXEL_LOCATION_TANGENT) in vec4 inTangent;
layout(location = RA_TEXEL_LOCATION_UV) in vec2 inUv;
layout(location = RA_TEXEL_LOCATION_PATCH) in uint inPatchId;

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec4 vTangent;
layout(location = 3) flat out uint vPatchId;
layout(location = 4) out vec3 vBarycentric;
layout(location = 5) flat out uint vTriangle;
layout(location = 6) out vec2 vUv;

void main() {
  vPosition = inPosition;
  vNormal = inNormal;
  vTangent = inTangent;
  vPatchId = inPatchId;
  vUv = inUv;
  // The triangle list is drawn with no index buffer: corner k of triangle t is vertex 3 t + k.
  const int corner = gl_VertexIndex % 3;
  vBarycentric = vec3(corner == 0 ? 1.0 : 0.0, corner == 1 ? 1.0 : 0.0, corner == 2 ? 1.0 : 0.0);
  vTriangle = uint(gl_VertexIndex / 3);
  // uv (0, 0) is the top-left corner of texel (0, 0); Vulkan's NDC y = -1 is the top row.
  gl_Position = vec4(inUv * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = 1.0;  // the corner pass: a point covers exactly the texel centred on it
}
