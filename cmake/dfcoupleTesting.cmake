# Test-registration helpers for dfcouple's own test suite (included by
# tests/CMakeLists.txt; available to tests/couple.cmake, tests/io.cmake, ...).
#
# dfcouple_add_catch(NAME <ctest name> FILTER "<catch test spec>" LABELS <label>...
#                    [ENV <VAR=value>...]
#                    [FIXTURES_SETUP <fixture>...] [FIXTURES_REQUIRED <fixture>...]
#                    [FIXTURES_CLEANUP <fixture>...] [RESOURCE_LOCK <lock>...]
#                    [TIMEOUT <seconds>] [ARGS <extra catch arguments>...])
#
#   One ctest entry that runs `dfcouple_tests <filter> -w NoTests [ARGS...]`.
#   `-w NoTests` makes a filter that matches no test case FAIL. The test runs
#   with OMP_NUM_THREADS=1 and DFCOUPLE_TEST_OUT=<build>/tests/out (a folder
#   made at configure time, for files a test writes); ENV entries come after
#   these, so they can override them.
#
#     dfcouple_add_catch(NAME couple.mapping FILTER "[mapping]" LABELS unit couple)
#
#   Every entry's name and filter are also recorded for the registration check.
#
# dfcouple_add_registration_check()
#
#   The ctest entry static.registration (label `static`): runs
#   tests/check_registration.py, which lists every test case of dfcouple_tests
#   and fails naming each one that no dfcouple_add_catch() filter selects. Call
#   it after the last dfcouple_add_catch(). (A check rather than Catch2 2.13's
#   catch_discover_tests: that makes one entry per test case and cannot turn tags
#   into labels, so the labels CI's stages filter on, the fixtures and the
#   environments would again be hand-written per filter.)
#
# dfcouple_add_compile_test(NAME <ctest name> SOURCE <file.cpp> [WILL_FAIL]
#                           [REGEX "<pattern>"] [LABELS <extra label>...])
#
#   Compile-only test (label `static`). SOURCE is relative to the calling
#   directory (tests/). The file is compiled exactly like a consumer would
#   compile it: an EXCLUDE_FROM_ALL object library linked to dfcouple::dfcouple
#   with the project's warning flags. Without WILL_FAIL the test passes when it
#   compiles. With WILL_FAIL it passes only when compilation FAILS and the
#   compiler's output matches REGEX (required then: a failure for any other
#   reason, e.g. a typo, must not count).
#
#     dfcouple_add_compile_test(NAME static.contact_concept_rejects
#       SOURCE static/contact_concept_rejects.cpp WILL_FAIL
#       REGEX "ContactModel|constraints not satisfied")
include_guard(GLOBAL)

set(DFCOUPLE_TEST_OUT_DIR "${PROJECT_BINARY_DIR}/tests/out" CACHE INTERNAL "")
set(DFCOUPLE_EXPECT_FAIL_DRIVER "${CMAKE_CURRENT_LIST_DIR}/dfcoupleExpectCompileFail.cmake" CACHE INTERNAL "")
set(DFCOUPLE_CLEAN_RUN_DRIVER "${CMAKE_CURRENT_LIST_DIR}/dfcoupleCleanRun.cmake" CACHE INTERNAL "")
file(MAKE_DIRECTORY "${DFCOUPLE_TEST_OUT_DIR}")

# Tests that run `cmake --build` on this build tree must not run two at a
# time (two make processes in one tree race on the same files).
set(DFCOUPLE_BUILD_TREE_LOCK dfcouple_build_tree)

# Write <content> to <path> only when it differs, so that regenerating does
# not touch timestamps (and no configure-style substitution is applied).
function(_dfcouple_write_if_changed path content)
  if(EXISTS "${path}")
    file(READ "${path}" _old)
    if(_old STREQUAL content)
      return()
    endif()
  endif()
  file(WRITE "${path}" "${content}")
endfunction()

function(_dfcouple_target_name out name)
  string(MAKE_C_IDENTIFIER "dfcouple_ct_${name}" _id)
  set(${out} "${_id}" PARENT_SCOPE)
