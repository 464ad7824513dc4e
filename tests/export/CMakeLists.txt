# Export tests: glTF written by rectatlas, checked by the Khronos validator under node.
ra_add_test(test_gltf_export test_gltf_export.cpp)
ra_add_test(test_export_cli test_export_cli.cpp)
add_dependencies(test_export_cli rectatlas)
ra_add_test(test_bake_all test_bake_all.cpp)
add_dependencies(test_bake_all rectatlas)
