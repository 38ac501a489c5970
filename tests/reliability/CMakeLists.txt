# Reliability of the cooker side and the tools on bad input, and the replay of the fuzzers'
# corpora and crash regressions (tests/fuzz). Not codec-only: needs tinygltf and the tools.
set(_reliability_deps coddyac_cook coddyac_import_gltf coddyac_connectivity_encoder coddyac_geometry_encoder coddyac_asset)
set(_reliability_ready ON)
foreach(_dep ${_reliability_deps} coddyac-cook coddyac-decode)
  if(NOT TARGET ${_dep})
    set(_reliability_ready OFF)
  endif()
endforeach()
if(_reliability_ready)
  coddyac_add_test(reliability_test
    SOURCES gltf_hostile_test.cpp tools_bad_input_test.cpp regression_replay_test.cpp
    DEPS ${_reliability_deps}
    LABELS reliability)
  add_dependencies(reliability_test coddyac-cook coddyac-decode)
  target_compile_definitions(reliability_test PRIVATE
    CODDYAC_COOK_TOOL="$<TARGET_FILE:coddyac-cook>" CODDYAC_DECODE_TOOL="$<TARGET_FILE:coddyac-decode>")
endif()
