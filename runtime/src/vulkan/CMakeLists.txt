set(_vulkan_sources vulkan_util.cpp normal_adjacency.cpp gpu_asset.cpp gpu_instance.cpp headless_context.cpp
                    gpu_decode.cpp player.cpp)
set(_vulkan_deps Vulkan::Vulkan coddyac_streaming)
# Player::open reads a .cmp through coddyac::Asset: only where the asset library is part of the build.
if(TARGET coddyac_asset)
  list(APPEND _vulkan_sources player_open.cpp)
  list(APPEND _vulkan_deps coddyac_asset)
endif()
coddyac_runtime_library(coddyac_vulkan SOURCES ${_vulkan_sources} DEPS ${_vulkan_deps})
target_link_libraries(coddyac_vulkan PRIVATE coddyac_shaders)
add_library(coddyac::vulkan ALIAS coddyac_vulkan)
