# The runtime: what a game links. One static library per area, so each can be built and
# tested on its own; coddyac::runtime gathers the CPU side, coddyac::vulkan the GPU side.
set(CODDYAC_RUNTIME_INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/include")
set(CODDYAC_RUNTIME_PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")

# coddyac_runtime_library(name SOURCES ... [DEPS ...]): one area of the runtime.
function(coddyac_runtime_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CODDYAC_RUNTIME_INCLUDE}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE $<BUILD_INTERFACE:${CODDYAC_RUNTIME_PRIVATE}>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  coddyac_set_warnings(${name})
endfunction()

set(_areas entropy connectivity geometry asset streaming)
if(CODDYAC_BUILD_VULKAN AND NOT CODDYAC_CODEC_ONLY)
  list(APPEND _areas vulkan)
endif()
foreach(_area ${_areas})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/${_area}/CMakeLists.txt")
    add_subdirectory(src/${_area})
  endif()
endforeach()

# Internal headers of the runtime (entropy coder, decoders) are shared with the cooker and tests.
add_library(coddyac_runtime_internal INTERFACE)
target_include_directories(coddyac_runtime_internal INTERFACE $<BUILD_INTERFACE:${CODDYAC_RUNTIME_PRIVATE}>)

add_library(coddyac_runtime INTERFACE)
add_library(coddyac::runtime ALIAS coddyac_runtime)
target_include_directories(coddyac_runtime INTERFACE
  $<BUILD_INTERFACE:${CODDYAC_RUNTIME_INCLUDE}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
foreach(_lib coddyac_entropy coddyac_connectivity_decoder coddyac_geometry_decoder coddyac_asset coddyac_streaming)
  if(TARGET ${_lib})
    target_link_libraries(coddyac_runtime INTERFACE ${_lib})
  endif()
endforeach()
