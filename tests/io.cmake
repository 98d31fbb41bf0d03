# Tests of the CSV and VTK writers and of the state files; include()d at the end of
# tests/CMakeLists.txt, after dfcouple_add_catch() (cmake/dfcoupleTesting.cmake), which runs
# dfcouple_tests with DFCOUPLE_TEST_OUT=${DFCOUPLE_TEST_OUT_DIR} (tests/out).
#
#   io.writers    the writers and their errors (Catch "[io]~[vtkfiles]")
#   io.vtk_write  writes the fixed file set into out/vtk (fixture "vtkfiles")
#   io.vtk_read   reads it back with VTK's own readers (tests/check_vtk.py)
#   io.state_fuzz mutated state files: refused or restored consistent (1 000; io.state_fuzz_10k: 10 000, slow)

# The read-back needs Debian's python3-vtk9, which the project requires: say so
# at configure time rather than letting io.vtk_read fail later.
set(DFCOUPLE_VTK_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with VTK's bindings (python3-vtk9), for tests/check_vtk.py")
execute_process(
  COMMAND "${DFCOUPLE_VTK_PYTHON}" -c "import vtkmodules.vtkIOXML"
  RESULT_VARIABLE _dfcouple_vtk_rc
  OUTPUT_QUIET ERROR_VARIABLE _dfcouple_vtk_err)
if(NOT _dfcouple_vtk_rc EQUAL 0)
  string(STRIP "${_dfcouple_vtk_err}" _dfcouple_vtk_err)
  string(REGEX REPLACE ".*\n" "" _dfcouple_vtk_err "${_dfcouple_vtk_err}")  # the last line says why
  message(FATAL_ERROR
    "dfcouple tests need VTK's Python bindings to check the VTK writers, but "
    "'${DFCOUPLE_VTK_PYTHON} -c \"import vtkmodules.vtkIOXML\"' failed (${_dfcouple_vtk_err}). "
    "Install them (Debian/Ubuntu: apt-get install python3-vtk9), or point "
    "-DDFCOUPLE_VTK_PYTHON=<python> at an interpreter that has them, or configure with "
    "-DDFCOUPLE_BUILD_TESTS=OFF.")
endif()

dfcouple_add_catch(NAME io.writers FILTER "[io]~[vtkfiles]~[reliability]" LABELS io)
# tests/test_reliability_io.cpp: failed reads and writes name the path and the reason (docs/reliability.md).
dfcouple_add_catch(NAME io.reliability FILTER "[io][reliability]" LABELS io)
dfcouple_add_catch(NAME io.vtk_write FILTER "[vtkfiles]" LABELS io FIXTURES_SETUP vtkfiles)

# The folder the [vtkfiles] case writes to: $DFCOUPLE_TEST_OUT/vtk.
if(DEFINED DFCOUPLE_TEST_OUT_DIR)
  set(_dfcouple_vtk_dir "${DFCOUPLE_TEST_OUT_DIR}/vtk")
else()
  set(_dfcouple_vtk_dir "${CMAKE_CURRENT_BINARY_DIR}/out/vtk")
endif()
add_test(NAME io.vtk_read
         COMMAND "${DFCOUPLE_VTK_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_vtk.py" "${_dfcouple_vtk_dir}")
set_tests_properties(io.vtk_read PROPERTIES FIXTURES_REQUIRED vtkfiles LABELS io)

# tests/test_state_fuzz.cpp: mutated state files are refused (io_error, state_error) or
# restored to a consistent state, never a crash; seeded, so the counts are reproducible.
dfcouple_add_catch(NAME io.state_fuzz FILTER "[state][fuzz]~[slow]" LABELS io)
dfcouple_add_catch(NAME io.state_fuzz_10k FILTER "[state][fuzz][slow]" LABELS io slow)
