# dem::Domain's capabilities beyond the contact laws (tests/test_dem_domain.cpp):
# contact visitor, bonds, servo, energy balance, diagnostics, VTK output, save/restore,
# 1 vs 2 OpenMP threads, renumbering in bin order, the cell grid against brute force;
# and (tests/test_dem_paths.cpp) the pair passes against each other: the disc pass
# against the pebble pass, the vectorized disc pass against the scalar one.
# include()d by tests/CMakeLists.txt; label dem.
dfcouple_add_catch(NAME dem.visitor FILTER "[dem][visitor]" LABELS dem)
dfcouple_add_catch(NAME dem.bonds FILTER "[dem][bonds]" LABELS dem)
dfcouple_add_catch(NAME dem.servo FILTER "[dem][servo]" LABELS dem)
dfcouple_add_catch(NAME dem.balance FILTER "[dem][balance]" LABELS dem)
dfcouple_add_catch(NAME dem.diagnostics FILTER "[dem][diagnostics]" LABELS dem)
dfcouple_add_catch(NAME dem.state FILTER "[dem][state]" LABELS dem)
dfcouple_add_catch(NAME dem.threads FILTER "[dem][threads]" LABELS dem)
dfcouple_add_catch(NAME dem.sort FILTER "[dem][sort]" LABELS dem)
dfcouple_add_catch(NAME dem.paths FILTER "[dem][paths]" LABELS dem)
dfcouple_add_catch(NAME dem.neighbours FILTER "[dem][neighbours]" LABELS dem)
dfcouple_add_catch(NAME dem.vtk_write FILTER "[dem][output]" LABELS dem FIXTURES_SETUP dem_vtkfiles)

# VTK's own reader checks the files the [dem][output] case wrote ($DFCOUPLE_TEST_OUT/dem_vtk);
# DFCOUPLE_VTK_PYTHON is checked in tests/io.cmake.
if(NOT DEFINED DFCOUPLE_VTK_PYTHON)
  set(DFCOUPLE_VTK_PYTHON "/usr/bin/python3")
endif()
if(DEFINED DFCOUPLE_TEST_OUT_DIR)
  set(_dfcouple_dem_vtk_dir "${DFCOUPLE_TEST_OUT_DIR}/dem_vtk")
else()
  set(_dfcouple_dem_vtk_dir "${CMAKE_CURRENT_BINARY_DIR}/out/dem_vtk")
endif()
add_test(NAME dem.vtk_read
         COMMAND "${DFCOUPLE_VTK_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_dem_vtk.py" "${_dfcouple_dem_vtk_dir}")
set_tests_properties(dem.vtk_read PROPERTIES FIXTURES_REQUIRED dem_vtkfiles LABELS dem)
