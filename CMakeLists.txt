# rectatlas: quad-dominant mesh -> atlas of axis-aligned rectangles (Schertler et al., TOG 2018).
# One target per folder; dependencies point one way: core <- bake, render <- cli.
cmake_minimum_required(VERSION 3.22)
project(rectatlas VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RA_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(RA_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(RA_BUILD_TESTS "Build the tests and benchmarks" ON)

# One warnings interface target that every project target links.
add_library(ra_warnings INTERFACE)
target_compile_options(ra_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic)
if(RA_WERROR)
  target_compile_options(ra_warnings INTERFACE -Werror)
endif()

add_library(ra_sanitizers INTERFACE)
if(RA_SANITIZE)
  target_compile_options(ra_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(ra_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(core)
add_subdirectory(bake)
add_subdirectory(shaders)
add_subdirectory(render)
add_subdirectory(cli)

if(RA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
