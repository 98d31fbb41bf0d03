# Flags for dfcouple's OWN targets (tests, examples, benchmarks, compile
# checks) -- never for the dfcouple INTERFACE target, so that a consumer's
# flags stay its own.
#
#   dfcouple_project_options(<target>)
#
# Warnings -Wall -Wextra -Wpedantic always; -Werror with DFCOUPLE_WERROR;
# ASan + UBSan (compile and link) with DFCOUPLE_SANITIZE.
include_guard(GLOBAL)

set(DFCOUPLE_WARNING_FLAGS "")
set(DFCOUPLE_SANITIZE_FLAGS "")
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(DFCOUPLE_WARNING_FLAGS -Wall -Wextra -Wpedantic)
  if(DFCOUPLE_WERROR)
    list(APPEND DFCOUPLE_WARNING_FLAGS -Werror)
  endif()
  if(DFCOUPLE_SANITIZE)
    set(DFCOUPLE_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC's manual: sanitizers raise the rate of false -Wmaybe-uninitialized
      # warnings (GCC 12 flags std::regex inside Catch2's main); the warning is
      # still checked by the non-sanitized builds.
      list(APPEND DFCOUPLE_WARNING_FLAGS -Wno-maybe-uninitialized)
    endif()
  endif()
elseif(MSVC)
  set(DFCOUPLE_WARNING_FLAGS /W4 /permissive-)
  if(DFCOUPLE_WERROR)
    list(APPEND DFCOUPLE_WARNING_FLAGS /WX)
  endif()
  if(DFCOUPLE_SANITIZE)
    set(DFCOUPLE_SANITIZE_FLAGS /fsanitize=address)
  endif()
endif()

function(dfcouple_project_options target)
  target_compile_options(${target} PRIVATE ${DFCOUPLE_WARNING_FLAGS} ${DFCOUPLE_SANITIZE_FLAGS})
  if(DFCOUPLE_SANITIZE_FLAGS AND NOT MSVC)
    target_link_options(${target} PRIVATE ${DFCOUPLE_SANITIZE_FLAGS})
  endif()
endfunction()
