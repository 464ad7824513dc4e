// Always-on Vulkan error checks (STYLE.md: never assert-only). RA_VK_CHECK(call) evaluates the
// call once; any result other than VK_SUCCESS throws VulkanError whose one-line message names the
// call as written, its VkResult and where it was made. A failed Vulkan call is not a bug in the
// caller's input: device loss or exhausted memory must reach the command line as a message.
#pragma once

#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace rectatlas::render {

class VulkanError : public std::runtime_error {
 public:
  VulkanError(const std::string& message, VkResult result)
      : std::runtime_error(message), result_(result) {}
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" and so on; "VkResult(N)" for a value it does not know.
std::string vkResultName(VkResult result);

namespace detail {
[[noreturn]] void vkCheckFailed(const char* call, VkResult result, const char* file, int line);
}  // namespace detail

}  // namespace rectatlas::render

#define RA_VK_CHECK(call)                                                                \
  do {                                                                                   \
    const VkResult raVkResult_ = (call);                                                 \
    if (raVkResult_ != VK_SUCCESS)                                                       \
      ::rectatlas::render::detail::vkCheckFailed(#call, raVkResult_, __FILE__, __LINE__); \
  } while (0)
