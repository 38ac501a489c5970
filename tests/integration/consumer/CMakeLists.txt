# A game project as a user writes it: finds the installed Coddyac, cooks its assets in the build
# with coddyac_cook(), builds the host-engine example and a small CPU-only program against the
# package. Configured by tests/integration/consumer_test.cmake with
#   -DCMAKE_PREFIX_PATH=<install prefix> -DCONSUMER_ASSETS=<sources> -DCONSUMER_COOK_OPTIONS=<options>
#   -DHOST_ENGINE_DIR=<samples/host_engine>
# It deliberately sets no C++ standard: the exported targets must carry C++20 themselves.
cmake_minimum_required(VERSION 3.25)
project(coddyac_consumer LANGUAGES CXX)

find_package(coddyac 0.1 REQUIRED)
foreach(_target coddyac::runtime coddyac::vulkan coddyac::cook coddyac::decode coddyac::info coddyac::make-sample)
  if(NOT TARGET ${_target})
    message(FATAL_ERROR "find_package(coddyac) did not define ${_target}")
  endif()
endforeach()
message(STATUS "coddyac found in ${coddyac_DIR}")

coddyac_cook(TARGET game_assets SOURCES ${CONSUMER_ASSETS} OPTIONS ${CONSUMER_COOK_OPTIONS} STATS)
message(STATUS "cooked assets: ${game_assets_OUTPUTS}")

add_executable(asset_check asset_check.cpp)
target_link_libraries(asset_check PRIVATE coddyac::runtime)

if(HOST_ENGINE_DIR)
  add_subdirectory("${HOST_ENGINE_DIR}" host_engine)
endif()
