# The command-line tools. coddyac-cook and coddyac-decode need the codecs; until those areas are
# in the tree only coddyac-info and coddyac-make-sample are built.
function(coddyac_tool name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE coddyac_cook)
  coddyac_set_warnings(${name})
endfunction()

coddyac_tool(coddyac-info info_main.cpp)
coddyac_tool(coddyac-make-sample make_sample_main.cpp)
if(TARGET coddyac_connectivity_encoder AND TARGET coddyac_geometry_encoder AND TARGET coddyac_connectivity_decoder
   AND TARGET coddyac_geometry_decoder)
  coddyac_tool(coddyac-cook cook_main.cpp)
  coddyac_tool(coddyac-decode decode_main.cpp frame_producer.cpp)
  if(TARGET coddyac_vulkan)
    target_link_libraries(coddyac-decode PRIVATE coddyac_vulkan)
    target_compile_definitions(coddyac-decode PRIVATE CODDYAC_TOOLS_HAVE_VULKAN)
  endif()
  if(TARGET coddyac_import_gltf)
    target_compile_definitions(coddyac-cook PRIVATE CODDYAC_TOOLS_HAVE_GLTF)
  endif()
endif()
