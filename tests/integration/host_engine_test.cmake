# The host-engine example inside the build tree, headless (lavapipe in CI): makes the built-in
# sample, cooks it into short segments (so the player streams, uploads and releases segments while
# it plays), and plays it with the validation layer: the example fails on any validation message
# or when nothing was drawn. Then checks that it does fail, with a clear status, on a damaged asset.
#   -DMAKE_SAMPLE=<tool> -DCOOK=<tool> -DHOST_ENGINE=<program> -DWORK=<scratch dir>
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/integration_common.cmake")
require_vars(MAKE_SAMPLE COOK HOST_ENGINE WORK)

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
run("${MAKE_SAMPLE}" "${WORK}/sample" --frames 48)
run("${COOK}" "${WORK}/sample" -o "${WORK}/sample.cmp" --segment-frames 16 --quiet)
# 90 frames at 60 Hz: 1.5 s of a 1.57 s clip, through all three segments.
run("${HOST_ENGINE}" "${WORK}/sample.cmp" --frames 90 --validate --output "${WORK}/last_frame.ppm")
message(STATUS "${RUN_OUTPUT}")
string(REGEX MATCH "drawn pixels: ([0-9]+)" _ "${RUN_OUTPUT}")
if(NOT CMAKE_MATCH_1 GREATER 1000)
  message(FATAL_ERROR "expected the sample to cover more than 1000 pixels:\n${RUN_OUTPUT}")
endif()
string(REGEX MATCH "segments uploaded ([0-9]+), released ([0-9]+)" _ "${RUN_OUTPUT}")
if(NOT CMAKE_MATCH_1 GREATER_EQUAL 3 OR NOT CMAKE_MATCH_2 GREATER_EQUAL 1)
  message(FATAL_ERROR "expected the player to upload every segment and release some:\n${RUN_OUTPUT}")
endif()

# A file that is not an asset: the example reports the asset's error and exits 1 (not a crash).
file(WRITE "${WORK}/damaged.cmp" "not a .cmp file, just some text")
execute_process(COMMAND "${HOST_ENGINE}" "${WORK}/damaged.cmp" --frames 2
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(NOT _rc EQUAL 1 OR NOT _err MATCHES "damaged.cmp: ")
  message(FATAL_ERROR "expected exit status 1 and the asset's error for a damaged file, got ${_rc}:\n${_out}${_err}")
endif()
