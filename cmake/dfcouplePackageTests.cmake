# dfcouple_add_package_tests()
#
# ctest entries (label `package`) that use dfcouple the two ways a research
# code does, each chained by fixtures so that they run in order:
#
#   find_package:   package.install -> package.consumer.configure
#                   -> package.consumer.build -> package.consumer.run
#     installs this build tree into <build>/consumer_prefix (emptied first) and
#     builds tests/consumer against it with CMAKE_PREFIX_PATH = that prefix only.
#
#   add_subdirectory: package.subdir.configure -> package.subdir.build -> package.subdir.run
#     tests/consumer_subdir pulls this source tree in with add_subdirectory()
#     and fails to configure if dfcouple's own tests are switched on there.
#
# The consumers use this build's generator, C++ compiler and build type, and
# always start from an empty build folder.
include_guard(GLOBAL)

function(_dfcouple_chain name fixture_required fixture_setup)
  set_tests_properties(${name} PROPERTIES LABELS package)
  if(fixture_required)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${fixture_required})
  endif()
  if(fixture_setup)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${fixture_setup})
  endif()
endfunction()

function(dfcouple_add_package_tests)
  set(_prefix "${PROJECT_BINARY_DIR}/consumer_prefix")
  set(_consumer_bin "${PROJECT_BINARY_DIR}/consumer_build")
  set(_subdir_bin "${PROJECT_BINARY_DIR}/consumer_subdir_build")
  set(_build_type "${CMAKE_BUILD_TYPE}")
  if(_build_type STREQUAL "")
    set(_build_type Release)
  endif()
  set(_common_args
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_BUILD_TYPE=${_build_type}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
  if(CMAKE_MAKE_PROGRAM)
    list(APPEND _common_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
  endif()

  # ---- find_package() consumer
  add_test(NAME package.install
    COMMAND "${CMAKE_COMMAND}" "-DCLEAN=${_prefix}" -P "${DFCOUPLE_CLEAN_RUN_DRIVER}" --
            "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${_prefix}" --config $<CONFIG>)
  _dfcouple_chain(package.install "" dfcouple_installed)

  add_test(NAME package.consumer.configure
    COMMAND "${CMAKE_COMMAND}" "-DCLEAN=${_consumer_bin}" -P "${DFCOUPLE_CLEAN_RUN_DRIVER}" --
            "${CMAKE_COMMAND}" -S "${PROJECT_SOURCE_DIR}/tests/consumer" -B "${_consumer_bin}"
            ${_common_args} "-DCMAKE_PREFIX_PATH=${_prefix}")
  _dfcouple_chain(package.consumer.configure dfcouple_installed dfcouple_consumer_configured)

  add_test(NAME package.consumer.build
    COMMAND "${CMAKE_COMMAND}" --build "${_consumer_bin}" --config $<CONFIG>)
  _dfcouple_chain(package.consumer.build dfcouple_consumer_configured dfcouple_consumer_built)

  add_test(NAME package.consumer.run COMMAND "${_consumer_bin}/bin/dfcouple_consumer")
  _dfcouple_chain(package.consumer.run dfcouple_consumer_built "")

  # ---- add_subdirectory() consumer
  add_test(NAME package.subdir.configure
    COMMAND "${CMAKE_COMMAND}" "-DCLEAN=${_subdir_bin}" -P "${DFCOUPLE_CLEAN_RUN_DRIVER}" --
            "${CMAKE_COMMAND}" -S "${PROJECT_SOURCE_DIR}/tests/consumer_subdir" -B "${_subdir_bin}"
            ${_common_args} "-DDFCOUPLE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  _dfcouple_chain(package.subdir.configure "" dfcouple_subdir_configured)

  add_test(NAME package.subdir.build
    COMMAND "${CMAKE_COMMAND}" --build "${_subdir_bin}" --config $<CONFIG>)
  _dfcouple_chain(package.subdir.build dfcouple_subdir_configured dfcouple_subdir_built)

  add_test(NAME package.subdir.run COMMAND "${_subdir_bin}/bin/dfcouple_consumer_subdir")
  _dfcouple_chain(package.subdir.run dfcouple_subdir_built "")
endfunction()
