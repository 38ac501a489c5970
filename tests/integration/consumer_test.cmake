# A game project against the installed package (the prefix made by install_test.cmake), the way a
# user builds it: find_package(coddyac), coddyac_cook() for two assets, the host-engine example and
# a CPU-only program built from the package. Checks, in order:
#   1. it configures and builds with the installed package only (not the build tree);
#   2. a second build has no work to do (`ninja -n -d explain`);
#   3. the cooked files are byte-identical to a direct coddyac-cook run with the same options;
#   4. touching one asset's input (or adding a frame) re-cooks that asset only, nothing is relinked;
#   5. changing OPTIONS re-cooks every asset (and only the assets), again equal to direct runs;
#   6. the programs it built run: asset_check decodes like coddyac-decode, the host engine draws.
#   -DPREFIX=<install prefix> -DSOURCE_DIR=<project root> -DWORK=<scratch dir> -DNINJA=<ninja>
#   -DCXX=<C++ compiler> [-DGLTF_ASSET=<a .gltf to cook as the second asset>]
#   [-DCXX_FLAGS=<flags the main build's libraries need, e.g. its sanitizers>]
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/integration_common.cmake")

# A change made right after a build can get the same file-system timestamp as the outputs that
# build wrote (coarse timestamp granularity), and then looks like no change: wait a little first.
function(settle_clock)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E sleep 1.1)
endfunction()

require_vars(PREFIX SOURCE_DIR WORK NINJA CXX)

set(_bin "${PREFIX}/bin")
set(_build "${WORK}/build")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/assets")

# The project's assets: the built-in sample as an OBJ sequence, and a glTF with external buffers
# (from the shared assets when present, else a second, shorter OBJ sequence).
run("${_bin}/coddyac-make-sample" "${WORK}/assets/flag" --frames 24)
set(_assets "${WORK}/assets/flag")
if(GLTF_ASSET AND EXISTS "${GLTF_ASSET}")
  get_filename_component(_gltf_dir "${GLTF_ASSET}" DIRECTORY)
  file(COPY "${_gltf_dir}/" DESTINATION "${WORK}/assets/gltf" NO_SOURCE_PERMISSIONS)
  get_filename_component(_gltf_name "${GLTF_ASSET}" NAME)
  list(APPEND _assets "${WORK}/assets/gltf/${_gltf_name}")
else()
  run("${_bin}/coddyac-make-sample" "${WORK}/assets/short" --frames 8)
  list(APPEND _assets "${WORK}/assets/short")
endif()
list(LENGTH _assets _asset_count)

function(configure_consumer options)
  # execute_process directly: run() would split the list-valued -D arguments into separate words.
  execute_process(COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_LIST_DIR}/consumer" -B "${_build}" -G Ninja
      "-DCMAKE_MAKE_PROGRAM=${NINJA}" "-DCMAKE_CXX_COMPILER=${CXX}" -DCMAKE_BUILD_TYPE=Release
      "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_PREFIX_PATH=${PREFIX}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
      "-DCONSUMER_ASSETS=${_assets}" "-DCONSUMER_COOK_OPTIONS=${options}"
      "-DHOST_ENGINE_DIR=${SOURCE_DIR}/samples/host_engine"
    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "configuring the consumer failed (${_rc}):\n${_out}\n${_err}")
  endif()
  set(RUN_OUTPUT "${_out}${_err}" PARENT_SCOPE)
endfunction()

# What a dry run would do: the commands' descriptions and ninja's explanations.
function(dry_run out)
  run("${NINJA}" -C "${_build}" -n -d explain)
  set(${out} "${RUN_OUTPUT}" PARENT_SCOPE)
endfunction()

# Each cooked output equals coddyac-cook run by hand with `options`.
function(expect_direct_cooks options)
  file(MAKE_DIRECTORY "${WORK}/direct")
  foreach(_source ${_assets})
    get_filename_component(_name "${_source}" NAME_WE)
    run("${_bin}/coddyac-cook" "${_source}" -o "${WORK}/direct/${_name}.cmp" --quiet ${options})
    expect_same_file("${_build}/cooked/${_name}.cmp" "${WORK}/direct/${_name}.cmp" "coddyac_cook() output")
  endforeach()
endfunction()

# 1. Configure and build.
configure_consumer("--error;0.5")
if(NOT RUN_OUTPUT MATCHES "coddyac found in ([^\n]*)")
  message(FATAL_ERROR "no 'coddyac found' line:\n${RUN_OUTPUT}")
endif()
string(FIND "${CMAKE_MATCH_1}" "${PREFIX}" _in_prefix)
if(NOT _in_prefix EQUAL 0)
  message(FATAL_ERROR "find_package(coddyac) found ${CMAKE_MATCH_1}, not the package in ${PREFIX}")
endif()
run("${NINJA}" -C "${_build}")
foreach(_file asset_check host_engine/coddyac-host-engine)
  if(NOT EXISTS "${_build}/${_file}")
    message(FATAL_ERROR "the consumer build did not produce ${_file}")
  endif()
endforeach()

