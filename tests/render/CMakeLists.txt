# render/ and shaders/ on a real Vulkan device (lavapipe in CI): label `vulkan`, so
# `ctest -L vulkan` runs exactly these. Without a device every test skips with a message.

# The lavapipe ICD, named explicitly so that a machine with other drivers installed (intel, radeon
# ICDs ship in the same package) still runs the tests on the CPU device they were written for.
find_file(RA_LVP_ICD lvp_icd.x86_64.json lvp_icd.json
  PATHS /usr/share/vulkan/icd.d /etc/vulkan/icd.d NO_DEFAULT_PATH)
set(ra_render_env "")
if(RA_LVP_ICD)
  list(APPEND ra_render_env "VK_ICD_FILENAMES=${RA_LVP_ICD}" "VK_DRIVER_FILES=${RA_LVP_ICD}")
endif()

# ra_add_render_test(NAME SOURCES...): ra_add_test's contract plus the Vulkan label and environment.
function(ra_add_render_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rectatlas::render GTest::gtest_main ra_warnings ra_sanitizers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    RA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 LABELS vulkan ENVIRONMENT "${ra_render_env}")
endfunction()

ra_add_render_test(test_render_context test_context.cpp)
