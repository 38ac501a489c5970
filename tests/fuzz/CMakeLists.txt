# libFuzzer targets (configure with clang and -DCODDYAC_BUILD_FUZZERS=ON; see README.md) and the
# seed corpus generator. run_fuzzers.sh runs every target on a copy of corpus/<target>/.
#
# Instrumentation: the libraries under test are defined before this folder is added, so their
# compile options are extended here (target_compile_options works across directories):
# -fsanitize=fuzzer-no-link gives libFuzzer coverage of the decoders themselves, address and
# undefined catch what a crash would not show. Their link interface gets the sanitizer runtimes so
# that any other executable of this build linking them (the tools) still links. Everything
# else in the build is left alone. tinygltf is a prebuilt Debian library: its JSON parser runs
# uninstrumented (no coverage feedback, no ASan checks inside it).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "CODDYAC_BUILD_FUZZERS needs clang (libFuzzer): configure with CC=clang CXX=clang++. "
                  "The fuzz targets are not built.")
  return()
endif()

set(_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(_fuzz_libraries coddyac_entropy coddyac_connectivity_decoder coddyac_geometry_decoder coddyac_asset
    coddyac_connectivity_encoder coddyac_geometry_encoder coddyac_container_writer coddyac_cook coddyac_import_gltf)
foreach(_lib ${_fuzz_libraries})
  if(TARGET ${_lib})
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link ${_fuzz_sanitizers})
    target_link_options(${_lib} INTERFACE -fsanitize=address,undefined)
  endif()
endforeach()

# coddyac_fuzzer(name SOURCES ... DEPS ...): a libFuzzer executable.
function(coddyac_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  foreach(_dep ${ARG_DEPS})
    if(NOT TARGET ${_dep})
      message(STATUS "fuzz target ${name} skipped: ${_dep} is not part of this build")
      return()
    endif()
  endforeach()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} coddyac_runtime_internal)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${_fuzz_sanitizers})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  coddyac_set_warnings(${name})
endfunction()

coddyac_fuzzer(fuzz_asset SOURCES fuzz_asset.cpp DEPS coddyac_asset)
coddyac_fuzzer(fuzz_connectivity SOURCES fuzz_connectivity.cpp DEPS coddyac_connectivity_decoder)
coddyac_fuzzer(fuzz_geometry SOURCES fuzz_geometry.cpp DEPS coddyac_geometry_decoder coddyac_connectivity_encoder)
coddyac_fuzzer(fuzz_gltf SOURCES fuzz_gltf.cpp DEPS coddyac_import_gltf)

# The seed corpus generator (a plain program, run by hand: see README.md).
if(TARGET coddyac_cook AND TARGET coddyac_import_gltf AND TARGET coddyac_geometry_encoder)
  add_executable(coddyac_fuzz_corpus make_corpus.cpp)
  target_link_libraries(coddyac_fuzz_corpus PRIVATE coddyac_cook coddyac_import_gltf coddyac_connectivity_encoder
                                                     coddyac_geometry_encoder coddyac_runtime_internal)
  target_include_directories(coddyac_fuzz_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  coddyac_set_warnings(coddyac_fuzz_corpus)
endif()
