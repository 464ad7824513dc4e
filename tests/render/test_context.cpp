// The Vulkan context and resources: device choice with reasons, buffer and image round trips,
// errors that name the call, and a clean validation log.
#include <cctype>
#include <cstring>
#include <vector>

#include "rectatlas/render/resources.h"
#include "rectatlas/render/vk_check.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

TEST_F(VulkanTest, ChoosesADeviceAndReportsEveryCandidate) {
  ASSERT_FALSE(ctx.candidates.empty());
  int chosen = 0;
  for (const DeviceCandidate& c : ctx.candidates) chosen += c.rejection.empty();
  EXPECT_EQ(chosen, 1) << describeDevices(ctx);
  EXPECT_NE(ctx.queue, VK_NULL_HANDLE);
  EXPECT_NE(describeDevices(ctx).find("chosen"), std::string::npos);
  std::printf("devices: %s\n", describeDevices(ctx).c_str());
}

TEST(VulkanContext, NoMatchingDeviceIsAStatusWithTheReasons) {
  Context ctx;
  ContextOptions options;
  options.validation = true;
  options.deviceName = "no such device 12345";
  std::string message;
  const Status status = createContext(ctx, options, &message);
  if (status == Status::NoVulkan || status == Status::NoDevice) GTEST_SKIP() << message;
  EXPECT_EQ(status, Status::NoMatchingDevice);
  EXPECT_NE(message.find("rejected: name does not contain"), std::string::npos) << message;
  EXPECT_EQ(ctx.instance, VK_NULL_HANDLE);
  destroyContext(ctx);
  EXPECT_EQ(validationMessageCount(ctx), 0u) << validationMessages(ctx);
}

TEST(VulkanContext, DeviceChosenByCaseInsensitiveNameSubstring) {
  Context probe;
  std::string message;
  if (createContext(probe, {}, &message) != Status::Ok) GTEST_SKIP() << message;
  const std::string name = probe.properties.deviceName;
  destroyContext(probe);

  Context ctx;
  ContextOptions options;
  options.validation = true;
  options.deviceName = name.substr(0, 3);
  for (char& c : options.deviceName) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  ASSERT_EQ(createContext(ctx, options, &message), Status::Ok) << message;
  EXPECT_EQ(std::string(ctx.properties.deviceName), name);
  destroyContext(ctx);
  EXPECT_EQ(validationMessageCount(ctx), 0u) << validationMessages(ctx);
}

TEST(VulkanCheck, NamesTheCallAndTheResult) {
  try {
    RA_VK_CHECK(VK_ERROR_OUT_OF_DEVICE_MEMORY);
    FAIL() << "RA_VK_CHECK did not throw";
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result(), VK_ERROR_OUT_OF_DEVICE_MEMORY);
    EXPECT_NE(std::string(e.what()).find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test_context.cpp"), std::string::npos) << e.what();
  }
  EXPECT_EQ(vkResultName(static_cast<VkResult>(-12345)), "VkResult(-12345)");
}

// Must-fail for the log itself: a call that breaks a valid-usage rule is counted, so a clean log in
// the other tests means something.
TEST(VulkanValidation, CountsAValidUsageError) {
  Context ctx;
  ContextOptions options;
  options.validation = true;
  options.printMessages = false;
  std::string message;
  const Status status = createContext(ctx, options, &message);
  if (status == Status::NoVulkan || status == Status::NoDevice) GTEST_SKIP() << message;
  ASSERT_EQ(status, Status::Ok) << message;
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 64;
  info.usage = 0;  // VUID-VkBufferCreateInfo-usage-requiredbitmask
  VkBuffer buffer = VK_NULL_HANDLE;
  if (vkCreateBuffer(ctx.device, &info, nullptr, &buffer) == VK_SUCCESS)
    vkDestroyBuffer(ctx.device, buffer, nullptr);
  EXPECT_GE(validationMessageCount(ctx), 1u);
  EXPECT_NE(validationMessages(ctx).find("usage"), std::string::npos) << validationMessages(ctx);
  destroyContext(ctx);
}

TEST_F(VulkanTest, BufferRoundTrip) {
  std::vector<uint32_t> values(1000);
  for (uint32_t i = 0; i < values.size(); ++i) values[i] = i * 2654435761u;
  Buffer buffer = createBufferWithData(ctx, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                       std::as_bytes(std::span(values)));
  const std::vector<std::byte> back = readBuffer(ctx, buffer);
  ASSERT_EQ(back.size(), values.size() * 4);
  EXPECT_EQ(std::memcmp(back.data(), values.data(), back.size()), 0);
  destroyBuffer(ctx, buffer);
}

TEST_F(VulkanTest, ImageRoundTripEveryLevel) {
  for (VkFormat format : {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM}) {
    Image image = createImage(ctx, {13, 6, 0, format, VK_IMAGE_USAGE_SAMPLED_BIT});
    EXPECT_EQ(image.levels, 4u);  // 13x6, 6x3, 3x1, 1x1
    std::vector<std::vector<std::byte>> levels;
    for (uint32_t l = 0; l < image.levels; ++l) {
      std::vector<std::byte> texels(mipSize(13, l) * mipSize(6, l) * texelBytes(format));
      for (size_t i = 0; i < texels.size(); ++i) texels[i] = std::byte((i * 7 + l * 31) & 0xff);
      uploadImageLevel(ctx, image, l, texels);
      levels.push_back(texels);
    }
    for (uint32_t l = 0; l < image.levels; ++l)
      EXPECT_EQ(readImageLevel(ctx, image, l), levels[l]) << "format " << format << " level " << l;
    EXPECT_EQ(image.layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    destroyImage(ctx, image);
  }
}

}  // namespace
}  // namespace rectatlas::render::test
