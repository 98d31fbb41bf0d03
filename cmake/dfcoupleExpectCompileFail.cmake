# cmake -DCONFIG=<cfg> -P <generated script> -- driver of a WILL_FAIL
# dfcouple_add_compile_test. The generated script sets BUILD_DIR, TARGET,
# SOURCE and REGEX, then includes this file.
#
# Passes only when building TARGET fails AND the build output (the compiler's
# diagnostics) matches REGEX.
foreach(var BUILD_DIR TARGET SOURCE REGEX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "dfcoupleExpectCompileFail: ${var} is not set")
  endif()
endforeach()

set(_config_args "")
if(DEFINED CONFIG AND NOT CONFIG STREQUAL "")
  set(_config_args --config "${CONFIG}")
endif()

execute_process(
  COMMAND "${CMAKE_COMMAND}" --build "${BUILD_DIR}" --target "${TARGET}" ${_config_args}
  RESULT_VARIABLE _rc
  OUTPUT_VARIABLE _out
  ERROR_VARIABLE _out)

if(_rc EQUAL 0)
  message("${_out}")
  message(FATAL_ERROR "expected a compile error, but ${SOURCE} compiled")
endif()
if(NOT _out MATCHES "${REGEX}")
  message("${_out}")
  message(FATAL_ERROR "${SOURCE} failed to compile as expected, but the output does not match "
                      "the expected pattern \"${REGEX}\" (see above): it failed for another reason")
endif()
message(STATUS "${SOURCE} failed to compile, as expected (matched \"${REGEX}\")")
