// Dilation on the device (device_dilation.h; issue 6 item 6, paper Fig. 13): bake's layered
// dilation (bake/bake_image.h dilateTexels) as shaders/dilate.comp on work lists: a seed dispatch
// per phase, then per layer the indirect size of its list and the layer itself (means, marking,
// queueing the next layer); layers submitted in batches whose per-layer list lengths tell the host when a
// phase has run out of texels.
#include "rectatlas/render/device_dilation.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "pipeline_util.h"
#include "rectatlas/core/check.h"
#include "rectatlas/render/resources.h"
#include "rectatlas/render/vk_check.h"
#include "rectatlas/shaders/dilate.comp.h"
#include "shared.h"

namespace rectatlas::render {

namespace {

using PushConstants = shader::DilatePushConstants;
static_assert(sizeof(PushConstants) == 28);
static_assert(RA_NO_PATCH == bake::kNoPatch);

constexpr uint32_t kBindings = 8;
// Layers per submission: the first batches are short (most atlases need a few layers inside
// patches), later ones longer (wide gutters outside every patch); a layer after a phase's last one
// costs two empty dispatches.
constexpr uint32_t kFirstBatch = 8, kMaxBatch = 64;

// Storage buffer holding `bytes` (or uninitialized `size` bytes when bytes is empty): mapped
// host memory on a device whose memory is the host's (lavapipe, integrated), else device-local
// memory filled through staging.
Buffer storageBuffer(Context& context, bool unified, VkDeviceSize size, std::span<const std::byte> bytes) {
  const VkBufferUsageFlags usage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  if (unified) {
    Buffer buffer = createBuffer(context, size, usage, true);
    if (!bytes.empty()) std::memcpy(buffer.mapped, bytes.data(), bytes.size());
    return buffer;
  }
  if (bytes.empty()) return createBuffer(context, size, usage, false);
  return createBufferWithData(context, usage, bytes);
}

template <typename T>
std::span<const std::byte> bytesOf(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

}  // namespace

TexelDilator createTexelDilator(Context& context) {
  uint32_t familyCount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice, &familyCount, nullptr);
  std::vector<VkQueueFamilyProperties> families(familyCount);
  vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice, &familyCount, families.data());
  if (context.queueFamily >= familyCount || !(families[context.queueFamily].queueFlags & VK_QUEUE_COMPUTE_BIT))
    throw VulkanError("render: the context's queue family " + std::to_string(context.queueFamily) +
                          " has no compute (dilation on the device)",
                      VK_ERROR_FEATURE_NOT_PRESENT);
  TexelDilator d;
  VkDescriptorSetLayoutBinding bindings[kBindings]{};
  for (uint32_t b = 0; b < kBindings; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  setInfo.bindingCount = kBindings;
  setInfo.pBindings = bindings;
  RA_VK_CHECK(vkCreateDescriptorSetLayout(context.device, &setInfo, nullptr, &d.setLayout));

  const VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(PushConstants)};
  VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &d.setLayout;
  layoutInfo.pushConstantRangeCount = 1;
  layoutInfo.pPushConstantRanges = &range;
  RA_VK_CHECK(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &d.pipelineLayout));

  VkShaderModule module = detail::createShaderModule(context, kDilateCompSpirv, sizeof(kDilateCompSpirv));
  VkComputePipelineCreateInfo pipelineInfo{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  pipelineInfo.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  pipelineInfo.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pipelineInfo.stage.module = module;
  pipelineInfo.stage.pName = "main";
  pipelineInfo.layout = d.pipelineLayout;
  const VkResult created =
      vkCreateComputePipelines(context.device, VK_NULL_HANDLE, 1, &pipelineInfo, nullptr, &d.pipeline);
  vkDestroyShaderModule(context.device, module, nullptr);
  RA_VK_CHECK(created);

  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * kBindings};
  VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  poolInfo.maxSets = 2;
  poolInfo.poolSizeCount = 1;
  poolInfo.pPoolSizes = &size;
  RA_VK_CHECK(vkCreateDescriptorPool(context.device, &poolInfo, nullptr, &d.pool));
  return d;
}

