# Installs the main build into a temporary prefix (the fixture the other install tests use) and
# checks what was installed: only the runtime's public headers, the runtime libraries (no cooker
# library), the tools, a relocatable CMake package and a pkg-config file, none of which refers
# back to the build or source tree.
#   -DBUILD_DIR=<main build> -DSOURCE_DIR=<project root> -DPREFIX=<temporary prefix>
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/integration_common.cmake")
require_vars(BUILD_DIR SOURCE_DIR PREFIX)

file(REMOVE_RECURSE "${PREFIX}")
run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}")

# Headers: exactly runtime/include/coddyac/*.h.
file(GLOB _expected RELATIVE "${SOURCE_DIR}/runtime/include" "${SOURCE_DIR}/runtime/include/coddyac/*.h")
file(GLOB_RECURSE _installed RELATIVE "${PREFIX}/include" "${PREFIX}/include/*")
list(SORT _expected)
list(SORT _installed)
if(NOT _expected STREQUAL _installed)
  message(FATAL_ERROR "installed headers differ from the runtime's public headers:\n"
                      "  expected: ${_expected}\n  installed: ${_installed}")
endif()

# Tools.
foreach(_tool coddyac-cook coddyac-decode coddyac-info coddyac-make-sample)
  if(NOT EXISTS "${PREFIX}/bin/${_tool}")
    message(FATAL_ERROR "${_tool} is not installed in ${PREFIX}/bin")
  endif()
endforeach()

# Libraries: the runtime's, found through the package directory (lib or lib64, per platform).
file(GLOB_RECURSE _config "${PREFIX}/*/coddyacConfig.cmake")
list(LENGTH _config _config_count)
if(NOT _config_count EQUAL 1)
  message(FATAL_ERROR "expected one coddyacConfig.cmake under ${PREFIX}, found: ${_config}")
endif()
get_filename_component(_package_dir "${_config}" DIRECTORY)
get_filename_component(_libdir "${_package_dir}/../.." ABSOLUTE)
foreach(_file coddyacConfigVersion.cmake coddyacTargets.cmake CoddyacCook.cmake)
  if(NOT EXISTS "${_package_dir}/${_file}")
    message(FATAL_ERROR "${_file} is missing in ${_package_dir}")
  endif()
endforeach()
if(NOT EXISTS "${_libdir}/pkgconfig/coddyac.pc")
  message(FATAL_ERROR "coddyac.pc is missing in ${_libdir}/pkgconfig")
endif()
file(GLOB _libraries RELATIVE "${_libdir}" "${_libdir}/*.a" "${_libdir}/*.so")
list(SORT _libraries)
foreach(_lib libcoddyac_entropy.a libcoddyac_asset.a libcoddyac_streaming.a libcoddyac_vulkan.a)
  if(NOT _lib IN_LIST _libraries)
    message(FATAL_ERROR "${_lib} is not installed (installed: ${_libraries})")
  endif()
endforeach()
foreach(_lib ${_libraries})
  if(NOT _lib MATCHES "^libcoddyac_(entropy|connectivity_decoder|geometry_decoder|asset|streaming|vulkan)\\.a$")
    message(FATAL_ERROR "${_lib} is installed but is not part of the runtime")
  endif()
endforeach()

# Nothing installed may point back into the build or source tree (a leaked build-only include
# directory or internal target would break the package once the tree is gone).
file(GLOB _package_files "${_package_dir}/*.cmake" "${_libdir}/pkgconfig/*.pc")
foreach(_file ${_package_files})
  file(READ "${_file}" _text)
  foreach(_tree "${BUILD_DIR}" "${SOURCE_DIR}")
    string(FIND "${_text}" "${_tree}" _at)
    if(NOT _at EQUAL -1)
      message(FATAL_ERROR "${_file} refers to ${_tree}")
    endif()
  endforeach()
endforeach()
message(STATUS "installed into ${PREFIX}: ${_libraries}")
