# Bake tests: texel sample points, seam relations and dilation, and the known answers of
# ambient occlusion, normal maps and texture transfer on small hand-built atlases (a few
# thousand texels at most).
find_package(TBB REQUIRED)

function(ra_add_bake_test name)
  ra_add_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rectatlas::bake TBB::tbb)
endfunction()

ra_add_bake_test(test_bake_texels test_texel_samples.cpp)
ra_add_bake_test(test_bake_ao test_ambient_occlusion.cpp)
ra_add_bake_test(test_bake_normals test_normal_map.cpp)
ra_add_bake_test(test_bake_seams test_seams.cpp)
ra_add_bake_test(test_bake_cli test_bake_cli.cpp)
add_dependencies(test_bake_cli rectatlas)
ra_add_bake_test(test_bake_seam_check test_seam_check.cpp)
ra_add_bake_test(test_bake_transfer test_texture_transfer.cpp)
ra_add_bake_test(test_bake_atlas_json test_atlas_json.cpp)
ra_add_bake_test(test_bake_atlas_bake test_atlas_bake.cpp)
ra_add_bake_test(test_bake_five_turn_nodes test_five_turn_nodes.cpp)
ra_add_bake_test(test_bake_transfer_cli test_transfer_cli.cpp)
add_dependencies(test_bake_transfer_cli rectatlas)
ra_add_bake_test(test_bake_normal_seams test_normal_seams.cpp)
