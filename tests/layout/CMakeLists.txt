# core/layout: refinement, motorcycle graph, patches (paper §3.1, §3.5, §3.9-3.10).
ra_add_test(test_layout test_layout.cpp)
add_dependencies(test_layout rectatlas)

# core/layout Gmcg: fenced regions, spawning, routes (paper §3.3-3.8).
ra_add_test(test_gmcg test_gmcg.cpp)
add_dependencies(test_gmcg rectatlas)

# core/layout track removal (the authors' post-pass after §3.8, METHOD-NOTES).
ra_add_test(test_track_removal test_track_removal.cpp)
add_dependencies(test_track_removal rectatlas)
