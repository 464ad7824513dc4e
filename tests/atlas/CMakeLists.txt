# The atlas stage (paper §4-5): sizing, packing, parametrization, the chained atlas and its CLI.
ra_add_test(test_sizing test_sizing.cpp)
ra_add_test(test_pack test_pack.cpp)
ra_add_test(test_splitting test_splitting.cpp)
ra_add_test(test_atlas test_atlas.cpp)
add_dependencies(test_atlas rectatlas)
ra_add_test(test_param test_param.cpp)
