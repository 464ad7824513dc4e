// Texture upload and MIP chains (device blits or CPU box filter).
#include "rectatlas/render/texture.h"

#include <cstring>

#include "rectatlas/core/check.h"
#include "rectatlas/render/vk_check.h"

namespace rectatlas::render {

namespace {

std::vector<std::byte> texelBytesOf(const HostImage& image, VkFormat format) {
  std::vector<std::byte> bytes;
  if (format == VK_FORMAT_R8G8B8A8_UNORM) {
    const std::vector<uint8_t> rgba = toRgba8(image);
    bytes.resize(rgba.size());
    std::memcpy(bytes.data(), rgba.data(), rgba.size());
  } else {
    RA_CHECK_EQ(int(format), int(VK_FORMAT_R32G32B32A32_SFLOAT));
    bytes.resize(image.texels.size() * sizeof(float));
    std::memcpy(bytes.data(), image.texels.data(), bytes.size());
  }
  return bytes;
}

void barrierLevel(VkCommandBuffer commands, const Image& image, uint32_t level, VkImageLayout from,
                  VkImageLayout to) {
  VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image.image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, level, 1, 0, 1};
  vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0,
                       nullptr, 0, nullptr, 1, &barrier);
}

}  // namespace

void generateMipsOnDevice(Context& context, Image& image) {
  if (image.levels < 2) return;
  VkCommandBuffer commands = beginCommands(context);
  transitionImage(commands, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  for (uint32_t l = 1; l < image.levels; ++l) {
    barrierLevel(commands, image, l - 1, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l - 1, 0, 1};
    blit.srcOffsets[1] = {int32_t(mipSize(image.width, l - 1)), int32_t(mipSize(image.height, l - 1)), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l, 0, 1};
    blit.dstOffsets[1] = {int32_t(mipSize(image.width, l)), int32_t(mipSize(image.height, l)), 1};
    vkCmdBlitImage(commands, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image.image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    barrierLevel(commands, image, l - 1, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  }
  barrierLevel(commands, image, image.levels - 1, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  image.layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  submitAndWait(context, commands);
}

Image createTexture(Context& context, const HostImage& level0, VkFormat format, MipSource mips, uint32_t levels) {
  if (mips == MipSource::Cpu) {
    const std::vector<HostImage> chain = cpuMipChain(level0, levels, format == VK_FORMAT_R8G8B8A8_UNORM);
    return createTextureFromChain(context, chain, format);
  }
  Image image = createImage(context, {level0.width, level0.height, mips == MipSource::None ? 1u : levels,
                                      format, VK_IMAGE_USAGE_SAMPLED_BIT});
  uploadImageLevel(context, image, 0, texelBytesOf(level0, format));
  if (mips == MipSource::DeviceBlit) generateMipsOnDevice(context, image);
  return image;
}

Image createTextureFromChain(Context& context, std::span<const HostImage> chain, VkFormat format) {
  RA_CHECK(!chain.empty());
  Image image = createImage(context, {chain[0].width, chain[0].height, uint32_t(chain.size()), format,
                                      VK_IMAGE_USAGE_SAMPLED_BIT});
  for (uint32_t l = 0; l < chain.size(); ++l) {
    RA_CHECK_EQ(chain[l].width, mipSize(image.width, l));
    RA_CHECK_EQ(chain[l].height, mipSize(image.height, l));
    uploadImageLevel(context, image, l, texelBytesOf(chain[l], format));
  }
  return image;
}

HostImage readTextureLevel(Context& context, Image& image, uint32_t level) {
  const std::vector<std::byte> bytes = readImageLevel(context, image, level);
  const uint32_t w = mipSize(image.width, level), h = mipSize(image.height, level);
  if (image.format == VK_FORMAT_R8G8B8A8_UNORM)
    return fromRgba8(w, h, std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  RA_CHECK_EQ(int(image.format), int(VK_FORMAT_R32G32B32A32_SFLOAT));
  HostImage out(w, h);
  std::memcpy(out.texels.data(), bytes.data(), bytes.size());
  return out;
}

}  // namespace rectatlas::render