endfunction()

function(dfcouple_add_catch)
  cmake_parse_arguments(PARSE_ARGV 0 ARG ""
    "NAME;FILTER;TIMEOUT"
    "LABELS;ENV;FIXTURES_SETUP;FIXTURES_REQUIRED;FIXTURES_CLEANUP;RESOURCE_LOCK;ARGS")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "dfcouple_add_catch(${ARG_NAME}): unknown arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  foreach(required NAME FILTER LABELS)
    if(NOT DEFINED ARG_${required} OR "${ARG_${required}}" STREQUAL "")
      message(FATAL_ERROR "dfcouple_add_catch(${ARG_NAME}): ${required} is required")
    endif()
  endforeach()
  if(NOT TARGET dfcouple_tests)
    message(FATAL_ERROR "dfcouple_add_catch(${ARG_NAME}): target dfcouple_tests does not exist yet")
  endif()

  add_test(NAME "${ARG_NAME}" COMMAND dfcouple_tests "${ARG_FILTER}" -w NoTests ${ARG_ARGS})
  if(ARG_NAME MATCHES "[\t\n]" OR ARG_FILTER MATCHES "[\t\n]")
    message(FATAL_ERROR "dfcouple_add_catch(${ARG_NAME}): NAME and FILTER may not hold a tab or a newline")
  endif()
  set_property(GLOBAL APPEND_STRING PROPERTY DFCOUPLE_CATCH_ENTRIES "${ARG_NAME}\t${ARG_FILTER}\n")
  set(_env "OMP_NUM_THREADS=1" "DFCOUPLE_TEST_OUT=${DFCOUPLE_TEST_OUT_DIR}" ${ARG_ENV})
  set_tests_properties("${ARG_NAME}" PROPERTIES
    LABELS "${ARG_LABELS}"
    ENVIRONMENT "${_env}")
  foreach(prop FIXTURES_SETUP FIXTURES_REQUIRED FIXTURES_CLEANUP RESOURCE_LOCK TIMEOUT)
    if(DEFINED ARG_${prop} AND NOT "${ARG_${prop}}" STREQUAL "")
      set_tests_properties("${ARG_NAME}" PROPERTIES ${prop} "${ARG_${prop}}")
    endif()
  endforeach()
endfunction()

function(dfcouple_add_registration_check)
  if(NOT TARGET dfcouple_tests)
    message(FATAL_ERROR "dfcouple_add_registration_check(): target dfcouple_tests does not exist yet")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  get_property(_entries GLOBAL PROPERTY DFCOUPLE_CATCH_ENTRIES)
  set(_file "${CMAKE_CURRENT_BINARY_DIR}/catch_entries.tsv")
  _dfcouple_write_if_changed("${_file}" "${_entries}")
  add_test(NAME static.registration
    COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tests/check_registration.py"
            $<TARGET_FILE:dfcouple_tests> "${_file}")
  set_tests_properties(static.registration PROPERTIES LABELS static)
endfunction()

