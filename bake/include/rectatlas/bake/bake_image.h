// Float images of baked texel values and the pass that makes them seam-consistent and fully
// defined (DESIGN.md "Texels sit on the patch grid", paper Fig. 13): copies across invisible cuts
// get the one computed value, x2 in-between texels the average of their neighbours, and every
// empty texel a value by dilation, so bilinear lookup at any MIP level never reads an undefined
// texel and is continuous across every invisible cut.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "rectatlas/bake/texel_samples.h"

namespace rectatlas::bake {

struct Image {
  uint32_t width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // row-major, row 0 first (top), channels interleaved

  Image() = default;
  Image(uint32_t w, uint32_t h, uint32_t c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.0f) {}
  float* texel(uint32_t index) { return pixels.data() + size_t(index) * channels; }
  const float* texel(uint32_t index) const { return pixels.data() + size_t(index) * channels; }
};

// Fills every non-kBaked texel of image from the kBaked ones, in this order:
// 1. kCopy texels take their source's value (bit-identical);
// 2. kMidpoint texels take (a + b) / 2 of their two neighbours;
// 3. dilation: empty texels in layers of growing 4-neighbour distance, each the mean of its
//    neighbours filled in earlier layers, first only from texels of the same patch, then (for
//    texels outside every patch, or patches with no covered texel reachable) from any texel. Every
//    texel of the image ends up defined, which covers all MIP levels.
// 2b. pads (texel_samples.h), when padValues is given (2 x channels floats per pad: the function
//    at the continued points of padA and padB, in samples.pads order): padA = inB + delta,
//    padB = inA + delta, delta = ((a* - inB) + (b* - inA)) / 2, before the dilation reads them;
//    pads without a continued point, and every pad without padValues, stay copies;
// Deterministic: layers are processed in ascending texel order and read only earlier layers.
// 2c. node relations (texel_grid.h NodeRelation), when nodeValues is given (channels floats per
//    node texel, samples.nodeTriangle order: the function at its continued point): per channel
//    the offsets value - base give the pad fields (mean of each pad pair), corner squares keep
//    their offsets adjusted to the fields' combination on the nested leaf blocks (atlas_bake.h
//    "Padding at nodes"); a node with a texel without continued point, and every node without
//    nodeValues, stays copies;
void finishTexels(const BakeAtlas& atlas, const TexelSamples& samples, Image& image,
                  const std::vector<float>* padValues = nullptr, const std::vector<float>* nodeValues = nullptr);

// Step 3 of finishTexels as data, so that it can run elsewhere (the device, render/device_dilation.h):
// per texel whether it holds a value when the dilation starts (role != kEmpty) and the patch whose
// rectangle holds it (the first in atlas order; kNoPatch outside every patch). Layer 1 of the first
// phase is every unfilled texel inside a patch with a filled 4-neighbour of the same patch; layer
// k + 1 every unfilled one with a neighbour of layer k; each takes the mean of its neighbours filled
// before its layer (allowed ones only, left, right, up, down summed in that order from 0, then
// divided by their count in float). The second phase repeats that with every neighbour allowed.
struct DilationInput {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> filled;  // per texel, 1: has a value before the dilation
  std::vector<uint32_t> owner;  // per texel: the patch whose rectangle holds it, or kNoPatch
};
DilationInput dilationInput(const BakeAtlas& atlas, const TexelSamples& samples);

// How many layers each phase of a dilation filled (the last layer is the last non-empty one).
struct DilationLayers {
  uint32_t withinPatch = 0, anywhere = 0;
  uint64_t texels = 0;  // texels filled by both phases
};

// The dilation on the CPU (finishTexels' step 3); image holds input.width x input.height texels.
DilationLayers dilateTexels(const DilationInput& input, Image& image);

// A replacement of step 3 (the device's: render/device_dilation.h), which must write the texels
// dilateTexels writes. While a ScopedDilator lives, every finishTexels called on the thread that
// made it (every bake of this library: AO, normals, transfer, bakeSurfaceFunction) dilates through
// it; `rectatlas bake --dilation device` installs one around its bakes. Scopes nest (the inner
// one wins until it ends).
using Dilator = std::function<void(const DilationInput& input, Image& image)>;
class ScopedDilator {
 public:
  explicit ScopedDilator(Dilator dilator);
  ~ScopedDilator();
  ScopedDilator(const ScopedDilator&) = delete;
  ScopedDilator& operator=(const ScopedDilator&) = delete;

 private:
  Dilator dilator_;
  const Dilator* previous_;
};

// Bakes a function of the surface point: fn(position, unit normal, out[channels]) at every kBaked
// texel (in parallel; fn must be thread-safe) and at every pad's continued points, then
// finishTexels with those, then the relation at nodes of five quarter turns (five_turn_nodes.h).
// For smooth analytic signals (seam verification, DESIGN.md) and tests.
using SurfaceFn = std::function<void(const glm::vec3& position, const glm::vec3& normal, float* out)>;
Image bakeSurfaceFunction(const BakeAtlas& atlas, const TexelSamples& samples, uint32_t channels,
                          const SurfaceFn& fn);

// Re-applies the x2 midpoint relation after quantization to integer codes of the given maximum
// (255 or 65535): code(texel) = (code(a) + code(b) + 1) / 2, which is within half an LSB of the
// exact average (the most any integer can be). Copies are already bit-identical.
void enforceMidpointCodes(const TexelSamples& samples, uint32_t channels, std::vector<uint16_t>& codes);

// Re-applies the pad relation after quantization (atlas_bake.h "Padding at the continued point"):
// per unit of samples.padUnit pads and channel where the float image satisfies it (|(padA - inB) -
// (padB - inA)| <= 1e-5 on every pad: finishTexels wrote it, or the pads are plain copies; a map
// that writes its padding otherwise, such as a tangent-space normal map, is left alone), one
// integer offset D per pad with code(padA) = code(inB) + D and code(padB) = code(inA) + D, the D
// nearest to the float offsets under the constraint that every level-j block of the unit (j = 1 ..
// l-1, 4^j pads in Morton order) sums to a multiple of 4^j, level by level: then the box filter
// (sum + 2) / 4 of levels 1 .. l-1 maps the relation onto itself with D' = sum / 4 and level l
// sees equal sums on both sides, whatever the codes (tie rounding too). Codes stay in 0 .. maxCode
// (D = 0 is always allowed). image is the float image the codes were quantized from.
void enforcePadCodes(const TexelSamples& samples, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes);

// The same for node relations (texel_grid.h NodeRelation): per node and channel where the float
// image satisfies the relation (within 1e-5), integer fields nearest to the fields of the codes'
// offsets (pads: the mean of their pair; corner squares: forced nested block sums), each with block sums of every level-j block (j = 1 .. l-1) multiples of
// 4^j, and code(texel) = code(base) + its combination: the box filter then maps the relation onto
// itself at every level below l and level l sees equal sums around the node (atlas_bake.h
// "Padding at nodes"). When a code would leave 0 .. maxCode the node channel's targets are scaled
// by 7/8 towards plain copies, up to 15 times, then plain copies (every field 0): returns the
// number of such scalings. (quantize does not report it yet.)
uint32_t enforceNodeCodes(const TexelSamples& samples, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes);

}  // namespace rectatlas::bake
