coddyac_runtime_library(coddyac_vulkan
  SOURCES vulkan_util.cpp normal_adjacency.cpp gpu_asset.cpp gpu_instance.cpp headless_context.cpp gpu_decode.cpp
  DEPS Vulkan::Vulkan coddyac_streaming)
target_link_libraries(coddyac_vulkan PRIVATE coddyac_shaders)
add_library(coddyac::vulkan ALIAS coddyac_vulkan)
