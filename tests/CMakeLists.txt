# dfcouple's test suite: every tests/test_*.cpp compiles into the one executable
# dfcouple_tests; ctest entries run parts of it, chosen by Catch tags.
#
# Registering a test. A new TEST_CASE takes the tags of its area ("[dem][walls]",
# "[fdm][footing][grid]", ... and "[slow]" when it runs for minutes) and so runs
# under the ctest entry whose filter selects those tags: the entries are
# dfcouple_add_catch() lines in tests/<area>.cmake (included below), each a name,
# a Catch test spec and ctest labels (dem, fdm, couple, io, package; slow, which
# CI's clang and sanitizer stages leave out). A case with new tags needs a line
# there. The ctest entry static.registration (tests/check_registration.py) lists
# every test case with `dfcouple_tests --list-test-names-only` and fails naming
# each one that no entry's filter selects, so an unregistered case cannot pass
# unnoticed; an entry whose filter selects nothing fails too (-w NoTests).
#
# Helpers (cmake/dfcoupleTesting.cmake):
#   dfcouple_add_catch(NAME <n> FILTER "<catch spec>" LABELS <l>... [ENV ...] [FIXTURES_* ...])
#   dfcouple_add_compile_test(NAME <n> SOURCE static/<f>.cpp [WILL_FAIL REGEX "<pattern>"])
# Helpers the test files share (measurements, scenes, the output folder) are in
# tests/fixtures.hpp.
find_package(Catch2 2.13 REQUIRED)
include(dfcoupleTesting)
include(dfcouplePackageTests)

# Catch2's main, compiled once.
add_library(dfcouple_catch_main STATIC main.cpp)
target_link_libraries(dfcouple_catch_main PUBLIC Catch2::Catch2)
target_compile_features(dfcouple_catch_main PUBLIC cxx_std_20)
dfcouple_project_options(dfcouple_catch_main)

# One test executable from all tests/test_*.cpp (few, large translation units).
file(GLOB DFCOUPLE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
list(SORT DFCOUPLE_TEST_SOURCES)
add_executable(dfcouple_tests ${DFCOUPLE_TEST_SOURCES})
target_link_libraries(dfcouple_tests PRIVATE dfcouple::dfcouple dfcouple_catch_main)
dfcouple_project_options(dfcouple_tests)
# Only test_package.cpp needs the configured version (so a version bump does
# not rebuild every test).
set_property(SOURCE test_package.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  DFCOUPLE_CMAKE_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  DFCOUPLE_CMAKE_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  DFCOUPLE_CMAKE_VERSION_PATCH=${PROJECT_VERSION_PATCH}
  DFCOUPLE_CMAKE_VERSION="${PROJECT_VERSION}")

# ---- dem.paths_native: the pair passes' tests (tests/test_dem_paths.cpp) built once more
# for this machine's processor. The DEM's disc pass has forms for AVX-512 (dem/lane_block.hpp,
# the square roots in force_pass.hpp) that only a build with such a target compiles, as the
# benches' -march=native one does; the portable build above compiles the scalar forms.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native DFCOUPLE_HAS_MARCH_NATIVE)
if(DFCOUPLE_HAS_MARCH_NATIVE)
  add_executable(dfcouple_tests_native test_dem_paths.cpp)
  target_link_libraries(dfcouple_tests_native PRIVATE dfcouple::dfcouple dfcouple_catch_main)
  dfcouple_project_options(dfcouple_tests_native)
  target_compile_options(dfcouple_tests_native PRIVATE -march=native)
  add_test(NAME dem.paths_native COMMAND dfcouple_tests_native "[dem][paths]" -w NoTests)
  set_tests_properties(dem.paths_native PROPERTIES LABELS dem ENVIRONMENT "OMP_NUM_THREADS=1")
endif()

# ---- package: version round trip, find_package and add_subdirectory consumers
dfcouple_add_catch(NAME package.version FILTER "[package]" LABELS package)
dfcouple_add_package_tests()

# ---- static: every public header stands alone; compile-time checks
dfcouple_add_header_check()
dfcouple_add_compile_test(NAME static.version_ok SOURCE static/version_ok.cpp)
dfcouple_add_compile_test(NAME static.version_fail SOURCE static/version_fail.cpp
  WILL_FAIL REGEX "dfcouple_expected_failure")

# ---- the areas' registrations
include(${CMAKE_CURRENT_SOURCE_DIR}/couple.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/io.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/dem.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fdm.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/dem_domain.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/dem_packing.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fdm_footing.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fdm_runtime.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/scene.cmake OPTIONAL)
# Mass scaling along a plastic load path (tests/test_fdm_ramp.cpp, tag [fdm][ramp]).
dfcouple_add_catch(NAME fdm.ramp FILTER "[fdm][ramp]" LABELS fdm)

# ---- every test case runs under some entry above (call after the last dfcouple_add_catch)
dfcouple_add_registration_check()
