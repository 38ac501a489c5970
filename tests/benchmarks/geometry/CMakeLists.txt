add_executable(geometry_bench geometry_bench.cpp)
target_link_libraries(geometry_bench PRIVATE coddyac_geometry_encoder coddyac_connectivity_encoder
  coddyac_connectivity_decoder coddyac_cook coddyac_runtime_internal)
target_include_directories(geometry_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(geometry_bench PRIVATE CODDYAC_ASSETS_DIR="${CODDYAC_ASSETS_DIR}")
coddyac_set_warnings(geometry_bench)

# Where the bits go, and idealised costs of alternative predictors and contexts (tuning tool).
add_executable(geometry_analysis geometry_analysis.cpp)
target_link_libraries(geometry_analysis PRIVATE coddyac_geometry_encoder coddyac_connectivity_encoder
  coddyac_connectivity_decoder coddyac_cook coddyac_runtime_internal)
target_include_directories(geometry_analysis PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/cooker/src)
target_compile_definitions(geometry_analysis PRIVATE CODDYAC_ASSETS_DIR="${CODDYAC_ASSETS_DIR}")
coddyac_set_warnings(geometry_analysis)
