# render/ and shaders/ on a real Vulkan device (lavapipe in CI): label `vulkan`, so
# `ctest -L vulkan` runs exactly these. Without a device every test skips with a message.

# The lavapipe ICD, named explicitly (render_test_util.h sets VK_DRIVER_FILES / VK_ICD_FILENAMES to
# it unless already set) so that a machine with other drivers installed (the intel and radeon ICDs
# ship in the same package) still runs the tests on the CPU device they were written for.
find_file(RA_LVP_ICD NAMES lvp_icd.x86_64.json lvp_icd.json
  PATHS /usr/share/vulkan/icd.d /etc/vulkan/icd.d NO_DEFAULT_PATH)
if(NOT RA_LVP_ICD)
  set(RA_LVP_ICD "")
endif()
set(ra_render_properties TIMEOUT 600 LABELS vulkan)

# LeakSanitizer (sanitizer build): lavapipe JIT-compiles every pipeline with LLVM, and that generated
# code allocates small driver objects (56 bytes each) that the driver frees only at unload, after
# LSan's exit-time scan; their stacks end in "<unknown module>" (the JIT code), so no suppression
# can name them. Leak detection is therefore off for these tests only; ASan's and UBSan's other
# checks stay on, and the rest of the suite keeps detect_leaks=1 (scripts/test.sh).
if(RA_SANITIZE)
  # One variable only: gtest_discover_tests would split a list-valued ENVIRONMENT.
  list(APPEND ra_render_properties ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# ra_add_render_test(NAME SOURCES...): ra_add_test's contract plus the Vulkan label and environment.
function(ra_add_render_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rectatlas::render GTest::gtest_main ra_warnings ra_sanitizers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    RA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    RA_LVP_ICD="${RA_LVP_ICD}"
    RA_CLI="$<TARGET_FILE:rectatlas>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ${ra_render_properties})
endfunction()

ra_add_render_test(test_render_context test_context.cpp)
ra_add_render_test(test_render_passes test_passes.cpp)
ra_add_render_test(test_render_mip test_mip.cpp)
ra_add_render_test(test_render_image test_image.cpp)
ra_add_render_test(test_render_cli test_render_cli.cpp)
add_dependencies(test_render_cli rectatlas)
ra_add_render_test(test_render_texel_gbuffer test_texel_gbuffer.cpp)
ra_add_render_test(test_render_seam_errors test_seam_errors.cpp)
ra_add_render_test(test_verify_cli test_verify_cli.cpp)
ra_add_render_test(test_verify_band test_verify_band.cpp)
add_dependencies(test_verify_cli rectatlas)
ra_add_render_test(test_render_device_samples test_device_samples.cpp)
target_link_libraries(test_render_device_samples PRIVATE rectatlas::render_bake)
add_dependencies(test_render_device_samples rectatlas)
ra_add_render_test(test_render_device_dilation test_device_dilation.cpp)
target_link_libraries(test_render_device_dilation PRIVATE rectatlas::render_bake)
add_dependencies(test_render_device_dilation rectatlas)
