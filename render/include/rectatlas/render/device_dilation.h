// Dilation on the device (issue 6, item 6): bake/'s layered dilation (bake/bake_image.h
// dilateTexels, finishTexels' step 3, which makes every texel defined so that bilinear lookup at
// every MIP level reads no undefined texel; paper Fig. 13) as a compute shader (shaders/
// dilate.comp) with the coverage mask (bake::DilationInput: filled, owner) as input. Each layer is
// a work list that ping-pongs between two buffers: one dispatch computes the layer's means, marks
// it filled and queues the next layer (another sizes the indirect dispatches), so a layer costs
// its own texels, not the whole image (one dispatch per layer over the whole image,
// the first version, was 900-2800x slower than the CPU at 1024^2 on lavapipe: 186 layers of 1M
// invocations). Same texels as the CPU: each texel sums the same neighbours in the same order and
// divides by their count, in float; on lavapipe (LLVM, IEEE division) the result is bit-identical
// (tests/render/test_device_dilation). Vulkan allows OpFDiv 2.5 ULP, so another device may differ
// by that much per layer (a mean keeps the error relative to the largest input value: about
// 3 ULP per layer at most).
//
// Lives in rectatlas_render_bake (with device_texel_samples.h) so that render/ needs no bake/ and
// bake/ no Vulkan. `rectatlas bake --dilation device` uses it through bake::ScopedDilator.
#pragma once

#include <cstdint>
#include <limits>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/render/context.h"

namespace rectatlas::render {

// The compute pipeline and its descriptor pool (two sets: list A -> B and B -> A).
struct TexelDilator {
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
};
// \throw VulkanError (VK_ERROR_FEATURE_NOT_PRESENT) when the context's queue has no compute.
TexelDilator createTexelDilator(Context& context);
void destroyTexelDilator(Context& context, TexelDilator& dilator);

struct DeviceDilationStats {
  double seconds = 0;          // the whole call: buffers, upload, dispatches, read-back
  bake::DilationLayers layers; // as dilateTexels counts them (texels: filled by both phases)
  uint32_t dispatches = 0;     // seeds, and 2 per layer recorded (the empty ones that end a phase too)
  uint32_t submissions = 0;    // command buffers submitted (a batch of layers each)
};

// dilateTexels on the device: fills image's texels that input marks unfilled. maxLayers limits
// each phase to that many layers (the must-fail test: one layer short leaves texels at their
// input value); the default runs each phase until a layer fills nothing.
// \pre image is input.width x input.height with at least 1 channel.
// \throw VulkanError on a failed Vulkan call, or an image larger than the device's storage
// buffer range (VK_ERROR_OUT_OF_DEVICE_MEMORY).
void dilateOnDevice(Context& context, const TexelDilator& dilator, const bake::DilationInput& input,
                    bake::Image& image, DeviceDilationStats* stats = nullptr,
                    uint32_t maxLayers = std::numeric_limits<uint32_t>::max());

}  // namespace rectatlas::render
