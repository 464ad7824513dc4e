// Textures: a host image uploaded as RGBA8 UNORM or RGBA32F with a MIP chain made on the device
// by linear blits, uploaded from a CPU chain, or absent. Read-back of any level for comparison.
#pragma once

#include <span>
#include <vector>

#include "rectatlas/render/context.h"
#include "rectatlas/render/host_image.h"
#include "rectatlas/render/resources.h"

namespace rectatlas::render {

enum class MipSource {
  None,        // level 0 only
  DeviceBlit,  // levels 1.. by vkCmdBlitImage with VK_FILTER_LINEAR from the level above
  Cpu,         // cpuMipChain (rounded to 8 bits per level for RGBA8)
};

// format: VK_FORMAT_R8G8B8A8_UNORM (values rounded as toRgba8) or VK_FORMAT_R32G32B32A32_SFLOAT.
// levels = 0: the full chain (ignored for MipSource::None). The image ends in
// SHADER_READ_ONLY_OPTIMAL with usage SAMPLED | TRANSFER_SRC | TRANSFER_DST.
Image createTexture(Context& context, const HostImage& level0, VkFormat format, MipSource mips,
                    uint32_t levels = 0);
// A texture whose every level is given (level l of size mipSize(w, l) x mipSize(h, l)).
Image createTextureFromChain(Context& context, std::span<const HostImage> chain, VkFormat format);

// Fills levels 1.. of `image` from level 0 by successive linear blits, on the device.
void generateMipsOnDevice(Context& context, Image& image);

// One level read back as a host image (RGBA8 converted as fromRgba8).
HostImage readTextureLevel(Context& context, Image& image, uint32_t level);

}  // namespace rectatlas::render
