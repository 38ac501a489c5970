# coddyac-player: the sample engine (window with GLFW, or headless PNG rendering).
find_package(glfw3 3.3 REQUIRED)

set(_player_sources
  app.cpp camera.cpp demo_animation.cpp headless_mode.cpp image_codec.cpp main.cpp mesh_renderer.cpp
  options.cpp overlay.cpp render_target.cpp script.cpp text.cpp vk_context.cpp window_mode.cpp)
# .cmp playback needs the runtime's Vulkan module and asset reader; without them the player still
# builds (the --demo animation only) so that the tree always configures.
if(TARGET coddyac_vulkan AND TARGET coddyac_asset AND TARGET coddyac_streaming)
  list(APPEND _player_sources runtime_animation.cpp)
  set(_player_runtime coddyac_vulkan coddyac_asset coddyac_streaming)
else()
  message(STATUS "coddyac-player: runtime Vulkan module not available yet; building the demo-only player")
  list(APPEND _player_sources runtime_animation_unavailable.cpp)
  set(_player_runtime)
endif()

add_executable(coddyac-player ${_player_sources})
target_include_directories(coddyac-player PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/include)
target_link_libraries(coddyac-player PRIVATE coddyac_shaders glfw Vulkan::Vulkan Threads::Threads ${_player_runtime})
coddyac_set_warnings(coddyac-player)
# Vulkan structs are initialised as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};` (the rest
# zeroed, as the API intends); -Wextra would flag every one of them.
target_compile_options(coddyac-player PRIVATE -Wno-missing-field-initializers)
