# A C++ program built with nothing but the compiler and `pkg-config --cflags --libs coddyac`
# against the installed prefix (made by install_test.cmake); it must decode a cooked asset exactly
# like the installed coddyac-decode. Also checks that coddyac-vulkan.pc resolves.
#   -DPREFIX=<install prefix> -DSOURCE_DIR=<project root> -DWORK=<scratch dir> -DCXX=<C++ compiler>
#   [-DCXX_FLAGS=<flags the main build's libraries need, e.g. its sanitizers>]
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/integration_common.cmake")
require_vars(PREFIX SOURCE_DIR WORK CXX)

find_program(PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
set(_bin "${PREFIX}/bin")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

file(GLOB_RECURSE _pc "${PREFIX}/*/pkgconfig/coddyac.pc")
get_filename_component(_pc_dir "${_pc}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${_pc_dir}")
run("${PKG_CONFIG}" --cflags --libs coddyac)
string(STRIP "${RUN_OUTPUT}" _flags)
separate_arguments(_flags UNIX_COMMAND "${_flags}")
message(STATUS "pkg-config coddyac: ${_flags}")

separate_arguments(_extra UNIX_COMMAND "${CXX_FLAGS}")
run("${CXX}" -std=c++20 ${_extra} "${SOURCE_DIR}/tests/integration/consumer/asset_check.cpp" ${_flags}
    -o "${WORK}/asset_check")

run("${_bin}/coddyac-make-sample" "${WORK}/sample" --frames 12)
run("${_bin}/coddyac-cook" "${WORK}/sample" -o "${WORK}/sample.cmp" --quiet --segment-frames 8)
run("${WORK}/asset_check" "${WORK}/sample.cmp" "${WORK}/frames.f32")
message(STATUS "${RUN_OUTPUT}")
run("${_bin}/coddyac-decode" "${WORK}/sample.cmp" --frames "${WORK}/reference.f32")
expect_same_file("${WORK}/frames.f32" "${WORK}/reference.f32" "pkg-config build vs coddyac-decode")

if(EXISTS "${_pc_dir}/coddyac-vulkan.pc")
  run("${PKG_CONFIG}" --libs coddyac-vulkan)
  if(NOT RUN_OUTPUT MATCHES "-lcoddyac_vulkan.*-lcoddyac_streaming.*-lvulkan")
    message(FATAL_ERROR "coddyac-vulkan.pc: unexpected libraries: ${RUN_OUTPUT}")
  endif()
endif()
