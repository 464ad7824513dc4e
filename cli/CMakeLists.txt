# cli: the `rectatlas` executable. Parses options, calls the stages, prints and writes reports;
# holds no algorithm.
find_package(CLI11 REQUIRED)

add_executable(rectatlas
  main.cpp
  cmd_atlas.cpp
  cmd_bake.cpp
  cmd_bake_all.cpp
  cmd_export.cpp
  cmd_layout.cpp
  cmd_render.cpp
  cmd_stats.cpp
  cmd_verify.cpp
  json_file.cpp
  report_page.cpp
  subprocess.cpp
)
target_include_directories(rectatlas PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rectatlas PRIVATE rectatlas::core rectatlas::bake rectatlas::render rectatlas::render_bake CLI11::CLI11 ra_warnings ra_sanitizers)
install(TARGETS rectatlas)
