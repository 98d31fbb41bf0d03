cmake_minimum_required(VERSION 3.20)

# The version lives in one place: include/dfcouple/core/version.hpp.
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}/cmake")
include(dfcoupleVersion)
dfcouple_read_version("${CMAKE_CURRENT_LIST_DIR}/include/dfcouple/core/version.hpp" _dfcouple_version)

project(dfcouple
  VERSION ${_dfcouple_version}
  DESCRIPTION "Header-only C++20 library for coupled DEM-FDM simulation"
  LANGUAGES CXX)

# Master-project switch (as fmt does): our own tests, examples and benchmarks
# are on by default only when dfcouple is the top-level project, never under
# add_subdirectory().
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DFCOUPLE_MASTER_PROJECT ON)
else()
  set(DFCOUPLE_MASTER_PROJECT OFF)
endif()

option(DFCOUPLE_OPENMP "Use OpenMP (when found) in dfcouple's parallel loops" ON)
option(DFCOUPLE_BUILD_TESTS "Build dfcouple's tests" ${DFCOUPLE_MASTER_PROJECT})
option(DFCOUPLE_BUILD_EXAMPLES "Build dfcouple's examples" ${DFCOUPLE_MASTER_PROJECT})
option(DFCOUPLE_BUILD_BENCH "Build dfcouple's benchmarks" ${DFCOUPLE_MASTER_PROJECT})
option(DFCOUPLE_WERROR "Treat warnings as errors in dfcouple's own tests/examples/benchmarks"
       ${DFCOUPLE_MASTER_PROJECT})
option(DFCOUPLE_SANITIZE "Build dfcouple's own targets with ASan + UBSan" OFF)
option(DFCOUPLE_INSTALL "Generate dfcouple's install rules" ON)

if(DFCOUPLE_MASTER_PROJECT)
  get_property(_dfcouple_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT _dfcouple_multi_config AND NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Dependencies. Imported targets put their include dirs on the -isystem path,
# so Eigen/fmt headers do not trip our warning flags.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(fmt 9 CONFIG REQUIRED)

set(DFCOUPLE_USE_OPENMP OFF)
if(DFCOUPLE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    set(DFCOUPLE_USE_OPENMP ON)
  else()
    message(STATUS "dfcouple: OpenMP not found; building without it")
  endif()
endif()

# ---------------------------------------------------------------- the library
add_library(dfcouple INTERFACE)
add_library(dfcouple::dfcouple ALIAS dfcouple)
target_compile_features(dfcouple INTERFACE cxx_std_20)
target_include_directories(dfcouple INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dfcouple INTERFACE Eigen3::Eigen fmt::fmt)
if(DFCOUPLE_USE_OPENMP)
  target_link_libraries(dfcouple INTERFACE OpenMP::OpenMP_CXX)
endif()

# ---------------------------------------------------------------- install
set(DFCOUPLE_INSTALL_CMAKEDIR "lib/cmake/dfcouple" CACHE STRING
    "Where dfcoupleConfig.cmake is installed (relative to the prefix)")
mark_as_advanced(DFCOUPLE_INSTALL_CMAKEDIR)

if(DFCOUPLE_INSTALL)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS dfcouple EXPORT dfcoupleTargets)
  install(EXPORT dfcoupleTargets
    NAMESPACE dfcouple::
    DESTINATION ${DFCOUPLE_INSTALL_CMAKEDIR})

  configure_package_config_file(
    ${PROJECT_SOURCE_DIR}/cmake/dfcoupleConfig.cmake.in
    ${PROJECT_BINARY_DIR}/dfcoupleConfig.cmake
    INSTALL_DESTINATION ${DFCOUPLE_INSTALL_CMAKEDIR})
  # Header-only: the same package fits a 32- or 64-bit consumer.
  write_basic_package_version_file(
    ${PROJECT_BINARY_DIR}/dfcoupleConfigVersion.cmake
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
    ${PROJECT_BINARY_DIR}/dfcoupleConfig.cmake
    ${PROJECT_BINARY_DIR}/dfcoupleConfigVersion.cmake
    DESTINATION ${DFCOUPLE_INSTALL_CMAKEDIR})
endif()

# ---------------------------------------------------------------- our own targets
if(DFCOUPLE_BUILD_TESTS OR DFCOUPLE_BUILD_EXAMPLES OR DFCOUPLE_BUILD_BENCH)
  include(dfcoupleProjectOptions)  # dfcouple_project_options(<target>)
endif()

if(DFCOUPLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DFCOUPLE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DFCOUPLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(DFCOUPLE_MASTER_PROJECT)
  message(STATUS "dfcouple ${PROJECT_VERSION}: OpenMP=${DFCOUPLE_USE_OPENMP} tests=${DFCOUPLE_BUILD_TESTS} "
                 "examples=${DFCOUPLE_BUILD_EXAMPLES} bench=${DFCOUPLE_BUILD_BENCH} "
                 "werror=${DFCOUPLE_WERROR} sanitize=${DFCOUPLE_SANITIZE}")
endif()
