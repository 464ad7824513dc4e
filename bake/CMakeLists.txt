# bake: fills the atlas's texels = core + Embree 3 (rays), oneTBB (texel tiles in parallel),
# GLM (vectors) and OpenImageIO (PNG / EXR out). Knows no Vulkan.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake package config references /usr/bin/iconvert and
# other tools of openimageio-tools and fails without them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(rectatlas_bake STATIC
  ambient_occlusion.cpp
  atlas_bake.cpp
  atlas_image.cpp
  atlas_json.cpp
  bake_image.cpp
  five_turn_nodes.cpp
  export_mesh.cpp
  image_io.cpp
  normal_map.cpp
  ray_scene.cpp
  seam_check.cpp
  tangent_frames.cpp
  texel_grid.cpp
  texel_samples.cpp
  texture_transfer.cpp
)
add_library(rectatlas::bake ALIAS rectatlas_bake)
target_include_directories(rectatlas_bake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rectatlas_bake
  PUBLIC rectatlas::core glm::glm
  PRIVATE embree TBB::tbb PkgConfig::OIIO ra_warnings ra_sanitizers)
target_link_libraries(rectatlas_bake INTERFACE ra_sanitizers)
