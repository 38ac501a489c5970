# GLSL compiled at build time to SPIR-V, embedded as C arrays: `#include "shaders/NAME.spv.h"`
# declares `static const uint32_t NAME_spv[]` (NAME: the file name with '.' replaced by '_').
file(GLOB CODDYAC_SHADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.comp"
     "${CMAKE_CURRENT_SOURCE_DIR}/*.vert" "${CMAKE_CURRENT_SOURCE_DIR}/*.frag")

set(_generated_dir "${CMAKE_CURRENT_BINARY_DIR}/include/shaders")
set(_outputs)
foreach(_shader ${CODDYAC_SHADERS})
  get_filename_component(_file "${_shader}" NAME)
  string(REPLACE "." "_" _symbol "${_file}")
  set(_output "${_generated_dir}/${_file}.spv.h")
  add_custom_command(
    OUTPUT "${_output}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_generated_dir}"
    COMMAND Vulkan::glslangValidator --target-env vulkan1.1 -V --quiet --vn ${_symbol}_spv -o "${_output}" "${_shader}"
    DEPENDS "${_shader}"
    COMMENT "Compiling ${_file} to SPIR-V"
    VERBATIM)
  list(APPEND _outputs "${_output}")
endforeach()
add_custom_target(coddyac_shader_headers DEPENDS ${_outputs})
add_library(coddyac_shaders INTERFACE)
target_include_directories(coddyac_shaders INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
add_dependencies(coddyac_shaders coddyac_shader_headers)
