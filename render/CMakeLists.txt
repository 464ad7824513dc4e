# render: headless Vulkan (Mesa lavapipe in CI) = core + Vulkan. Offscreen float targets, texture
# upload and MIP chains, the seam-verification passes of DESIGN.md, image diff and PNG output.
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake package config references the tools of
# openimageio-tools (/usr/bin/iconvert, ...) and fails without them (as in bake/).
find_package(PkgConfig REQUIRED)
pkg_check_modules(RA_RENDER_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# Vulkan structs are written `VkFooCreateInfo info{VK_STRUCTURE_TYPE_...};` so that sType can never
# be forgotten and every other member is zero; -Wextra would flag each such line. Linked after
# ra_warnings so that the flag follows -Wextra on the command line (clang honours the last one).
add_library(ra_vulkan_style INTERFACE)
target_compile_options(ra_vulkan_style INTERFACE -Wno-missing-field-initializers)

add_library(rectatlas_render STATIC
  camera.cpp
  context.cpp
  display_mesh.cpp
  host_image.cpp
  image_diff.cpp
  pipeline_util.cpp
  renderer.cpp
  resources.cpp
  seam_errors.cpp
  texel_gbuffer.cpp
  texture.cpp
  verify_band.cpp
)
add_library(rectatlas::render ALIAS rectatlas_render)
target_include_directories(rectatlas_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rectatlas_render
  PUBLIC rectatlas::core rectatlas::shaders Vulkan::Vulkan glm::glm
  PRIVATE PkgConfig::RA_RENDER_OIIO ra_warnings ra_vulkan_style ra_sanitizers)

# rectatlas_render_bake: the bridge from the texel G-buffer to bake/'s texel sample points
# (device_texel_samples.h), kept apart so that render/ needs no bake/ and bake/ no Vulkan.
add_library(rectatlas_render_bake STATIC device_dilation.cpp device_texel_samples.cpp)
add_library(rectatlas::render_bake ALIAS rectatlas_render_bake)
target_link_libraries(rectatlas_render_bake
  PUBLIC rectatlas::render rectatlas::bake
  PRIVATE ra_warnings ra_vulkan_style ra_sanitizers)
