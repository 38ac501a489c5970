coddyac_add_test(gpu_test
  SOURCES gpu_test.cpp
  DEPS coddyac::vulkan
  LABELS gpu)
# Real cooked assets (the built-in sample and the shared glTF/OBJ assets) once the cook job exists.
if(TARGET coddyac_cook AND TARGET coddyac_connectivity_encoder AND TARGET coddyac_geometry_encoder AND TARGET coddyac_asset)
  target_link_libraries(gpu_test PRIVATE coddyac_cook coddyac_asset)
  target_compile_definitions(gpu_test PRIVATE CODDYAC_HAVE_COOK=1)
  if(TARGET coddyac_import_gltf)
    target_link_libraries(gpu_test PRIVATE coddyac_import_gltf)
    target_compile_definitions(gpu_test PRIVATE CODDYAC_HAVE_GLTF=1)
  endif()
endif()
