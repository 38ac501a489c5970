# coddyac_set_warnings(target): the project's warning level, errors when CODDYAC_WERROR is on.
function(coddyac_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference)
  if(CODDYAC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# coddyac_add_subdirectories(dir...): adds the listed subdirectories that exist yet.
macro(coddyac_add_existing_subdirectories)
  foreach(_dir ${ARGN})
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt")
      add_subdirectory(${_dir})
    endif()
  endforeach()
endmacro()
