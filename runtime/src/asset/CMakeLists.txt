# The .cmp container and the Asset API (docs/format.md).
set(_asset_deps coddyac_entropy)
set(_asset_missing "")
foreach(_dep coddyac_connectivity_decoder coddyac_geometry_decoder)
  if(TARGET ${_dep})
    list(APPEND _asset_deps ${_dep})
  else()
    list(APPEND _asset_missing ${_dep})
  endif()
endforeach()
coddyac_runtime_library(coddyac_asset
  SOURCES crc32c.cpp container.cpp asset_tables.cpp mapped_file.cpp asset.cpp
  DEPS ${_asset_deps})
# Until the codec areas land, the asset library builds without them and says so at decode time.
if("coddyac_connectivity_decoder" IN_LIST _asset_missing)
  target_compile_definitions(coddyac_asset PRIVATE CODDYAC_ASSET_NO_CONNECTIVITY_DECODER)
endif()
if("coddyac_geometry_decoder" IN_LIST _asset_missing)
  target_compile_definitions(coddyac_asset PRIVATE CODDYAC_ASSET_NO_GEOMETRY_DECODER)
endif()
