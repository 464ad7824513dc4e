// Dilation on the device (render/device_dilation.h; bake/bake_image.h dilateTexels is the CPU
// original; paper Fig. 13 needs every texel defined for bilinear lookup at every MIP level), on
// work lists so that each layer costs its own texels, not the image's. Per layer two dispatches,
// the second reading what the first wrote (a barrier between them, and after each):
//   ARGS: the indirect dispatch size of the layer's list;
//   LAYER: every texel t of the list takes the mean of its allowed 4-neighbours filled before this
//     layer, summed left, right, up, down from 0 and divided by their count in float, exactly as
//     the CPU does it (allowed: any neighbour when anywhere = 1, else one of t's patch: owner
//     equal, not RA_NO_PATCH); then t is filled at this layer, and each allowed neighbour not yet
//     queued is queued (compare-and-swap, so once) and appended to the next list. The next list's
//     order depends on the schedule, its set does not, and no value depends on the order.
// SEED starts a phase: every texel neither filled nor queued with a filled allowed neighbour.
// No data race: LAYER writes the values of list texels and reads only those of texels filled
// before (whose values earlier dispatches wrote); `filled` is read and written by LAYER only
// through atomics (a neighbour of the same layer reads this layer's number or ~0u, neither earlier
// than the layer: not used, whatever the schedule), by SEED only read; `queued` is written by SEED
// only for the invocation's own texel, by LAYER only through atomics.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = RA_DILATE_GROUP) in;

layout(push_constant) uniform Push { DilatePushConstants push; };

layout(std430, set = 0, binding = RA_DILATE_BINDING_VALUES) buffer Values { float values[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_FILLED) buffer Filled { uint filled[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_QUEUED) buffer Queued { uint queued[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_OWNER) readonly buffer Owner { uint owner[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_LIST_IN) readonly buffer ListIn { uint listIn[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_LIST_OUT) writeonly buffer ListOut { uint listOut[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_COUNTS) buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = RA_DILATE_BINDING_ARGS) writeonly buffer Args { uint args[]; };

const uint kNotFilled = 0xffffffffu;

// May texel t take a value from its neighbour `from`? (The relation is symmetric.)
bool allowed(uint t, uint from) {
  return push.anywhere != 0u || (owner[t] != RA_NO_PATCH && owner[t] == owner[from]);
}

void main() {
  if (push.mode == RA_DILATE_SEED) {
    const uint i = gl_GlobalInvocationID.x, j = gl_GlobalInvocationID.y;
    if (i >= push.width || j >= push.height) return;
    const uint t = j * push.width + i;
    if (queued[t] != 0u) return;
    bool seed = false;
    if (i > 0u) seed = seed || (filled[t - 1u] != kNotFilled && allowed(t, t - 1u));
    if (i + 1u < push.width) seed = seed || (filled[t + 1u] != kNotFilled && allowed(t, t + 1u));
    if (j > 0u) seed = seed || (filled[t - push.width] != kNotFilled && allowed(t, t - push.width));
    if (j + 1u < push.height) seed = seed || (filled[t + push.width] != kNotFilled && allowed(t, t + push.width));
    if (!seed) return;
    queued[t] = 1u;
    listOut[atomicAdd(counts[push.slot], 1u)] = t;
    return;
  }
  if (push.mode == RA_DILATE_ARGS) {
    if (gl_GlobalInvocationID.x != 0u) return;
    const uint groups = (counts[push.slot] + RA_DILATE_GROUP - 1u) / RA_DILATE_GROUP;
    const uint x = min(groups, 65535u);
    args[3u * push.slot] = x;
    args[3u * push.slot + 1u] = x == 0u ? 1u : (groups + x - 1u) / x;
    args[3u * push.slot + 2u] = 1u;
    return;
  }
  const uint index = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * RA_DILATE_GROUP +
                     gl_LocalInvocationID.x;
  if (index >= counts[push.slot]) return;
  const uint t = listIn[index];
  if (push.mode == RA_DILATE_UNQUEUE) {
    queued[t] = 0u;
    return;
  }
  // RA_DILATE_LAYER
  const uint i = t % push.width, j = t / push.width;
  uint nb[4];
  uint k = 0u;
  if (i > 0u) nb[k++] = t - 1u;
  if (i + 1u < push.width) nb[k++] = t + 1u;
  if (j > 0u) nb[k++] = t - push.width;
  if (j + 1u < push.height) nb[k++] = t + push.width;
  uint used[4];
  uint count = 0u;
  for (uint q = 0u; q < k; ++q)
    if (atomicAdd(filled[nb[q]], 0u) < push.layer && allowed(t, nb[q])) used[count++] = nb[q];
  // count >= 1: t was queued by an allowed neighbour filled before this layer.
  const float divisor = float(count);
  for (uint c = 0u; c < push.channels; ++c) {
    precise float sum = 0.0;
    for (uint q = 0u; q < count; ++q) sum += values[used[q] * push.channels + c];
    values[t * push.channels + c] = sum / divisor;
  }
  atomicExchange(filled[t], push.layer);
  for (uint q = 0u; q < k; ++q)
    if (allowed(nb[q], t) && atomicCompSwap(queued[nb[q]], 0u, 1u) == 0u)
      listOut[atomicAdd(counts[push.slot + 1u], 1u)] = nb[q];
}
