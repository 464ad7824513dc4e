# core/io: readers, writer and the malformed-input contract (tests/io).
ra_add_test(test_io
  test_obj.cpp
  test_ply.cpp
  test_gltf.cpp
  test_obj_writer.cpp
  test_bad_input.cpp
)

# The command line on bad files: exit code 1 and one line on stderr.
ra_add_test(test_io_cli test_io_cli.cpp)
add_dependencies(test_io_cli rectatlas)