# 2. A no-op rebuild.
dry_run(_out)
if(NOT _out MATCHES "no work to do")
  message(FATAL_ERROR "a second build is not a no-op:\n${_out}")
endif()

# 3. Byte-identical to the tool.
expect_direct_cooks("--error;0.5")

# 4. One changed input: one cook, nothing else.
list(GET _assets 0 _first)
file(GLOB _frames "${_first}/*.obj")
list(GET _frames 0 _frame)
settle_clock()
file(TOUCH "${_frame}")
dry_run(_out)
count_matches(_cooks "Cooking [^\n]*\\.cmp" "${_out}")
if(NOT _cooks EQUAL 1 OR NOT _out MATCHES "Cooking flag\\.cmp" OR _out MATCHES "Linking")
  message(FATAL_ERROR "touching one frame of flag should re-cook flag.cmp only:\n${_out}")
endif()
run("${NINJA}" -C "${_build}")
# A new frame in the folder: CMake re-runs (the folder is a configure dependency), the new frame
# becomes an input and flag.cmp is re-cooked, the other asset is not.
list(GET _frames -1 _last_frame)
settle_clock()
file(COPY_FILE "${_last_frame}" "${_first}/0024.obj")
run("${NINJA}" -C "${_build}")
count_matches(_cooks "Cooking [^\n]*\\.cmp" "${RUN_OUTPUT}")
if(NOT RUN_OUTPUT MATCHES "Re-running CMake" OR NOT _cooks EQUAL 1 OR NOT RUN_OUTPUT MATCHES "Cooking flag\\.cmp")
  message(FATAL_ERROR "a new frame should re-run CMake and re-cook flag.cmp only:\n${RUN_OUTPUT}")
endif()
# A frame removed: re-cooked too (Ninja alone does not rebuild for an input that disappeared; the
# options stamp lists the inputs), and the next build is a no-op.
settle_clock()
file(REMOVE "${_first}/0024.obj")
run("${NINJA}" -C "${_build}")
count_matches(_cooks "Cooking [^\n]*\\.cmp" "${RUN_OUTPUT}")
if(NOT _cooks EQUAL 1 OR NOT RUN_OUTPUT MATCHES "Cooking flag\\.cmp")
  message(FATAL_ERROR "a removed frame should re-cook flag.cmp only:\n${RUN_OUTPUT}")
endif()
dry_run(_out)
if(NOT _out MATCHES "no work to do")
  message(FATAL_ERROR "the build after a removed frame is not a no-op:\n${_out}")
endif()
# A .gltf's external buffer is an input of its rule too.
file(GLOB _buffers "${WORK}/assets/gltf/*.bin")
if(_buffers)
  list(GET _buffers 0 _buffer)
  settle_clock()
  file(TOUCH "${_buffer}")
  dry_run(_out)
  count_matches(_cooks "Cooking [^\n]*\\.cmp" "${_out}")
  if(NOT _cooks EQUAL 1 OR _out MATCHES "Cooking flag")
    message(FATAL_ERROR "touching the glTF's buffer should re-cook that asset only:\n${_out}")
  endif()
  run("${NINJA}" -C "${_build}")
endif()

# 5. New options: every asset re-cooked, nothing relinked; outputs follow the new options.
file(SHA256 "${_build}/cooked/flag.cmp" _before)
configure_consumer("--error;0.25;--segment-frames;16")
dry_run(_out)
count_matches(_cooks "Cooking [^\n]*\\.cmp" "${_out}")
if(NOT _cooks EQUAL _asset_count OR _out MATCHES "Linking")
  message(FATAL_ERROR "changing OPTIONS should re-cook the ${_asset_count} assets and nothing else:\n${_out}")
endif()
run("${NINJA}" -C "${_build}")
file(SHA256 "${_build}/cooked/flag.cmp" _after)
if(_before STREQUAL _after)
  message(FATAL_ERROR "new OPTIONS gave the same flag.cmp")
endif()
expect_direct_cooks("--error;0.25;--segment-frames;16")
foreach(_source ${_assets})
  get_filename_component(_name "${_source}" NAME_WE)
  if(NOT EXISTS "${_build}/cooked/${_name}.cmp.json")
    message(FATAL_ERROR "STATS: ${_name}.cmp.json is missing")
  endif()
endforeach()
dry_run(_out)
if(NOT _out MATCHES "no work to do")
  message(FATAL_ERROR "the build after an options change is not a no-op:\n${_out}")
endif()

# 6. Run what was built against the package.
run("${_build}/asset_check" "${_build}/cooked/flag.cmp" "${WORK}/flag.f32")
message(STATUS "${RUN_OUTPUT}")
run("${_bin}/coddyac-decode" "${_build}/cooked/flag.cmp" --frames "${WORK}/flag_reference.f32")
expect_same_file("${WORK}/flag.f32" "${WORK}/flag_reference.f32" "asset_check (coddyac::runtime) vs coddyac-decode")
run("${_build}/host_engine/coddyac-host-engine" "${_build}/cooked/flag.cmp" --frames 30 --validate)
message(STATUS "${RUN_OUTPUT}")
