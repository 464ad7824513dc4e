# Tests: GoogleTest through CTest. Benchmarks (tests/bench) build here but run only on demand.
find_package(GTest REQUIRED)
include(GoogleTest)

# ra_add_test(NAME SOURCES...): one GoogleTest executable, its tests registered with CTest.
function(ra_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rectatlas::core GTest::gtest_main ra_warnings ra_sanitizers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    RA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    RA_CLI="$<TARGET_FILE:rectatlas>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

ra_add_test(test_mesh test_mesh.cpp)
ra_add_test(test_stats test_stats.cpp)
add_dependencies(test_stats rectatlas)

add_subdirectory(io)
add_subdirectory(layout)
add_subdirectory(atlas)
add_subdirectory(export)
add_subdirectory(bake)
add_subdirectory(render)
add_subdirectory(bench)
if(RA_FUZZ)
  add_subdirectory(fuzz)
endif()
