# gpu_bench: GPU reconstruction time per frame (lavapipe in CI), the CPU reference in ns per
# vertex-frame, and GPU memory of an asset against raw positions and a 16-bit vertex animation
# texture. Prints numbers; not run by ctest.
add_executable(gpu_bench gpu_bench.cpp)
target_link_libraries(gpu_bench PRIVATE coddyac::vulkan benchmark::benchmark coddyac_test_support)
if(TARGET coddyac_geometry_decoder)
  target_link_libraries(gpu_bench PRIVATE coddyac_geometry_decoder)
  target_compile_definitions(gpu_bench PRIVATE CODDYAC_HAVE_CPU_RECONSTRUCT=1)
endif()
coddyac_set_warnings(gpu_bench)
