# coddyac-bench: Coddyac against Draco, meshoptimizer + zstd and zstd on the same frames.
# The peers are optional: each is built where its Debian package is found (compile definitions
# CODDYAC_HAVE_DRACO / CODDYAC_HAVE_MESHOPT); the tool says in its output which ones are missing.
# Coddyac itself is measured through the cook API, so the tool needs the cook library whole.
if(NOT (TARGET coddyac_cook AND TARGET coddyac_import_gltf AND TARGET coddyac_connectivity_encoder
        AND TARGET coddyac_geometry_encoder AND TARGET coddyac_asset))
  message(STATUS "coddyac-bench: not built (the cook library is not complete in this tree)")
  return()
endif()

find_package(draco CONFIG QUIET)
find_package(meshoptimizer CONFIG QUIET)

set(_bench_sources bench_main.cpp bench_error.cpp run_coddyac.cpp peer_zstd.cpp zstd_util.cpp report.cpp svg_plot.cpp)
set(_bench_peers "")
if(TARGET meshoptimizer::meshoptimizer)
  list(APPEND _bench_sources peer_meshopt.cpp)
  list(APPEND _bench_peers meshoptimizer::meshoptimizer)
  set(_have_meshopt ON)
endif()
if(TARGET draco::draco)
  list(APPEND _bench_sources peer_draco.cpp)
  # libdraco exports its own (older) tinygltf symbols: tinygltf must come first on the link line
  # so that the glTF importer binds to the real one.
  list(APPEND _bench_peers TinyGLTF::TinyGLTF draco::draco)
  set(_have_draco ON)
endif()

if(TARGET zstd::libzstd_shared)
  set(_bench_zstd zstd::libzstd_shared)
else()
  set(_bench_zstd zstd::libzstd_static)
endif()

add_executable(coddyac-bench ${_bench_sources})
target_link_libraries(coddyac-bench PRIVATE TinyGLTF::TinyGLTF coddyac_cook coddyac_import_gltf coddyac_geometry_encoder
                                            coddyac_asset ${_bench_zstd} ${_bench_peers})
if(_have_draco)
  target_compile_definitions(coddyac-bench PRIVATE CODDYAC_HAVE_DRACO=1)
endif()
if(_have_meshopt)
  target_compile_definitions(coddyac-bench PRIVATE CODDYAC_HAVE_MESHOPT=1)
endif()
coddyac_set_warnings(coddyac-bench)
foreach(_peer draco meshopt)
  if(_have_${_peer})
    set(_peer_${_peer} "built")
  else()
    set(_peer_${_peer} "not found, left out")
  endif()
endforeach()
message(STATUS "coddyac-bench: Draco ${draco_VERSION} ${_peer_draco}; meshoptimizer ${meshoptimizer_VERSION} ${_peer_meshopt}")
