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
set(_install_targets ${_runtime_libs} coddyac_runtime)

set(CODDYAC_EXPORT_VULKAN OFF)
if(TARGET coddyac_vulkan)
  set(CODDYAC_EXPORT_VULKAN ON)
  set_target_properties(coddyac_vulkan PROPERTIES EXPORT_NAME vulkan)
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
configure_file(cmake/coddyac.pc.in "${PROJECT_BINARY_DIR}/coddyac.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/coddyac.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
