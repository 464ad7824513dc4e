# core: the CPU pipeline from a mesh file to the atlas. Knows no Embree and no Vulkan.
find_package(TinyGLTF REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)

add_library(rectatlas_core STATIC
  atlas/atlas.cpp
  io/gltf_reader.cpp
  io/gltf_writer.cpp
  io/obj_reader.cpp
  io/mtl_reader.cpp
  io/obj_writer.cpp
  io/ply_reader.cpp
  io/read_mesh.cpp
  layout/fenced_regions.cpp
  layout/generalized_tracing.cpp
  layout/layout.cpp
  layout/motorcycle_graph.cpp
  layout/patches.cpp
  layout/refinement.cpp
  layout/region_routes.cpp
  layout/spawning.cpp
  layout/track_removal.cpp
  mesh/halfedge_mesh.cpp
  mesh/mesh_stats.cpp
  mesh/polygon_soup.cpp
  mesh/tjunctions.cpp
  pack/max_rects.cpp
  param/rectangle_map.cpp
  param/symmetric_dirichlet.cpp
  sizing/integer_sizes.cpp
  sizing/patch_splitting.cpp
  sizing/ratio_selection.cpp
  sizing/sizing_problem.cpp
)
add_library(rectatlas::core ALIAS rectatlas_core)
target_include_directories(rectatlas_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rectatlas_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF Eigen3::Eigen PkgConfig::CBC Threads::Threads ra_warnings ra_sanitizers)
target_link_libraries(rectatlas_core INTERFACE ra_sanitizers)