void destroyTexelDilator(Context& context, TexelDilator& d) {
  if (d.pool != VK_NULL_HANDLE) vkDestroyDescriptorPool(context.device, d.pool, nullptr);
  if (d.pipeline != VK_NULL_HANDLE) vkDestroyPipeline(context.device, d.pipeline, nullptr);
  if (d.pipelineLayout != VK_NULL_HANDLE) vkDestroyPipelineLayout(context.device, d.pipelineLayout, nullptr);
  if (d.setLayout != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(context.device, d.setLayout, nullptr);
  d = TexelDilator{};
}

void dilateOnDevice(Context& context, const TexelDilator& dilator, const bake::DilationInput& input,
                    bake::Image& image, DeviceDilationStats* stats, uint32_t maxLayers) {
  const auto t0 = std::chrono::steady_clock::now();
  const uint32_t w = input.width, h = input.height, ch = image.channels;
  const uint64_t n = uint64_t(w) * h;
  RA_CHECK_EQ(image.width, w);
  RA_CHECK_EQ(image.height, h);
  RA_CHECK_GE(ch, 1u);
  RA_CHECK_EQ(input.filled.size(), n);
  RA_CHECK_EQ(input.owner.size(), n);
  DeviceDilationStats st;
  if (n == 0) {
    if (stats) *stats = st;
    return;
  }
  const uint64_t valueBytes = n * ch * sizeof(float);
  if (valueBytes > context.properties.limits.maxStorageBufferRange || n * ch > 0xffffffffull)
    throw VulkanError("render: dilation of " + std::to_string(w) + " x " + std::to_string(h) + " x " +
                          std::to_string(ch) + " floats exceeds the device's maxStorageBufferRange " +
                          std::to_string(context.properties.limits.maxStorageBufferRange),
                      VK_ERROR_OUT_OF_DEVICE_MEMORY);
  const bool unified = context.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ||
                       context.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU;

  std::vector<uint32_t> filled(n), queuedInit(n);  // layer 0: given; the given are queued
  for (uint64_t t = 0; t < n; ++t) {
    filled[t] = input.filled[t] ? 0u : 0xffffffffu;
    queuedInit[t] = input.filled[t] ? 1u : 0u;
  }
  Buffer values = storageBuffer(context, unified, valueBytes, bytesOf(image.pixels));
  Buffer filledBuffer = storageBuffer(context, unified, n * 4, bytesOf(filled));
  Buffer queued = storageBuffer(context, unified, n * 4, bytesOf(queuedInit));
  Buffer owner = storageBuffer(context, unified, n * 4, bytesOf(input.owner));
  Buffer lists[2] = {storageBuffer(context, unified, n * 4, {}), storageBuffer(context, unified, n * 4, {})};
  Buffer counts = createBuffer(context, (kMaxBatch + 1) * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  Buffer args = createBuffer(context, kMaxBatch * sizeof(VkDispatchIndirectCommand),
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, false);

  // Set s reads lists[s] and appends to lists[1 - s].
  RA_VK_CHECK(vkResetDescriptorPool(context.device, dilator.pool, 0));
  VkDescriptorSet sets[2];
  const VkDescriptorSetLayout layouts[2] = {dilator.setLayout, dilator.setLayout};
  VkDescriptorSetAllocateInfo allocInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  allocInfo.descriptorPool = dilator.pool;
  allocInfo.descriptorSetCount = 2;
  allocInfo.pSetLayouts = layouts;
  RA_VK_CHECK(vkAllocateDescriptorSets(context.device, &allocInfo, sets));
  VkDescriptorBufferInfo infos[2][kBindings];
  VkWriteDescriptorSet writes[2 * kBindings];
  for (uint32_t s = 0; s < 2; ++s) {
    infos[s][RA_DILATE_BINDING_VALUES] = {values.buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_FILLED] = {filledBuffer.buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_QUEUED] = {queued.buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_OWNER] = {owner.buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_LIST_IN] = {lists[s].buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_LIST_OUT] = {lists[1 - s].buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_COUNTS] = {counts.buffer, 0, VK_WHOLE_SIZE};
    infos[s][RA_DILATE_BINDING_ARGS] = {args.buffer, 0, VK_WHOLE_SIZE};
    for (uint32_t b = 0; b < kBindings; ++b) {
      VkWriteDescriptorSet& write = writes[s * kBindings + b];
      write = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      write.dstSet = sets[s];
      write.dstBinding = b;
      write.descriptorCount = 1;
      write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      write.pBufferInfo = &infos[s][b];
    }
  }
  vkUpdateDescriptorSets(context.device, 2 * kBindings, writes, 0, nullptr);

  uint32_t* count = static_cast<uint32_t*>(counts.mapped);
  uint32_t parity = 0;  // the list the next layer reads: lists[parity], through sets[parity]
  VkCommandBuffer commands = VK_NULL_HANDLE;
  uint32_t layerNumber = 0;  // of the last layer recorded, over both phases
  const auto dispatch = [&](uint32_t mode, uint32_t anywhere, uint32_t slot) {
    vkCmdBindDescriptorSets(commands, VK_PIPELINE_BIND_POINT_COMPUTE, dilator.pipelineLayout, 0, 1, &sets[parity],
                            0, nullptr);
    const PushConstants push{w, h, ch, anywhere, slot, mode, layerNumber};
    vkCmdPushConstants(commands, dilator.pipelineLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
    if (mode == RA_DILATE_SEED)
      vkCmdDispatch(commands, (w + RA_DILATE_GROUP - 1) / RA_DILATE_GROUP, h, 1);
    else if (mode == RA_DILATE_ARGS)
      vkCmdDispatch(commands, 1, 1, 1);
    else
      vkCmdDispatchIndirect(commands, args.buffer, slot * sizeof(VkDispatchIndirectCommand));
    ++st.dispatches;
    // What this dispatch wrote is read by the next one (as data or as its indirect size).
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                            VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_HOST_READ_BIT |
                            VK_ACCESS_TRANSFER_READ_BIT;
    vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT |
                             VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         0, 1, &barrier, 0, nullptr, 0, nullptr);
  };
  const auto begin = [&] {
    commands = beginCommands(context);
    vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_COMPUTE, dilator.pipeline);
  };
  const auto submit = [&] {
    submitAndWait(context, commands);
    commands = VK_NULL_HANDLE;
    ++st.submissions;
  };
  for (uint32_t anywhere = 0; anywhere < 2; ++anywhere) {
    uint32_t layers = 0, batch = kFirstBatch;
    if (maxLayers == 0) continue;
    std::fill_n(count, kMaxBatch + 1, 0u);
    begin();
    dispatch(RA_DILATE_SEED, anywhere, 0);  // into lists[1 - parity], count[0]
    parity = 1 - parity;
    bool done = false;
    while (true) {
      const uint32_t b = std::min(batch, maxLayers - layers);
      for (uint32_t k = 0; k < b; ++k) {
        ++layerNumber;
        dispatch(RA_DILATE_ARGS, anywhere, k);
        dispatch(RA_DILATE_LAYER, anywhere, k);  // into lists[1 - parity], count[k + 1]
        parity = 1 - parity;
      }
      submit();
      for (uint32_t k = 0; k < b && !done; ++k) {
        if (count[k] == 0) {
          done = true;
          break;
        }
        ++layers;
        st.layers.texels += count[k];
      }
      if (done) break;
      const uint32_t pending = count[b];  // the next layer, in lists[parity]
      if (pending == 0) break;
      std::fill_n(count, kMaxBatch + 1, 0u);
      count[0] = pending;
      begin();
      if (layers == maxLayers) {  // cut short: the queued texels are left to the next phase
        dispatch(RA_DILATE_ARGS, anywhere, 0);
        dispatch(RA_DILATE_UNQUEUE, anywhere, 0);
        submit();
        break;
      }
      batch = std::min(2 * batch, kMaxBatch);
    }
    (anywhere ? st.layers.anywhere : st.layers.withinPatch) = layers;
  }

  if (unified) {
    std::memcpy(image.pixels.data(), values.mapped, valueBytes);
  } else {
    const std::vector<std::byte> bytes = readBuffer(context, values);
    std::memcpy(image.pixels.data(), bytes.data(), valueBytes);
  }
  destroyBuffer(context, args);
  destroyBuffer(context, counts);
  destroyBuffer(context, lists[1]);
  destroyBuffer(context, lists[0]);
  destroyBuffer(context, owner);
  destroyBuffer(context, queued);
  destroyBuffer(context, filledBuffer);
  destroyBuffer(context, values);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
}

}  // namespace rectatlas::render
