# coddyac-host-engine: a minimal engine with its own Vulkan device that plays a .cmp asset.
#
# Builds in two ways with the same file:
#   - inside the Coddyac build (samples/CMakeLists.txt adds it): links the in-tree targets;
#   - on its own, against an installed Coddyac, the way a game would:
#       cmake -S samples/host_engine -B build -DCMAKE_PREFIX_PATH=<coddyac prefix>
cmake_minimum_required(VERSION 3.25)
if(NOT DEFINED PROJECT_NAME)
  project(coddyac_host_engine LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
endif()

# [coddyac] The package: coddyac::runtime (CPU), coddyac::vulkan (GPU), the tools, coddyac_cook().
if(NOT TARGET coddyac::vulkan)
  find_package(coddyac 0.1 REQUIRED)
endif()
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)

# The engine's own graphics shaders, compiled to SPIR-V and embedded as C arrays (--vn).
set(_generated "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(_shader_headers)
foreach(_stage vert frag)
  set(_source "${CMAKE_CURRENT_SOURCE_DIR}/host_engine.${_stage}")
  set(_header "${_generated}/host_engine.${_stage}.spv.h")
  add_custom_command(
    OUTPUT "${_header}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_generated}"
    COMMAND Vulkan::glslangValidator --target-env vulkan1.1 -V --quiet --vn host_engine_${_stage}_spv
            -o "${_header}" "${_source}"
    DEPENDS "${_source}"
    COMMENT "Compiling host_engine.${_stage} to SPIR-V"
    VERBATIM)
  list(APPEND _shader_headers "${_header}")
endforeach()

add_executable(coddyac-host-engine main.cpp ${_shader_headers})
target_include_directories(coddyac-host-engine PRIVATE "${_generated}")
target_link_libraries(coddyac-host-engine PRIVATE coddyac::vulkan coddyac::runtime)  # [coddyac]
if(COMMAND coddyac_set_warnings)
  coddyac_set_warnings(coddyac-host-engine)
  # Vulkan structs are initialised as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};` (the rest zeroed).
  target_compile_options(coddyac-host-engine PRIVATE -Wno-missing-field-initializers)
endif()
