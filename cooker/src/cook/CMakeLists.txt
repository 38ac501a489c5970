# Import (OBJ sequences), mesh preparation, OBJ output, the built-in sample and the cook job.
set(_cook_sources obj_import.cpp mesh_preparation.cpp obj_export.cpp sample_animation.cpp)
set(_cook_deps coddyac_container_writer coddyac_asset)
# The cook job needs both encoders; until they are in the tree the library holds the rest.
if(TARGET coddyac_connectivity_encoder AND TARGET coddyac_geometry_encoder)
  list(APPEND _cook_sources cook.cpp triangle_matching.cpp)
  list(APPEND _cook_deps coddyac_connectivity_encoder coddyac_geometry_encoder)
endif()
if(TARGET coddyac_import_gltf)
  list(APPEND _cook_deps coddyac_import_gltf)
endif()
coddyac_cooker_library(coddyac_cook SOURCES ${_cook_sources} DEPS ${_cook_deps})