function(dfcouple_add_compile_test)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "WILL_FAIL" "NAME;SOURCE;REGEX" "LABELS")
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "dfcouple_add_compile_test(${ARG_NAME}): unknown arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  foreach(required NAME SOURCE)
    if(NOT DEFINED ARG_${required} OR "${ARG_${required}}" STREQUAL "")
      message(FATAL_ERROR "dfcouple_add_compile_test(${ARG_NAME}): ${required} is required")
    endif()
  endforeach()
  if(ARG_WILL_FAIL AND "${ARG_REGEX}" STREQUAL "")
    message(FATAL_ERROR "dfcouple_add_compile_test(${ARG_NAME}): WILL_FAIL needs a REGEX that the "
                        "expected compiler error matches (so that an unrelated error does not pass)")
  endif()
  if(NOT ARG_WILL_FAIL AND NOT "${ARG_REGEX}" STREQUAL "")
    message(FATAL_ERROR "dfcouple_add_compile_test(${ARG_NAME}): REGEX is only meaningful with WILL_FAIL")
  endif()

  get_filename_component(_src "${ARG_SOURCE}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${_src}")
    message(FATAL_ERROR "dfcouple_add_compile_test(${ARG_NAME}): no such file ${_src}")
  endif()

  _dfcouple_target_name(_tgt "${ARG_NAME}")
  add_library(${_tgt} OBJECT EXCLUDE_FROM_ALL "${_src}")
  target_link_libraries(${_tgt} PRIVATE dfcouple::dfcouple)
  dfcouple_project_options(${_tgt})

  if(NOT ARG_WILL_FAIL)
    add_test(NAME "${ARG_NAME}"
      COMMAND "${CMAKE_COMMAND}" --build "${PROJECT_BINARY_DIR}" --target ${_tgt} --config $<CONFIG>)
  else()
    # The pattern goes through a generated file, not the command line, so
    # that any character (';', quotes, brackets) survives.
    set(_script "${PROJECT_BINARY_DIR}/dfcouple_compile_tests/${_tgt}.cmake")
    set(_bracket "==========")
    _dfcouple_write_if_changed("${_script}"
"# Generated by dfcouple_add_compile_test(${ARG_NAME}).
set(BUILD_DIR [${_bracket}[${PROJECT_BINARY_DIR}]${_bracket}])
set(TARGET ${_tgt})
set(SOURCE [${_bracket}[${_src}]${_bracket}])
set(REGEX [${_bracket}[${ARG_REGEX}]${_bracket}])
include([${_bracket}[${DFCOUPLE_EXPECT_FAIL_DRIVER}]${_bracket}])
")
    add_test(NAME "${ARG_NAME}"
      COMMAND "${CMAKE_COMMAND}" -DCONFIG=$<CONFIG> -P "${_script}")
  endif()
  set_tests_properties("${ARG_NAME}" PROPERTIES
    LABELS "static;${ARG_LABELS}"
    RESOURCE_LOCK ${DFCOUPLE_BUILD_TREE_LOCK})
endfunction()

# dfcouple_add_header_check()
#
# Every public header (include/dfcouple/**/*.hpp outside a detail/ folder)
# must compile on its own and survive being included twice: one generated .cpp
# per header, all in the EXCLUDE_FROM_ALL object library dfcouple_header_check,
# built by the ctest entry static.headers.
function(dfcouple_add_header_check)
  set(_inc "${PROJECT_SOURCE_DIR}/include")
  file(GLOB_RECURSE _headers CONFIGURE_DEPENDS RELATIVE "${_inc}" "${_inc}/dfcouple/*.hpp")
  list(FILTER _headers EXCLUDE REGEX "(^|/)detail/")
  list(SORT _headers)
  set(_gen_dir "${CMAKE_CURRENT_BINARY_DIR}/header_check")
  set(_sources "")
  foreach(h IN LISTS _headers)
    string(MAKE_C_IDENTIFIER "${h}" _id)
    set(_cpp "${_gen_dir}/${_id}.cpp")
    _dfcouple_write_if_changed("${_cpp}"
"// Generated by dfcouple_add_header_check(): <${h}> must be self-contained
// and guarded against double inclusion.
#include <${h}>
#include <${h}>

int dfcouple_header_check_${_id}() { return 0; }
")
    list(APPEND _sources "${_cpp}")
  endforeach()
  if(NOT _sources)
    message(STATUS "dfcouple: no public headers to check")
    return()
  endif()
  add_library(dfcouple_header_check OBJECT EXCLUDE_FROM_ALL ${_sources})
  target_link_libraries(dfcouple_header_check PRIVATE dfcouple::dfcouple)
  dfcouple_project_options(dfcouple_header_check)
  list(LENGTH _sources _n)
  message(STATUS "dfcouple: header check covers ${_n} public headers")

  add_test(NAME static.headers
    COMMAND "${CMAKE_COMMAND}" --build "${PROJECT_BINARY_DIR}" --target dfcouple_header_check
            --config $<CONFIG> --parallel 2)
  set_tests_properties(static.headers PROPERTIES
    LABELS static
    PROCESSORS 2
    RESOURCE_LOCK ${DFCOUPLE_BUILD_TREE_LOCK})
endfunction()
