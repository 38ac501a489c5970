# Install rules and the exported CMake package. Only the runtime's public headers are installed;
# the cooker is installed as tools.
include(CMakePackageConfigHelpers)

set(_runtime_libs)
foreach(_lib coddyac_entropy coddyac_connectivity_decoder coddyac_geometry_decoder coddyac_asset coddyac_streaming)
  if(TARGET ${_lib})
    string(REPLACE "coddyac_" "" _export_name ${_lib})
    set_target_properties(${_lib} PROPERTIES EXPORT_NAME ${_export_name})
    list(APPEND _runtime_libs ${_lib})
  endif()
endforeach()
set_target_properties(coddyac_runtime PROPERTIES EXPORT_NAME runtime)
# The public headers use C++20 (std::span, designated initializers): consumers get the standard
# through the targets instead of having to know it.
target_compile_features(coddyac_runtime INTERFACE cxx_std_20)
set(_install_targets ${_runtime_libs} coddyac_runtime)
# Build-only INTERFACE targets (include directories under $<BUILD_INTERFACE:...>) are exported
# empty, so that a runtime library linking one (even PRIVATE: static libraries export their
# private links as $<LINK_ONLY:...>) never breaks the export.
if(TARGET coddyac_runtime_internal)
  list(APPEND _install_targets coddyac_runtime_internal)
endif()

set(CODDYAC_EXPORT_VULKAN OFF)
if(TARGET coddyac_vulkan)
  set(CODDYAC_EXPORT_VULKAN ON)
  set_target_properties(coddyac_vulkan PROPERTIES EXPORT_NAME vulkan)
  target_compile_features(coddyac_vulkan PUBLIC cxx_std_20)
  list(APPEND _install_targets coddyac_vulkan)
  if(TARGET coddyac_shaders)
    list(APPEND _install_targets coddyac_shaders)  # build-only include dir; empty once installed
  endif()
endif()

foreach(_tool cook decode info make-sample)
  if(TARGET coddyac-${_tool})
    set_target_properties(coddyac-${_tool} PROPERTIES EXPORT_NAME ${_tool})
    list(APPEND _install_targets coddyac-${_tool})
  endif()
endforeach()

install(TARGETS ${_install_targets} EXPORT coddyacTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY runtime/include/coddyac DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(EXPORT coddyacTargets NAMESPACE coddyac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coddyac)

configure_package_config_file(cmake/coddyacConfig.cmake.in "${PROJECT_BINARY_DIR}/coddyacConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coddyac)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/coddyacConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/coddyacConfig.cmake" "${PROJECT_BINARY_DIR}/coddyacConfigVersion.cmake"
              cmake/CoddyacCook.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coddyac)

# pkg-config: static libraries, dependents first.
set(CODDYAC_PC_LIBS "")
foreach(_lib coddyac_streaming coddyac_asset coddyac_geometry_decoder coddyac_connectivity_decoder coddyac_entropy)
  if(TARGET ${_lib})
    string(APPEND CODDYAC_PC_LIBS " -l${_lib}")
  endif()
endforeach()
# The .pc file finds its prefix from its own location (${pcfiledir}: <libdir>/pkgconfig).
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  message(FATAL_ERROR "coddyac.pc: an absolute CMAKE_INSTALL_LIBDIR is not supported")
endif()
set(CODDYAC_PC_RELATIVE_PREFIX "..")
string(REGEX MATCHALL "[^/]+" _libdir_parts "${CMAKE_INSTALL_LIBDIR}")
foreach(_part ${_libdir_parts})
  string(APPEND CODDYAC_PC_RELATIVE_PREFIX "/..")
endforeach()
set(CODDYAC_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(CODDYAC_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(CODDYAC_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(cmake/coddyac.pc.in "${PROJECT_BINARY_DIR}/coddyac.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/coddyac.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# coddyac-vulkan.pc: the GPU module on top of coddyac.pc and the system's vulkan.pc.
if(CODDYAC_EXPORT_VULKAN)
  file(CONFIGURE OUTPUT "${PROJECT_BINARY_DIR}/coddyac-vulkan.pc" @ONLY CONTENT [=[
prefix=${pcfiledir}/@CODDYAC_PC_RELATIVE_PREFIX@
libdir=@CODDYAC_PC_LIBDIR@

Name: coddyac-vulkan
Description: Coddyac's Vulkan reconstruction module (Player, GpuAsset, GpuInstance)
Version: @PROJECT_VERSION@
Requires: coddyac = @PROJECT_VERSION@, vulkan
Libs: -L${libdir} -lcoddyac_vulkan
]=])
  install(FILES "${PROJECT_BINARY_DIR}/coddyac-vulkan.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
