# DEM packings and the peers' files (tests/test_dem_packing.cpp, label dem);
# include()d by tests/CMakeLists.txt.
dfcouple_add_catch(NAME dem.lammps_data FILTER "[dem][lammps][data]" LABELS dem)
dfcouple_add_catch(NAME dem.viscous_hooke FILTER "[dem][lammps][hooke]" LABELS dem)
dfcouple_add_catch(NAME dem.packing_expansion FILTER "[dem][packing][expansion]" LABELS dem)
dfcouple_add_catch(NAME dem.packing_deposition FILTER "[dem][packing][deposition]" LABELS dem)
dfcouple_add_catch(NAME dem.packing_errors FILTER "[dem][packing][errors]" LABELS dem)
