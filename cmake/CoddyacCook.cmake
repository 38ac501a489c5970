# coddyac_cook(TARGET name SOURCES a.glb b/frames ... [OPTIONS --error 0.2 ...] [OUTPUT_DIR dir]
#              [DEPENDS files...] [JOB_POOL pool] [STATS])
#
# Adds one build rule per asset: <OUTPUT_DIR>/<name of the source without extension>.cmp, cooked by
# coddyac-cook (default OUTPUT_DIR: ${CMAKE_CURRENT_BINARY_DIR}/cooked). A rule reruns when its
# input, the cooker or the options change (the options are written to a stamp file that the rule
# depends on, rewritten only when they change), so Ninja cooks assets in parallel and build caches
# can share the results: the cooker's output is byte-identical for the same input and options.
#   SOURCES  a .glb, a .gltf (its external buffers and images are dependencies too) or a directory
#            of per-frame .obj files (adding or removing a frame re-runs CMake, which re-globs).
#            Two sources with the same name would cook to the same file: refused.
#   OPTIONS  passed to coddyac-cook as they are (see docs/cooker.md); --quiet is always added.
#   DEPENDS  more files every rule depends on.
#   JOB_POOL a Ninja job pool for the rules (to bound how many cooks run at once).
#   STATS    also write <name>.cmp.json (coddyac-cook --stats) next to each output.
# `name` is a custom target (part of ALL) that depends on every cooked asset; the list of outputs
# is left in the variable <name>_OUTPUTS and in the target's property CODDYAC_OUTPUTS.
include_guard(GLOBAL)

# The external files a .gltf refers to (buffers and images with a relative uri), as absolute paths.
function(_coddyac_gltf_dependencies gltf out_var)
  set(_files)
  file(READ "${gltf}" _json)
  get_filename_component(_dir "${gltf}" DIRECTORY)
  foreach(_kind buffers images)
    string(JSON _count ERROR_VARIABLE _error LENGTH "${_json}" ${_kind})
    if(_error)
      continue()
    endif()
    if(_count GREATER 0)
      math(EXPR _last "${_count} - 1")
      foreach(_i RANGE ${_last})
        string(JSON _uri ERROR_VARIABLE _error GET "${_json}" ${_kind} ${_i} uri)
        if(NOT _error AND NOT _uri MATCHES "^[a-zA-Z][a-zA-Z0-9+.-]*:")  # skip data: and other schemes
          string(REGEX REPLACE "%20" " " _uri "${_uri}")
          list(APPEND _files "${_dir}/${_uri}")
        endif()
      endforeach()
    endif()
  endforeach()
  set(${out_var} "${_files}" PARENT_SCOPE)
endfunction()

function(coddyac_cook)
  cmake_parse_arguments(ARG "STATS" "TARGET;OUTPUT_DIR;JOB_POOL" "SOURCES;OPTIONS;DEPENDS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_SOURCES)
    message(FATAL_ERROR "coddyac_cook: TARGET and SOURCES are required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "coddyac_cook: unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/cooked")
  endif()
  get_filename_component(ARG_OUTPUT_DIR "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  # The installed package names the tool coddyac::cook; inside the Coddyac build it is coddyac-cook.
  if(TARGET coddyac::cook)
    set(_cooker coddyac::cook)
  elseif(TARGET coddyac-cook)
    set(_cooker coddyac-cook)
  else()
    message(FATAL_ERROR "coddyac_cook: no coddyac-cook tool (find_package(coddyac) or build Coddyac first)")
  endif()
  set(_pool)
  if(ARG_JOB_POOL)
    set(_pool JOB_POOL ${ARG_JOB_POOL})
  endif()

  string(JOIN " " _options_text ${ARG_OPTIONS})
  set(_outputs)
  foreach(_source ${ARG_SOURCES})
    get_filename_component(_source_abs "${_source}" ABSOLUTE)
    if(NOT EXISTS "${_source_abs}")
      message(FATAL_ERROR "coddyac_cook: ${_source_abs} does not exist")
    endif()
    get_filename_component(_name "${_source_abs}" NAME_WE)
    set(_output "${ARG_OUTPUT_DIR}/${_name}.cmp")
    if(_output IN_LIST _outputs)
      message(FATAL_ERROR "coddyac_cook: two sources cook to ${_output}; give them different names")
    endif()
    set(_stamp "${ARG_OUTPUT_DIR}/${_name}.cmp.options")

    set(_inputs "${_source_abs}")
    if(IS_DIRECTORY "${_source_abs}")
      # The frames are the rule's inputs. The directory itself is a configure dependency: adding
      # or removing a frame changes its modification time, so CMake re-globs (no CONFIGURE_DEPENDS
      # glob, which would re-run on every build and keep `ninja -n` from ever being a no-op).
      file(GLOB _inputs "${_source_abs}/*.obj")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_source_abs}")
    elseif(_source_abs MATCHES "\\.gltf$")
      _coddyac_gltf_dependencies("${_source_abs}" _external)
      list(APPEND _inputs ${_external})
      # Re-run CMake when the .gltf changes, since that may change the list of external files.
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_source_abs}")
    endif()
    # The stamp holds the options and the list of inputs, rewritten only when one changes: a frame
    # removed or renamed must re-cook too (a dependency that disappears does not make Ninja rebuild).
    string(REPLACE ";" "\n" _input_lines "${_inputs}")
    set(_stamp_text "${_options_text}\n${_input_lines}\n")
    set(_old_stamp_text "")
    if(EXISTS "${_stamp}")
      file(READ "${_stamp}" _old_stamp_text)
    endif()
    if(NOT _old_stamp_text STREQUAL _stamp_text)
      file(WRITE "${_stamp}" "${_stamp_text}")
    endif()

    set(_rule_outputs "${_output}")
    set(_stats_args)
    if(ARG_STATS)
      list(APPEND _rule_outputs "${_output}.json")
      set(_stats_args --stats "${_output}.json")
    endif()
    add_custom_command(
      OUTPUT ${_rule_outputs}
      COMMAND ${_cooker} "${_source_abs}" -o "${_output}" --quiet ${_stats_args} ${ARG_OPTIONS}
      DEPENDS ${_inputs} "${_stamp}" ${_cooker} ${ARG_DEPENDS}
      COMMENT "Cooking ${_name}.cmp"
      ${_pool}
      VERBATIM)
    list(APPEND _outputs "${_output}")
  endforeach()
  add_custom_target(${ARG_TARGET} ALL DEPENDS ${_outputs})
  set_property(TARGET ${ARG_TARGET} PROPERTY CODDYAC_OUTPUTS "${_outputs}")
  set(${ARG_TARGET}_OUTPUTS "${_outputs}" PARENT_SCOPE)
endfunction()
