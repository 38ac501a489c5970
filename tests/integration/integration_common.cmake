# Helpers shared by the integration test scripts (run with cmake -P).

# run(<command...>): runs the command; fails the test with its output when it fails. Leaves
# stdout + stderr in RUN_OUTPUT.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    list(JOIN ARGN " " _command)
    message(FATAL_ERROR "failed (${_rc}): ${_command}\n${_out}\n${_err}")
  endif()
  set(RUN_OUTPUT "${_out}${_err}" PARENT_SCOPE)
endfunction()

# require_vars(<names...>): every -D argument the script needs.
function(require_vars)
  foreach(_name ${ARGN})
    if(NOT DEFINED ${_name} OR "${${_name}}" STREQUAL "")
      message(FATAL_ERROR "missing -D${_name}=...")
    endif()
  endforeach()
endfunction()

# expect_same_file(a b what): the two files are byte-identical.
function(expect_same_file a b what)
  file(SHA256 "${a}" _ha)
  file(SHA256 "${b}" _hb)
  if(NOT _ha STREQUAL _hb)
    message(FATAL_ERROR "${what}: ${a} and ${b} differ")
  endif()
endfunction()

# count_matches(out regex text): how many times regex occurs in text.
function(count_matches out regex text)
  string(REGEX MATCHALL "${regex}" _all "${text}")
  list(LENGTH _all _n)
  set(${out} ${_n} PARENT_SCOPE)
endfunction()
