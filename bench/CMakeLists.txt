# Every bench/<stem>.cpp becomes the executable bench_<stem>. Benchmarks are
# always compiled with the Release flags (-O3 -DNDEBUG), whatever the build
# type: timings from an unoptimized build mean nothing. (In a sanitizer
# build they still get the sanitizer flags; they compile, but don't time them.)
file(GLOB DFCOUPLE_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT DFCOUPLE_BENCH_SOURCES)

# DFCOUPLE_BENCH_NATIVE (default ON): -march=native on the benchmarks, the flags the
# yardstick kernels of ../shared/limits are built with in the same run, so that a
# ratio compares code, not instruction sets.
option(DFCOUPLE_BENCH_NATIVE "Build the benchmarks with -march=native" ON)
set(_dfcouple_bench_release_flags "")
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  separate_arguments(_dfcouple_bench_release_flags NATIVE_COMMAND "${CMAKE_CXX_FLAGS_RELEASE}")
endif()

foreach(src IN LISTS DFCOUPLE_BENCH_SOURCES)
  get_filename_component(stem "${src}" NAME_WE)
  add_executable(bench_${stem} "${src}")
  target_link_libraries(bench_${stem} PRIVATE dfcouple::dfcouple)
  dfcouple_project_options(bench_${stem})
  target_compile_options(bench_${stem} PRIVATE ${_dfcouple_bench_release_flags})
  if(DFCOUPLE_BENCH_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(bench_${stem} PRIVATE -march=native)
  endif()
endforeach()
