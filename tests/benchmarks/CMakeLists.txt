# Benchmarks print numbers (speed, size, memory); they are built with the tests but not run by
# ctest. Each area has its own folder.
find_package(benchmark REQUIRED)
foreach(_area connectivity geometry gpu peers)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_area}/CMakeLists.txt")
    add_subdirectory(${_area})
  endif()
endforeach()
