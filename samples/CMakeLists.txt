# The sample engine (player) and small integration examples, each in its own folder.
foreach(_sample player host_engine)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_sample}/CMakeLists.txt")
    add_subdirectory(${_sample})
  endif()
endforeach()
