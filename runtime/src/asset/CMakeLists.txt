# The .cmp container and the Asset API (docs/format.md).
coddyac_runtime_library(coddyac_asset
  SOURCES crc32c.cpp container.cpp asset_tables.cpp mapped_file.cpp asset.cpp
  DEPS coddyac_connectivity_decoder coddyac_geometry_decoder coddyac_entropy)
