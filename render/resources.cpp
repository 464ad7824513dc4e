// Buffers, images, staging uploads and read-backs; one memory allocation per resource.
#include "rectatlas/render/resources.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "rectatlas/core/check.h"
#include "rectatlas/render/vk_check.h"

namespace rectatlas::render {

uint32_t findMemoryType(const Context& context, uint32_t typeBits, VkMemoryPropertyFlags required) {
  for (uint32_t i = 0; i < context.memory.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (context.memory.memoryTypes[i].propertyFlags & required) == required)
      return i;
  throw VulkanError("no Vulkan memory type with properties " + std::to_string(required) +
                        " among type bits " + std::to_string(typeBits),
                    VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

namespace {

VkDeviceMemory allocate(Context& context, const VkMemoryRequirements& req, VkMemoryPropertyFlags flags) {
  VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = req.size;
  info.memoryTypeIndex = findMemoryType(context, req.memoryTypeBits, flags);
  VkDeviceMemory memory = VK_NULL_HANDLE;
  RA_VK_CHECK(vkAllocateMemory(context.device, &info, nullptr, &memory));
  return memory;
}

VkImageAspectFlags aspectOf(VkFormat format) {
  return format == VK_FORMAT_D32_SFLOAT ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

}  // namespace

Buffer createBuffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible) {
  RA_CHECK_GT(size, 0u);
  Buffer buffer;
  buffer.size = size;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  RA_VK_CHECK(vkCreateBuffer(context.device, &info, nullptr, &buffer.buffer));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(context.device, buffer.buffer, &req);
  buffer.memory = allocate(context, req,
                           hostVisible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                       : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  RA_VK_CHECK(vkBindBufferMemory(context.device, buffer.buffer, buffer.memory, 0));
  if (hostVisible) RA_VK_CHECK(vkMapMemory(context.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped));
  return buffer;
}

void destroyBuffer(Context& context, Buffer& buffer) {
  if (buffer.buffer != VK_NULL_HANDLE) vkDestroyBuffer(context.device, buffer.buffer, nullptr);
  if (buffer.memory != VK_NULL_HANDLE) vkFreeMemory(context.device, buffer.memory, nullptr);
  buffer = Buffer{};
}

Buffer createBufferWithData(Context& context, VkBufferUsageFlags usage, std::span<const std::byte> bytes) {
  Buffer staging = createBuffer(context, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  std::memcpy(staging.mapped, bytes.data(), bytes.size());
  Buffer buffer = createBuffer(context, bytes.size(), usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  VkCommandBuffer commands = beginCommands(context);
  const VkBufferCopy region{0, 0, bytes.size()};
  vkCmdCopyBuffer(commands, staging.buffer, buffer.buffer, 1, &region);
  submitAndWait(context, commands);
  destroyBuffer(context, staging);
  return buffer;
}

std::vector<std::byte> readBuffer(Context& context, const Buffer& buffer) {
  Buffer staging = createBuffer(context, buffer.size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  VkCommandBuffer commands = beginCommands(context);
  const VkBufferCopy region{0, 0, buffer.size};
  vkCmdCopyBuffer(commands, buffer.buffer, staging.buffer, 1, &region);
  submitAndWait(context, commands);
  std::vector<std::byte> bytes(buffer.size);
  std::memcpy(bytes.data(), staging.mapped, bytes.size());
  destroyBuffer(context, staging);
  return bytes;
}

uint32_t mipLevelCount(uint32_t width, uint32_t height) {
  uint32_t levels = 1;
  for (uint32_t s = std::max(width, height); s > 1; s >>= 1) ++levels;
  return levels;
}

uint32_t mipSize(uint32_t size, uint32_t level) { return std::max(1u, size >> level); }

uint32_t texelBytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32_UINT: return 4;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: break;
  }
  throw VulkanError("render/: unsupported format " + std::to_string(format), VK_ERROR_FORMAT_NOT_SUPPORTED);
}

Image createImage(Context& context, const ImageDesc& desc) {
  RA_CHECK(desc.width > 0 && desc.height > 0);
  Image image;
  image.format = desc.format;
  image.width = desc.width;
  image.height = desc.height;
  image.levels = desc.levels == 0 ? mipLevelCount(desc.width, desc.height) : desc.levels;
  RA_CHECK_LE(image.levels, mipLevelCount(desc.width, desc.height));
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = desc.format;
  info.extent = {desc.width, desc.height, 1};
  info.mipLevels = image.levels;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = desc.usage | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  RA_VK_CHECK(vkCreateImage(context.device, &info, nullptr, &image.image));
  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(context.device, image.image, &req);
  image.memory = allocate(context, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  RA_VK_CHECK(vkBindImageMemory(context.device, image.image, image.memory, 0));

  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = image.image;
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = desc.format;
  view.subresourceRange = {aspectOf(desc.format), 0, image.levels, 0, 1};
  RA_VK_CHECK(vkCreateImageView(context.device, &view, nullptr, &image.view));
  return image;
}

void destroyImage(Context& context, Image& image) {
  if (image.view != VK_NULL_HANDLE) vkDestroyImageView(context.device, image.view, nullptr);
  if (image.image != VK_NULL_HANDLE) vkDestroyImage(context.device, image.image, nullptr);
  if (image.memory != VK_NULL_HANDLE) vkFreeMemory(context.device, image.memory, nullptr);
  image = Image{};
}

void transitionImage(VkCommandBuffer commands, Image& image, VkImageLayout to) {
  VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.oldLayout = image.layout;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image.image;
  barrier.subresourceRange = {aspectOf(image.format), 0, image.levels, 0, 1};
  vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                       0, 0, nullptr, 0, nullptr, 1, &barrier);
  image.layout = to;
}

void uploadImageLevel(Context& context, Image& image, uint32_t level, std::span<const std::byte> texels) {
  RA_CHECK_LT(level, image.levels);
  const uint32_t w = mipSize(image.width, level), h = mipSize(image.height, level);
  const VkDeviceSize bytes = VkDeviceSize(w) * h * texelBytes(image.format);
  RA_CHECK_EQ(texels.size(), bytes);
  Buffer staging = createBuffer(context, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  std::memcpy(staging.mapped, texels.data(), bytes);
  VkCommandBuffer commands = beginCommands(context);
  // Levels other than `level` keep their contents: UNDEFINED only when nothing was written yet.
  transitionImage(commands, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  VkBufferImageCopy region{};
  region.imageSubresource = {aspectOf(image.format), level, 0, 1};
  region.imageExtent = {w, h, 1};
  vkCmdCopyBufferToImage(commands, staging.buffer, image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  transitionImage(commands, image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  submitAndWait(context, commands);
  destroyBuffer(context, staging);
}

std::vector<std::byte> readImageLevel(Context& context, Image& image, uint32_t level) {
  RA_CHECK_LT(level, image.levels);
  const uint32_t w = mipSize(image.width, level), h = mipSize(image.height, level);
  const VkDeviceSize bytes = VkDeviceSize(w) * h * texelBytes(image.format);
  Buffer staging = createBuffer(context, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  const VkImageLayout before = image.layout;
  VkCommandBuffer commands = beginCommands(context);
  if (before != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
    transitionImage(commands, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
  VkBufferImageCopy region{};
  region.imageSubresource = {aspectOf(image.format), level, 0, 1};
  region.imageExtent = {w, h, 1};
  vkCmdCopyImageToBuffer(commands, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &region);
  if (before != VK_IMAGE_LAYOUT_UNDEFINED && before != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
    transitionImage(commands, image, before);
  submitAndWait(context, commands);
  std::vector<std::byte> out(bytes);
  std::memcpy(out.data(), staging.mapped, bytes);
  destroyBuffer(context, staging);
  return out;
}

}  // namespace rectatlas::render
