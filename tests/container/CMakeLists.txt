# The .cmp container, its tables and the Asset API. Label `codec`: built and run under the
# sanitizers too (needs no tinygltf or Vulkan).
set(_container_sources container_test.cpp asset_tables_test.cpp)
set(_container_deps coddyac_container_writer coddyac_asset)
# Whole assets through the real codecs, once both are in the tree.
if(TARGET coddyac_connectivity_encoder AND TARGET coddyac_geometry_encoder)
  list(APPEND _container_sources asset_roundtrip_test.cpp)
  list(APPEND _container_deps coddyac_connectivity_encoder coddyac_geometry_encoder)
endif()
coddyac_add_test(container_test SOURCES ${_container_sources} DEPS ${_container_deps} LABELS codec)
