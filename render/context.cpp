// The owning Vulkan context: instance, validation messenger, device choice, queue, command pool.
#include "rectatlas/render/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>

#include "rectatlas/render/vk_check.h"

namespace rectatlas::render {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT /*types*/,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<ValidationLog*>(user);
  const bool error = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0;
  std::string text = std::string(error ? "error: " : "warning: ") +
                     (data && data->pMessage ? data->pMessage : "(no message)");
  std::lock_guard<std::mutex> lock(log->mutex);
  (error ? log->errors : log->warnings) += 1;
  if (log->messages.size() < ValidationLog::kMaxKept) log->messages.push_back(text);
  if (log->print) std::fprintf(stderr, "vulkan validation %s\n", text.c_str());
  return VK_FALSE;  // never abort the call: the count is what fails a test
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(ValidationLog* log) {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = onValidationMessage;
  info.pUserData = log;
  return info;
}

bool hasLayer(const char* name) {
  uint32_t count = 0;
  RA_VK_CHECK(vkEnumerateInstanceLayerProperties(&count, nullptr));
  std::vector<VkLayerProperties> layers(count);
  RA_VK_CHECK(vkEnumerateInstanceLayerProperties(&count, layers.data()));
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* deviceTypeName(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated gpu";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete gpu";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual gpu";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

// The formats every render/ target and texture uses; a device lacking one is rejected up front so
// that no later call fails half-way through a render.
std::string missingFormatFeature(VkPhysicalDevice device) {
  struct Need {
    VkFormat format;
    VkFormatFeatureFlags features;
    const char* what;
  };
  const Need needs[] = {
      {VK_FORMAT_R32G32B32A32_SFLOAT,
       VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT,
       "RGBA32F colour attachment"},
      {VK_FORMAT_R32G32B32A32_SFLOAT,
       VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT |
           VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT,
       "RGBA32F linear-filtered texture with blits"},
      {VK_FORMAT_R8G8B8A8_UNORM,
       VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT |
           VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT,
       "RGBA8 linear-filtered texture with blits"},
      {VK_FORMAT_D32_SFLOAT, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT, "D32 depth attachment"},
  };
  for (const Need& need : needs) {
    VkFormatProperties props{};
    vkGetPhysicalDeviceFormatProperties(device, need.format, &props);
    if ((props.optimalTilingFeatures & need.features) != need.features)
      return std::string("no ") + need.what;
  }
  return {};
}

}  // namespace

const char* statusName(Status status) {
  switch (status) {
    case Status::Ok: return "ok";
    case Status::NoVulkan: return "no Vulkan driver";
    case Status::NoDevice: return "no Vulkan device";
    case Status::NoMatchingDevice: return "no matching Vulkan device";
    case Status::NoValidationLayer: return "no Vulkan validation layer";
  }
  return "unknown status";
}

Status createContext(Context& context, const ContextOptions& options, std::string* message) {
  if (context.instance != VK_NULL_HANDLE)
    throw std::logic_error("createContext: the context is not empty");
  auto fail = [&](Status status, std::string text) {
    destroyContext(context);
    if (message) *message = std::move(text);
    return status;
  };

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (options.validation) {
    if (!hasLayer(kValidationLayer))
      return fail(Status::NoValidationLayer,
                  "validation requested but VK_LAYER_KHRONOS_validation is not installed "
                  "(Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    context.validation = std::make_unique<ValidationLog>();
    context.validation->print = options.printMessages;
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "rectatlas";
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "rectatlas";
  app.apiVersion = VK_API_VERSION_1_1;

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  // Chained so that instance creation and destruction are validated too.
  VkDebugUtilsMessengerCreateInfoEXT debugInfo{};
  if (options.validation) {
    debugInfo = messengerInfo(context.validation.get());
    info.pNext = &debugInfo;
  }
  const VkResult created = vkCreateInstance(&info, nullptr, &context.instance);
  if (created == VK_ERROR_INCOMPATIBLE_DRIVER || created == VK_ERROR_INITIALIZATION_FAILED) {
    context.instance = VK_NULL_HANDLE;
    return fail(Status::NoVulkan, "no Vulkan driver: vkCreateInstance returned " +
                                      vkResultName(created) +
                                      " (install mesa-vulkan-drivers for lavapipe)");
  }
  RA_VK_CHECK(created);

  if (options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(context.instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw VulkanError("vkCreateDebugUtilsMessengerEXT not found", VK_ERROR_EXTENSION_NOT_PRESENT);
    RA_VK_CHECK(create(context.instance, &debugInfo, nullptr, &context.messenger));
  }

  uint32_t count = 0;
  RA_VK_CHECK(vkEnumeratePhysicalDevices(context.instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  RA_VK_CHECK(vkEnumeratePhysicalDevices(context.instance, &count, devices.data()));
  if (devices.empty()) return fail(Status::NoDevice, "no Vulkan device: the driver lists none");

  const std::string wanted = lower(options.deviceName);
  bool anyUsable = false;
  for (VkPhysicalDevice device : devices) {
    VkPhysicalDeviceProperties props{};
    vkGetPhysicalDeviceProperties(device, &props);
    DeviceCandidate candidate{props.deviceName, props.deviceType, props.apiVersion, {}};

    uint32_t familyCount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &familyCount, families.data());
    uint32_t family = familyCount;
    for (uint32_t i = 0; i < familyCount; ++i)
      if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
        family = i;
        break;
      }

    if (props.apiVersion < VK_API_VERSION_1_1)
      candidate.rejection = "Vulkan 1.1 required";
    else if (family == familyCount)
      candidate.rejection = "no graphics queue";
    else if (std::string missing = missingFormatFeature(device); !missing.empty())
      candidate.rejection = missing;
    if (candidate.rejection.empty()) anyUsable = true;
    if (candidate.rejection.empty() && !wanted.empty() &&
        lower(candidate.name).find(wanted) == std::string::npos)
      candidate.rejection = "name does not contain '" + options.deviceName + "'";
    if (candidate.rejection.empty() && context.physicalDevice != VK_NULL_HANDLE)
      candidate.rejection = "an earlier device was chosen";
    if (candidate.rejection.empty()) {
      context.physicalDevice = device;
      context.properties = props;
      context.queueFamily = family;
    }
    context.candidates.push_back(candidate);
  }
  if (context.physicalDevice == VK_NULL_HANDLE) {
    Context seen;
    seen.candidates = context.candidates;
    const std::string list = describeDevices(seen);
    return fail(anyUsable ? Status::NoMatchingDevice : Status::NoDevice,
                std::string(anyUsable ? "no Vulkan device matches '" + options.deviceName + "'"
                                      : "no usable Vulkan device") +
                    ": " + list);
  }
  vkGetPhysicalDeviceMemoryProperties(context.physicalDevice, &context.memory);
  VkPhysicalDeviceFeatures available{};
  vkGetPhysicalDeviceFeatures(context.physicalDevice, &available);
  context.enabledFeatures.fillModeNonSolid = available.fillModeNonSolid;  // texel G-buffer edges

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = context.queueFamily;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  deviceInfo.pEnabledFeatures = &context.enabledFeatures;
  RA_VK_CHECK(vkCreateDevice(context.physicalDevice, &deviceInfo, nullptr, &context.device));
  vkGetDeviceQueue(context.device, context.queueFamily, 0, &context.queue);

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  poolInfo.queueFamilyIndex = context.queueFamily;
  RA_VK_CHECK(vkCreateCommandPool(context.device, &poolInfo, nullptr, &context.commandPool));
  if (message) message->clear();
  return Status::Ok;
}

void destroyContext(Context& context) {
  if (context.device != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(context.device);
    if (context.commandPool != VK_NULL_HANDLE)
      vkDestroyCommandPool(context.device, context.commandPool, nullptr);
    vkDestroyDevice(context.device, nullptr);
  }
  if (context.messenger != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(context.instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(context.instance, context.messenger, nullptr);
  }
  if (context.instance != VK_NULL_HANDLE) vkDestroyInstance(context.instance, nullptr);
  // The log outlives the instance: destroying the instance may still report through it.
  std::unique_ptr<ValidationLog> log = std::move(context.validation);
  std::vector<DeviceCandidate> candidates = std::move(context.candidates);
  context = Context{};
  context.validation = std::move(log);
  context.candidates = std::move(candidates);
}

uint32_t validationMessageCount(const Context& context) {
  if (!context.validation) return 0;
  std::lock_guard<std::mutex> lock(context.validation->mutex);
  return context.validation->warnings + context.validation->errors;
}

std::string validationMessages(const Context& context) {
  if (!context.validation) return {};
  std::lock_guard<std::mutex> lock(context.validation->mutex);
  std::string all;
  for (const std::string& m : context.validation->messages) all += m + "\n";
  return all;
}

std::string describeDevices(const Context& context) {
  std::string text;
  for (const DeviceCandidate& c : context.candidates) {
    if (!text.empty()) text += "; ";
    text += c.name + " [" + deviceTypeName(c.type) + "]";
    text += c.rejection.empty() ? " chosen" : " rejected: " + c.rejection;
  }
  return text.empty() ? "no devices" : text;
}

VkCommandBuffer beginCommands(Context& context) {
  VkCommandBufferAllocateInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  info.commandPool = context.commandPool;
  info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  info.commandBufferCount = 1;
  VkCommandBuffer commands = VK_NULL_HANDLE;
  RA_VK_CHECK(vkAllocateCommandBuffers(context.device, &info, &commands));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  RA_VK_CHECK(vkBeginCommandBuffer(commands, &begin));
  return commands;
}

void submitAndWait(Context& context, VkCommandBuffer commands) {
  RA_VK_CHECK(vkEndCommandBuffer(commands));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  RA_VK_CHECK(vkCreateFence(context.device, &fenceInfo, nullptr, &fence));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commands;
  const VkResult submitted = vkQueueSubmit(context.queue, 1, &submit, fence);
  const VkResult waited = submitted == VK_SUCCESS
                              ? vkWaitForFences(context.device, 1, &fence, VK_TRUE, UINT64_MAX)
                              : submitted;
  vkDestroyFence(context.device, fence, nullptr);
  vkFreeCommandBuffers(context.device, context.commandPool, 1, &commands);
  RA_VK_CHECK(submitted);
  RA_VK_CHECK(waited);
}

std::string vkResultName(VkResult result) {
  switch (result) {
#define RA_VK_RESULT(name) \
  case name: return #name;
    RA_VK_RESULT(VK_SUCCESS)
    RA_VK_RESULT(VK_NOT_READY)
    RA_VK_RESULT(VK_TIMEOUT)
    RA_VK_RESULT(VK_EVENT_SET)
    RA_VK_RESULT(VK_EVENT_RESET)
    RA_VK_RESULT(VK_INCOMPLETE)
    RA_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    RA_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    RA_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    RA_VK_RESULT(VK_ERROR_DEVICE_LOST)
    RA_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    RA_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    RA_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    RA_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    RA_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    RA_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    RA_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    RA_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    RA_VK_RESULT(VK_ERROR_UNKNOWN)
    RA_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    RA_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    RA_VK_RESULT(VK_ERROR_FRAGMENTATION)
#undef RA_VK_RESULT
    default: return "VkResult(" + std::to_string(static_cast<int>(result)) + ")";
  }
}

namespace detail {
void vkCheckFailed(const char* call, VkResult result, const char* file, int line) {
  throw VulkanError(std::string("Vulkan call failed: ") + call + " returned " +
                        vkResultName(result) + " at " + file + ":" + std::to_string(line),
                    result);
}
}  // namespace detail

}  // namespace rectatlas::render
