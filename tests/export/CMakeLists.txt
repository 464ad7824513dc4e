# Export tests: glTF written by rectatlas, checked by the Khronos validator under node.
ra_add_test(test_gltf_export test_gltf_export.cpp)
