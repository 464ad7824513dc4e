// The owning Vulkan context of render/: one instance without any surface extension, an optional
// validation layer with a debug messenger that counts what it reports, one physical device chosen
// by name or the first usable one, a logical device with one graphics queue and a command pool.
// Plain struct plus createContext / destroyContext (niagara style); it owns every handle in it.
//
// Headless by construction: no VK_KHR_surface, no window system, so Mesa lavapipe (a CPU device)
// works without a display or a GPU.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace rectatlas::render {

// Expected outcomes of createContext that the caller reports (STYLE.md: a status, not a crash).
enum class Status {
  Ok,
  NoVulkan,                // vkCreateInstance found no driver (no ICD installed)
  NoDevice,                // no physical device, or none with a graphics queue
  NoMatchingDevice,        // devices exist but none matches ContextOptions::deviceName
  NoValidationLayer,       // validation was requested and VK_LAYER_KHRONOS_validation is missing
};
const char* statusName(Status status);

struct ContextOptions {
  bool validation = false;       // enable VK_LAYER_KHRONOS_validation + a debug messenger
  std::string deviceName;        // case-insensitive substring of deviceName; empty: first usable
  bool printMessages = true;     // also print each validation message to stderr
};

// What the validation layer said. Messages of severity warning or error are counted (tests fail
// on any); info and verbose are not requested. The messenger callback may run on any thread.
struct ValidationLog {
  std::mutex mutex;
  uint32_t warnings = 0;
  uint32_t errors = 0;
  std::vector<std::string> messages;  // the first kMaxKept messages, "error: ..." / "warning: ..."
  bool print = true;
  static constexpr size_t kMaxKept = 32;
};

// One physical device seen by createContext, and why it was not taken (empty when chosen).
struct DeviceCandidate {
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t apiVersion = 0;
  std::string rejection;
};

struct Context {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  VkPhysicalDeviceFeatures enabledFeatures{};  // fillModeNonSolid when the device has it
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  std::vector<DeviceCandidate> candidates;   // every device seen, in enumeration order
  std::unique_ptr<ValidationLog> validation; // null when validation is off; stable address
};

// Creates the context in `context` (which must be empty). Returns Status::Ok, or an expected
// failure with a one-line explanation in *message (devices seen and why each was rejected).
// Unexpected Vulkan failures throw VulkanError. On any non-Ok status the context is left empty.
Status createContext(Context& context, const ContextOptions& options, std::string* message);

// Waits for the device to be idle and destroys everything; safe on an empty context.
void destroyContext(Context& context);

// Warnings + errors reported so far by the validation layer (0 when validation is off).
uint32_t validationMessageCount(const Context& context);
// All kept messages, one per line (for a test failure message).
std::string validationMessages(const Context& context);

// "llvmpipe (LLVM 15.0.6, 256 bits) [cpu]" and below it each rejected device with the reason.
std::string describeDevices(const Context& context);

// One-shot command buffers: begin allocates and begins; submitAndWait ends, submits, waits on a
// fence and frees. Every render/ operation is synchronous at this scale (tests, CLI, verify).
VkCommandBuffer beginCommands(Context& context);
void submitAndWait(Context& context, VkCommandBuffer commands);

}  // namespace rectatlas::render
