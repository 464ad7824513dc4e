# shaders: GLSL 450 compiled to SPIR-V at build time by glslangValidator, one custom command per
# file, each emitted as a C++ header holding a uint32_t array, so that the executables carry their
# shaders and need no file at run time. shared.h is included by both the GLSL and render/.
find_program(RA_GLSLANG glslangValidator REQUIRED)

set(ra_spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/include/rectatlas/shaders)
set(ra_spirv_headers "")

# ra_compile_shader(FILE VARIABLE): FILE (e.g. mesh.vert) -> <build>/include/rectatlas/shaders/
# FILE.h defining `const uint32_t VARIABLE[]`.
function(ra_compile_shader file variable)
  set(out ${ra_spirv_dir}/${file}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ra_spirv_dir}
    COMMAND ${RA_GLSLANG} -V --target-env vulkan1.1 -I${CMAKE_CURRENT_SOURCE_DIR}
            --vn ${variable} -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${CMAKE_CURRENT_SOURCE_DIR}/shared.h
    COMMENT "glslangValidator ${file}"
    VERBATIM)
  set(ra_spirv_headers ${ra_spirv_headers} ${out} PARENT_SCOPE)
endfunction()

ra_compile_shader(mesh.vert kMeshVertSpirv)
ra_compile_shader(mesh.frag kMeshFragSpirv)
ra_compile_shader(texel.vert kTexelVertSpirv)
ra_compile_shader(texel.frag kTexelFragSpirv)
ra_compile_shader(dilate.comp kDilateCompSpirv)

add_custom_target(rectatlas_shaders_spirv DEPENDS ${ra_spirv_headers})
add_library(rectatlas_shaders INTERFACE)
add_library(rectatlas::shaders ALIAS rectatlas_shaders)
target_include_directories(rectatlas_shaders INTERFACE
  ${CMAKE_CURRENT_BINARY_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(rectatlas_shaders rectatlas_shaders_spirv)
