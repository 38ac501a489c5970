# Tests of the sample engine: headless renders against golden images, the windowed player under
# Xvfb with scripted input, the contact sheet, the script parser and the command line.
# Goldens: tests/player/golden/*.png, regenerated with CODDYAC_UPDATE_GOLDENS=1 (see README.md).
if(NOT TARGET coddyac-player)
  return()
endif()

set(_player_dir "${PROJECT_SOURCE_DIR}/samples/player")
coddyac_add_test(player_test
  SOURCES player_test.cpp image_compare.cpp ${_player_dir}/image_codec.cpp ${_player_dir}/script.cpp
  DEPS coddyac_runtime_internal
  LABELS player
  TIMEOUT 300)
target_include_directories(player_test PRIVATE ${_player_dir} ${PROJECT_SOURCE_DIR}/runtime/include)
add_dependencies(player_test coddyac-player)

# The built-in sample is made and cooked by the project's tools when they are part of the build.
set(_make_sample "")
set(_cook "")
if(TARGET coddyac-make-sample AND TARGET coddyac-cook)
  set(_make_sample "$<TARGET_FILE:coddyac-make-sample>")
  set(_cook "$<TARGET_FILE:coddyac-cook>")
  add_dependencies(player_test coddyac-make-sample coddyac-cook)
endif()
target_compile_definitions(player_test PRIVATE
  PLAYER_EXE="$<TARGET_FILE:coddyac-player>"
  MAKE_SAMPLE_EXE="${_make_sample}"
  COOK_EXE="${_cook}"
  GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
