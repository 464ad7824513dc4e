# core: the CPU pipeline from a mesh file to the atlas. Knows no Embree and no Vulkan.
find_package(TinyGLTF REQUIRED)

add_library(rectatlas_core STATIC
  io/gltf_reader.cpp
  io/gltf_writer.cpp
  io/obj_reader.cpp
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
  mesh/halfedge_mesh.cpp
  mesh/mesh_stats.cpp
  mesh/polygon_soup.cpp
  mesh/tjunctions.cpp
)
add_library(rectatlas::core ALIAS rectatlas_core)
target_include_directories(rectatlas_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rectatlas_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF ra_warnings ra_sanitizers)
target_link_libraries(rectatlas_core INTERFACE ra_sanitizers)
