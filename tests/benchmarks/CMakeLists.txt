# Benchmarks print numbers (speed, size, memory); they are built with the tests but not run by
# ctest. Each area has its own folder.
find_package(benchmark REQUIRED)
set(_areas connectivity geometry peers)
if(TARGET coddyac_vulkan)
  list(APPEND _areas gpu)
endif()
foreach(_area ${_areas})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_area}/CMakeLists.txt")
    add_subdirectory(${_area})
  endif()
endforeach()
