# The .cmp container, its tables and the Asset API. Label `codec`: built and run under the
# sanitizers too (needs no tinygltf or Vulkan).
coddyac_add_test(container_test
  SOURCES container_test.cpp asset_tables_test.cpp
  DEPS coddyac_container_writer coddyac_asset
  LABELS codec)
