# Tests: one GoogleTest executable per area, registered with ctest. Each area's folder owns its
# CMakeLists.txt. Tests that need ../shared/assets skip themselves (GTEST_SKIP) when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(coddyac_test_support INTERFACE)
target_include_directories(coddyac_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(coddyac_test_support INTERFACE
  CODDYAC_ASSETS_DIR="${CODDYAC_ASSETS_DIR}"
  CODDYAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CODDYAC_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(coddyac_test_support INTERFACE GTest::gtest GTest::gtest_main coddyac_runtime_internal)

# coddyac_add_test(name SOURCES ... DEPS ... [LABELS label]): a GoogleTest executable in ctest.
# One label per executable: gtest_discover_tests cannot pass a list-valued property through.
function(coddyac_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE coddyac_test_support ${ARG_DEPS})
  coddyac_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT})
endfunction()

if(CODDYAC_BUILD_TESTS)
  set(_areas entropy connectivity geometry container codec_reliability)
  if(NOT CODDYAC_CODEC_ONLY)
    list(APPEND _areas gltf tools streaming reliability)
    if(TARGET coddyac_vulkan)
      list(APPEND _areas gpu player integration)
    endif()
  endif()
  foreach(_area ${_areas})
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_area}/CMakeLists.txt")
      add_subdirectory(${_area})
    endif()
  endforeach()
endif()
if(CODDYAC_BUILD_BENCHMARKS AND NOT CODDYAC_CODEC_ONLY AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt")
  add_subdirectory(benchmarks)
endif()
if(CODDYAC_BUILD_FUZZERS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt")
  add_subdirectory(fuzz)
endif()
