# Integration: Coddyac used the way a game uses it. Script-driven ctest tests (cmake -P):
#   integration_host_engine  the host-engine example plays a cooked asset on lavapipe, validated
#   integration_install      `cmake --install` into a temporary prefix; what it contains
#   integration_consumer     a game project against that prefix: find_package, coddyac_cook()
#                            (no-op rebuild, per-asset re-cooks, byte-identical to coddyac-cook),
#                            the host engine and a CPU-only program built and run
#   integration_pkgconfig    a program built with pkg-config against that prefix
# They need the whole build (ctest runs after it); only the consumer projects are compiled here.
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(_prefix "${_work}/prefix")
set(_lavapipe "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
set(_gpu_environment)
if(EXISTS "${_lavapipe}")
  set(_gpu_environment "VK_ICD_FILENAMES=${_lavapipe}")
endif()
# A sanitized build's libraries need the same flags in whatever links them.
set(_consumer_flags "")
if(CODDYAC_SANITIZE)
  list(JOIN CODDYAC_SANITIZE "," _sanitizers)
  set(_consumer_flags "-fsanitize=${_sanitizers} -fno-omit-frame-pointer")
endif()

if(TARGET coddyac-host-engine AND TARGET coddyac-make-sample AND TARGET coddyac-cook)
  add_test(NAME integration_host_engine
    COMMAND ${CMAKE_COMMAND}
      "-DMAKE_SAMPLE=$<TARGET_FILE:coddyac-make-sample>" "-DCOOK=$<TARGET_FILE:coddyac-cook>"
      "-DHOST_ENGINE=$<TARGET_FILE:coddyac-host-engine>" "-DWORK=${_work}/host_engine"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/host_engine_test.cmake")
  # Synchronization validation is enabled as well, for the hazards it tracks (within a command
  # buffer: Coddyac's compute writes against the engine's vertex fetch).
  set_tests_properties(integration_host_engine PROPERTIES
    LABELS "integration;gpu" TIMEOUT 300
    ENVIRONMENT "${_gpu_environment};VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT")
endif()

# The installed package is only complete with the tools and the Vulkan module.
if(NOT (TARGET coddyac-cook AND TARGET coddyac-decode AND TARGET coddyac_vulkan AND TARGET coddyac-host-engine))
  return()
endif()

add_test(NAME integration_install
  COMMAND ${CMAKE_COMMAND} "-DBUILD_DIR=${PROJECT_BINARY_DIR}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "-DPREFIX=${_prefix}" -P "${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake")
set_tests_properties(integration_install PROPERTIES
  LABELS integration TIMEOUT 120 FIXTURES_SETUP coddyac_installed)

# The consumer's checks read Ninja's dry runs: use the build's Ninja, or any Ninja installed.
set(_ninja "${CMAKE_MAKE_PROGRAM}")
if(NOT CMAKE_GENERATOR MATCHES "Ninja")
  find_program(_ninja ninja)
endif()
set(_gltf "${CODDYAC_ASSETS_DIR}/gltf-AnimatedMorphCube/glTF/AnimatedMorphCube.gltf")
if(_ninja)
  add_test(NAME integration_consumer
    COMMAND ${CMAKE_COMMAND} "-DPREFIX=${_prefix}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "-DWORK=${_work}/consumer" "-DNINJA=${_ninja}" "-DCXX=${CMAKE_CXX_COMPILER}"
      "-DCXX_FLAGS=${_consumer_flags}" "-DGLTF_ASSET=${_gltf}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake")
  set_tests_properties(integration_consumer PROPERTIES
    LABELS "integration;gpu" TIMEOUT 600 FIXTURES_REQUIRED coddyac_installed ENVIRONMENT "${_gpu_environment}")
endif()

add_test(NAME integration_pkgconfig
  COMMAND ${CMAKE_COMMAND} "-DPREFIX=${_prefix}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "-DWORK=${_work}/pkgconfig" "-DCXX=${CMAKE_CXX_COMPILER}" "-DCXX_FLAGS=${_consumer_flags}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/pkgconfig_test.cmake")
set_tests_properties(integration_pkgconfig PROPERTIES
  LABELS integration TIMEOUT 300 FIXTURES_REQUIRED coddyac_installed)
