// Shared fixture of the Vulkan tests: a context with the validation layer on (always, STYLE.md),
// skipped with a message when the machine has no Vulkan device, failed when the validation layer
// reported any warning or error during the test.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "rectatlas/render/context.h"
#include "rectatlas/render/texel_gbuffer.h"

namespace rectatlas::render::test {

// Before any instance exists: the Vulkan loader reads the driver list when an instance is created.
// An explicit VK_DRIVER_FILES / VK_ICD_FILENAMES from the caller wins (overwrite = 0).
inline const bool kLavapipeSelected = [] {
  const char* icd = RA_LVP_ICD;
  if (icd[0] != '\0' && !std::getenv("VK_DRIVER_FILES") && !std::getenv("VK_ICD_FILENAMES")) {
    setenv("VK_DRIVER_FILES", icd, 0);
    setenv("VK_ICD_FILENAMES", icd, 0);
  }
  return true;
}();

class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ContextOptions options;
    options.validation = true;
    std::string message;
    status_ = createContext(ctx, options, &message);
    if (status_ == Status::NoVulkan || status_ == Status::NoDevice)
      GTEST_SKIP() << "skipped, " << statusName(status_) << ": " << message;
    ASSERT_EQ(status_, Status::Ok) << statusName(status_) << ": " << message;
  }

  void TearDown() override {
    destroyContext(ctx);
    if (status_ == Status::Ok) {
      EXPECT_EQ(validationMessageCount(ctx), 0u) << validationMessages(ctx);
    }
  }

  Context ctx;
  Status status_ = Status::NoDevice;
};

// VulkanTest plus the texel G-buffer's rasterizer (render/texel_gbuffer.h).
class TexelRasterizerTest : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    rasterizer = createTexelRasterizer(ctx);
  }
  void TearDown() override {
    if (ctx.device) destroyTexelRasterizer(ctx, rasterizer);
    VulkanTest::TearDown();
  }
  TexelRasterizer rasterizer;
};

// The rectatlas command line (RA_CLI) with `args`, its output dropped: the exit status, -1 when
// it did not exit normally.
inline int runCli(const std::string& args) {
  std::ostringstream command;  // (g++ 12 -Wrestrict misfires on chains of std::string +)
  command << "'" << RA_CLI << "' " << args << " > /dev/null";
  const int status = std::system(command.str().c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace rectatlas::render::test
