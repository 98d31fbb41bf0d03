# cmake [-DCLEAN=<dir>] [-DWORKING_DIRECTORY=<dir>] -P dfcoupleCleanRun.cmake -- <command> [args...]
#
# Removes CLEAN (if given) and then runs the command, failing if it fails.
# Used by the package tests so that every install and consumer configure
# starts from an empty folder.
set(_cmd "")
set(_seen_sep OFF)
math(EXPR _last "${CMAKE_ARGC} - 1")
foreach(i RANGE 1 ${_last})
  if(_seen_sep)
    list(APPEND _cmd "${CMAKE_ARGV${i}}")
  elseif(CMAKE_ARGV${i} STREQUAL "--")
    set(_seen_sep ON)
  endif()
endforeach()
if(NOT _cmd)
  message(FATAL_ERROR "dfcoupleCleanRun: no command after --")
endif()

if(DEFINED CLEAN AND NOT CLEAN STREQUAL "")
  file(REMOVE_RECURSE "${CLEAN}")
endif()
set(_wd_args "")
if(DEFINED WORKING_DIRECTORY AND NOT WORKING_DIRECTORY STREQUAL "")
  file(MAKE_DIRECTORY "${WORKING_DIRECTORY}")
  set(_wd_args WORKING_DIRECTORY "${WORKING_DIRECTORY}")
endif()

list(JOIN _cmd " " _shown)
message(STATUS "running: ${_shown}")
execute_process(COMMAND ${_cmd} ${_wd_args} RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "command failed (${_rc}): ${_shown}")
endif()
