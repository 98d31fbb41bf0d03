# A research code that pulls the dfcouple SOURCE tree in with add_subdirectory().
cmake_minimum_required(VERSION 3.20)
project(dfcouple_consumer_subdir LANGUAGES CXX)

if(NOT DFCOUPLE_SOURCE_DIR)
  get_filename_component(DFCOUPLE_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
endif()
add_subdirectory("${DFCOUPLE_SOURCE_DIR}" dfcouple_build)

# Under add_subdirectory dfcouple must not build (or register) its own tests,
# examples or benchmarks, nor impose -Werror.
foreach(var DFCOUPLE_BUILD_TESTS DFCOUPLE_BUILD_EXAMPLES DFCOUPLE_BUILD_BENCH DFCOUPLE_WERROR)
  if(${var})
    message(FATAL_ERROR "${var} is ON under add_subdirectory(); it must default to OFF there")
  endif()
endforeach()
foreach(tgt dfcouple_tests dfcouple_catch_main dfcouple_header_check)
  if(TARGET ${tgt})
    message(FATAL_ERROR "target ${tgt} exists under add_subdirectory(); dfcouple's tests must be OFF there")
  endif()
endforeach()
if(NOT TARGET dfcouple::dfcouple)
  message(FATAL_ERROR "add_subdirectory(dfcouple) did not define dfcouple::dfcouple")
endif()

add_executable(dfcouple_consumer_subdir "${CMAKE_CURRENT_SOURCE_DIR}/../consumer/main.cpp")
target_link_libraries(dfcouple_consumer_subdir PRIVATE dfcouple::dfcouple)
set_target_properties(dfcouple_consumer_subdir PROPERTIES RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_BINARY_DIR}/bin>")
