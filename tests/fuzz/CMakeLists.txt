# libFuzzer targets for the mesh readers (RA_FUZZ=ON, clang only). Each is also a CTest test that
# fuzzes for a short time from a copy of its committed seeds, so the seeds are never modified.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RA_FUZZ=ON needs clang (configure with CC=clang CXX=clang++)")
endif()

set(RA_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz test runs under CTest")

# The fuzzers link their own instrumented build of the readers (core/io plus PolygonSoup's
# validate()), taken from rectatlas_core's source list: coverage feedback then comes from the
# readers alone, and the rest of core need not build with clang's sanitizers.
find_package(TinyGLTF REQUIRED)
get_target_property(ra_core_sources rectatlas_core SOURCES)
list(FILTER ra_core_sources INCLUDE REGEX "^io/|/polygon_soup\\.cpp$")
list(TRANSFORM ra_core_sources PREPEND ${PROJECT_SOURCE_DIR}/core/)
set(ra_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_library(ra_fuzz_readers STATIC ${ra_core_sources})
target_include_directories(ra_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(ra_fuzz_readers PUBLIC nlohmann_json::nlohmann_json PRIVATE TinyGLTF::TinyGLTF ra_warnings)
target_compile_options(ra_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link ${ra_fuzz_flags} -g)

foreach(format obj ply gltf)
  set(target fuzz_${format})
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ra_fuzz_readers ra_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${ra_fuzz_flags} -g)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer ${ra_fuzz_flags})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/work_${format})
  add_test(NAME ${target}
    COMMAND ${CMAKE_COMMAND} -E env UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
            sh -c "rm -rf '${work}' && mkdir -p '${work}/corpus' '${work}/artifacts' && cp '${CMAKE_CURRENT_SOURCE_DIR}/seeds/${format}/'* '${work}/corpus/' && exec '$<TARGET_FILE:${target}>' -max_total_time=${RA_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=5 -max_len=65536 -artifact_prefix='${work}/artifacts/' '${work}/corpus'")
  set_tests_properties(${target} PROPERTIES TIMEOUT 300 LABELS fuzz)
endforeach()
