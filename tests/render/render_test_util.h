// Shared fixture of the Vulkan tests: a context with the validation layer on (always, STYLE.md),
// skipped with a message when the machine has no Vulkan device, failed when the validation layer
// reported any warning or error during the test.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "rectatlas/render/context.h"

namespace rectatlas::render::test {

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

}  // namespace rectatlas::render::test
