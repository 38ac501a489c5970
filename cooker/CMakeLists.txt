# The cooker: import, mesh preparation, encoders and the command-line tools. Offline code; it
# links the runtime to verify what it writes.
set(CODDYAC_COOKER_INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/include")
set(CODDYAC_COOKER_PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")

# coddyac_cooker_library(name SOURCES ... [DEPS ...]): one area of the cooker.
function(coddyac_cooker_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CODDYAC_COOKER_INCLUDE}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE $<BUILD_INTERFACE:${CODDYAC_COOKER_PRIVATE}>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE coddyac_runtime_internal)
  coddyac_set_warnings(${name})
endfunction()

set(_areas src/connectivity src/geometry src/container)
if(NOT CODDYAC_CODEC_ONLY)
  list(APPEND _areas src/import/gltf src/cook tools)
endif()
foreach(_area ${_areas})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_area}/CMakeLists.txt")
    add_subdirectory(${_area})
  endif()
endforeach()
