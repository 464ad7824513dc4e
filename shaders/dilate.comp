// Dilation on the device, one layer per dispatch (render/device_dilation.h; bake/bake_image.h
// dilateTexels, the CPU original; paper Fig. 13 needs every texel defined for bilinear lookup at
// every MIP level). A texel not yet filled (stateIn 0) with at least one filled allowed 4-neighbour
// takes the mean of those neighbours, summed left, right, up, down from 0 and divided by their
// count, exactly as the CPU does it; allowed: any neighbour (anywhere = 1) or one of the same patch
// (owner equal and not RA_NO_PATCH). The state ping-pongs (stateIn -> stateOut), the values do not
// need to: a texel's value is written only by the layer that fills it and read only by layers
// after it, so no invocation reads a value another invocation of the same dispatch writes.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = RA_DILATE_GROUP, local_size_y = RA_DILATE_GROUP) in;

layout(push_constant) uniform Push { DilatePushConstants push; };

layout(std430, set = 0, binding = RA_DILATE_BINDING_VALUES) buffer Values { float values[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_STATE_IN) readonly buffer StateIn { uint stateIn[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_STATE_OUT) writeonly buffer StateOut { uint stateOut[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_OWNER) readonly buffer Owner { uint owner[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_COUNTERS) buffer Counters { uint counters[]; };

void main() {
  const uint i = gl_GlobalInvocationID.x, j = gl_GlobalInvocationID.y;
  if (i >= push.width || j >= push.height) return;
  const uint t = j * push.width + i;
  if (stateIn[t] != 0u) {
    stateOut[t] = 1u;
    return;
  }
  const uint own = owner[t];
  uint nb[4];
  uint k = 0u;
  if (i > 0u) nb[k++] = t - 1u;
  if (i + 1u < push.width) nb[k++] = t + 1u;
  if (j > 0u) nb[k++] = t - push.width;
  if (j + 1u < push.height) nb[k++] = t + push.width;
  uint used[4];
  uint count = 0u;
  if (push.anywhere != 0u || own != RA_NO_PATCH)
    for (uint q = 0u; q < k; ++q)
      if (stateIn[nb[q]] != 0u && (push.anywhere != 0u || owner[nb[q]] == own)) used[count++] = nb[q];
  if (count == 0u) {
    stateOut[t] = 0u;
    return;
  }
  const float divisor = float(count);
  for (uint c = 0u; c < push.channels; ++c) {
    precise float sum = 0.0;
    for (uint q = 0u; q < count; ++q) sum += values[used[q] * push.channels + c];
    values[t * push.channels + c] = sum / divisor;
  }
  stateOut[t] = 1u;
  atomicAdd(counters[push.slot], 1u);
}
