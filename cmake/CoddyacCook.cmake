# coddyac_cook(TARGET name SOURCES a.glb b/frames ... [OPTIONS --error 0.2 ...] [OUTPUT_DIR dir] [DEPENDS files...])
#
# Adds one build rule per asset: <OUTPUT_DIR>/<name of the source without extension>.cmp, cooked by
# coddyac-cook. A rule reruns when its input, the cooker or the options change (the options are
# written to a stamp file that the rule depends on), so Ninja cooks assets in parallel and build
# caches can share the results: the cooker's output is byte-identical for the same input and
# options. `name` is a custom target that depends on every cooked asset; the list of outputs is
# left in the variable <name>_OUTPUTS and in the target's property CODDYAC_OUTPUTS.
# A source may be a file (.gltf/.glb) or a directory of per-frame .obj files.
function(coddyac_cook)
  cmake_parse_arguments(ARG "" "TARGET;OUTPUT_DIR" "SOURCES;OPTIONS;DEPENDS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_SOURCES)
    message(FATAL_ERROR "coddyac_cook: TARGET and SOURCES are required")
  endif()
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/cooked")
  endif()
  if(TARGET coddyac::cook)
    set(_cooker coddyac::cook)
  elseif(TARGET coddyac-cook)
    set(_cooker coddyac-cook)
  else()
    message(FATAL_ERROR "coddyac_cook: no coddyac-cook tool (find_package(coddyac) or build Coddyac first)")
  endif()

  set(_outputs)
  foreach(_source ${ARG_SOURCES})
    get_filename_component(_source_abs "${_source}" ABSOLUTE)
    get_filename_component(_name "${_source_abs}" NAME_WE)
    set(_output "${ARG_OUTPUT_DIR}/${_name}.cmp")
    set(_stamp "${ARG_OUTPUT_DIR}/${_name}.cmp.options")
    string(JOIN " " _options_text ${ARG_OPTIONS})
    file(CONFIGURE OUTPUT "${_stamp}" CONTENT "${_options_text}\n")  # rewritten only on change
    set(_inputs "${_source_abs}")
    if(IS_DIRECTORY "${_source_abs}")
      file(GLOB _inputs CONFIGURE_DEPENDS "${_source_abs}/*.obj")
    endif()
    add_custom_command(
      OUTPUT "${_output}"
      COMMAND ${_cooker} "${_source_abs}" -o "${_output}" --quiet ${ARG_OPTIONS}
      DEPENDS ${_inputs} "${_stamp}" ${_cooker} ${ARG_DEPENDS}
      COMMENT "Cooking ${_name}.cmp"
      VERBATIM)
    list(APPEND _outputs "${_output}")
  endforeach()
  add_custom_target(${ARG_TARGET} ALL DEPENDS ${_outputs})
  set_property(TARGET ${ARG_TARGET} PROPERTY CODDYAC_OUTPUTS "${_outputs}")
  set(${ARG_TARGET}_OUTPUTS "${_outputs}" PARENT_SCOPE)
endfunction()
