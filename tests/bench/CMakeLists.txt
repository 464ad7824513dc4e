# Benchmarks: built with the tests, run on demand (not registered with CTest).

# bench_mesh: HalfedgeMesh::build against OpenMesh's PolyMesh on the corpus.
find_package(OpenMesh REQUIRED)
add_executable(bench_mesh bench_mesh.cpp)
target_link_libraries(bench_mesh PRIVATE rectatlas::core OpenMeshCore ra_sanitizers)
target_compile_definitions(bench_mesh PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                                              _USE_MATH_DEFINES)

# bench_io: every corpus mesh through readMesh; our OBJ reader against tinyobjloader.
find_package(tinyobjloader REQUIRED)
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE rectatlas::core tinyobjloader::tinyobjloader_double
                                       ra_warnings ra_sanitizers)
target_compile_definitions(bench_io PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_layout: MCG layout of every corpus mesh (faces, patches, singularities, seconds).
add_executable(bench_layout bench_layout.cpp)
target_link_libraries(bench_layout PRIVATE rectatlas::core ra_warnings ra_sanitizers)
target_compile_definitions(bench_layout PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_atlas: packing of 1,000 rectangles, and the atlas stage on every corpus mesh.
add_executable(bench_atlas bench_atlas.cpp)
target_link_libraries(bench_atlas PRIVATE rectatlas::core ra_warnings ra_sanitizers)
target_compile_definitions(bench_atlas PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_bake: AO rays/second at 1 and 2 threads (single rays, packets of 4, 8, 16) against the raw
# Embree rate on the same rays, the qf_bunny_5k / bake_high_bunny normal bake, and with --blender
# the Cycles AO bake of the same atlas (blender_ao_bake.py).
find_package(TBB REQUIRED)
add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE rectatlas::bake TBB::tbb ra_warnings ra_sanitizers)
target_compile_definitions(bench_bake PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                                              RA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench_verify: `rectatlas verify` in-process on a 1024 x 1024 GMCG atlas of qf_bunny_5k at MIP
# level 2 (issue 6: under 60 s on lavapipe), per-camera seconds.
find_package(CLI11 REQUIRED)
add_executable(bench_verify bench_verify.cpp ${PROJECT_SOURCE_DIR}/cli/cmd_verify.cpp)
target_include_directories(bench_verify PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_verify PRIVATE rectatlas::core rectatlas::bake rectatlas::render CLI11::CLI11
                                           ra_warnings ra_sanitizers)
target_compile_definitions(bench_verify PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_transfer: texture transfer as the paper's Fig. 21 (spot's own UV layout into its GMCG
# atlas): old and new occupancy, time, misses, error against the function in the old texture.
add_executable(bench_transfer bench_transfer.cpp)
target_link_libraries(bench_transfer PRIVATE rectatlas::bake ra_warnings ra_sanitizers)
target_compile_definitions(bench_transfer PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_texel_samples: bake/'s CPU texel sample points against the device's texel G-buffer
# (render/device_texel_samples.h) on GMCG and face atlases, ratio device / CPU and which is faster.
add_executable(bench_texel_samples bench_texel_samples.cpp)
target_link_libraries(bench_texel_samples PRIVATE rectatlas::render_bake ra_warnings ra_sanitizers)
target_compile_definitions(bench_texel_samples PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_dilation: bake/'s CPU dilation against the device's compute dilation
# (render/device_dilation.h) on GMCG atlases, ratio device / CPU and which is faster.
add_executable(bench_dilation bench_dilation.cpp)
target_link_libraries(bench_dilation PRIVATE rectatlas::render_bake ra_warnings ra_sanitizers)
target_compile_definitions(bench_dilation PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_param: the §5 maps on the issue-4 meshes: seconds at 1 and 2 threads (ratio, identical
# output), the atlas' probe against the full map, and the MIPS split into sync, rectangle and
# shape (no rectangle at all) parts, by patch size.
add_executable(bench_param bench_param.cpp)
target_link_libraries(bench_param PRIVATE rectatlas::core ra_warnings ra_sanitizers)
target_compile_definitions(bench_param PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

# bench_sizing_quality: why the §4.4 relaxations drop arc constraints (target and x / t
# histograms) and the sizes' own distortion, per mesh at a given texel scale (issue 4).
add_executable(bench_sizing_quality bench_sizing_quality.cpp)
target_link_libraries(bench_sizing_quality PRIVATE rectatlas::core ra_warnings ra_sanitizers)

# probe_cut: texel values and the CPU lookup error on both sides of one seam edge of a baked atlas
# (the analytic signal as `rectatlas verify` bakes it), per MIP level and inward distance.
add_executable(probe_cut probe_cut.cpp ${PROJECT_SOURCE_DIR}/cli/cmd_verify.cpp)
target_include_directories(probe_cut PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(probe_cut PRIVATE rectatlas::core rectatlas::bake rectatlas::render CLI11::CLI11
                                        ra_warnings ra_sanitizers)

# bench_atlas_fill: the atlas fill's utilization with the layout's merge cap summed and shrunk.
add_executable(bench_atlas_fill bench_atlas_fill.cpp)
target_link_libraries(bench_atlas_fill PRIVATE rectatlas::core ra_warnings ra_sanitizers)
target_compile_definitions(bench_atlas_fill PRIVATE RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
