// Buffers and images of render/ with their memory. VMA is not packaged in Debian, so this is the
// small allocator the scale calls for: one VkDeviceMemory per resource (a render uses a handful),
// chosen by findMemoryType. Uploads go through a host-visible staging buffer; read-backs copy to
// one and return host data. Every function here is synchronous (submits and waits).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "rectatlas/render/context.h"

namespace rectatlas::render {

// Index of a memory type allowed by typeBits with all of `required`; throws VulkanError
// (VK_ERROR_OUT_OF_DEVICE_MEMORY) when there is none.
uint32_t findMemoryType(const Context& context, uint32_t typeBits, VkMemoryPropertyFlags required);

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // persistently mapped when host-visible, else null
};

// hostVisible: HOST_VISIBLE | HOST_COHERENT memory, mapped; else DEVICE_LOCAL.
Buffer createBuffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible);
void destroyBuffer(Context& context, Buffer& buffer);
// A device-local buffer with `bytes` copied in through staging (usage gets TRANSFER_DST added).
Buffer createBufferWithData(Context& context, VkBufferUsageFlags usage, std::span<const std::byte> bytes);
// Copies the whole buffer back to the host.
std::vector<std::byte> readBuffer(Context& context, const Buffer& buffer);

// A 2D image with one view over all its MIP levels.
struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, levels = 1;
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;  // the layout of every level between calls
};

struct ImageDesc {
  uint32_t width = 0, height = 0;
  uint32_t levels = 1;  // 0: the full chain down to 1x1 (mipLevelCount)
  VkFormat format = VK_FORMAT_R32G32B32A32_SFLOAT;
  VkImageUsageFlags usage = 0;
};
Image createImage(Context& context, const ImageDesc& desc);
void destroyImage(Context& context, Image& image);

// Number of levels of a full MIP chain: floor(log2(max(w, h))) + 1.
uint32_t mipLevelCount(uint32_t width, uint32_t height);
// Size of level `level` (each halving rounds down, never below 1), as Vulkan defines it.
uint32_t mipSize(uint32_t size, uint32_t level);
// Bytes per texel of the formats render/ uses (RGBA8 unorm/srgb: 4, RGBA32F: 16, D32: 4).
uint32_t texelBytes(VkFormat format);

// Records a full-image layout transition of every level with conservative access masks.
void transitionImage(VkCommandBuffer commands, Image& image, VkImageLayout to);

// Copies tightly packed texels (texelBytes(format) each, rows top first) into one level.
// Leaves the image in SHADER_READ_ONLY_OPTIMAL.
void uploadImageLevel(Context& context, Image& image, uint32_t level, std::span<const std::byte> texels);
// Reads one level back as tightly packed texels, rows top first. Leaves the layout as it was
// (UNDEFINED images become TRANSFER_SRC_OPTIMAL).
std::vector<std::byte> readImageLevel(Context& context, Image& image, uint32_t level);

}  // namespace rectatlas::render
