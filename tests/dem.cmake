# The reference DEM's tests (label dem); include()d by tests/CMakeLists.txt.
dfcouple_add_catch(NAME dem.impact FILTER "[dem][impact]" LABELS dem)
dfcouple_add_catch(NAME dem.incline FILTER "[dem][incline]" LABELS dem)
dfcouple_add_catch(NAME dem.clump FILTER "[dem][clump]~[incline]" LABELS dem)
dfcouple_add_catch(NAME dem.walls FILTER "[dem][walls]" LABELS dem)
dfcouple_add_catch(NAME dem.energy FILTER "[dem][energy]~[slow]" LABELS dem)
dfcouple_add_catch(NAME dem.energy_1e5_steps FILTER "[dem][energy][slow]" LABELS dem slow)
dfcouple_add_catch(NAME dem.momentum FILTER "[dem][momentum]" LABELS dem)
dfcouple_add_catch(NAME dem.stability FILTER "[dem][stability]" LABELS dem)
dfcouple_add_catch(NAME dem.coupled FILTER "[dem][coupled]" LABELS dem)
dfcouple_add_catch(NAME dem.stiffness FILTER "[dem][stiffness]" LABELS dem)
dfcouple_add_catch(NAME dem.policy FILTER "[dem][policy]" LABELS dem)
dfcouple_add_catch(NAME dem.laws FILTER "[laws]" LABELS dem)
# tests/test_dem_verify.cpp: the hexagonal lattice (moduli; energy of a dense assembly).
dfcouple_add_catch(NAME dem.hexagonal_moduli FILTER "[dem][hexagonal]~[slow]" LABELS dem)
dfcouple_add_catch(NAME dem.hexagonal_moduli_range FILTER "[dem][hexagonal][slow]" LABELS dem slow)
dfcouple_add_catch(NAME dem.dense_energy FILTER "[dem][dense]~[slow]" LABELS dem)
dfcouple_add_catch(NAME dem.dense_energy_1e5_steps FILTER "[dem][dense][slow]" LABELS dem slow)
# tests/test_dem_grouping.cpp: touching discs grouped into clumps (dem/grouping.hpp).
dfcouple_add_catch(NAME dem.grouping FILTER "[dem][grouping]~[bonded]" LABELS dem)
# ... and bonded groups (add_bonded_groups): a triangle's statics, tensile break, loss of bonds.
dfcouple_add_catch(NAME dem.grouping_bonded FILTER "[dem][grouping][bonded]" LABELS dem)
# tests/test_reliability_dem.cpp: provoked faults stop cleanly (docs/reliability.md).
dfcouple_add_catch(NAME dem.reliability FILTER "[dem][reliability]" LABELS dem)
# tests/test_stability.cpp: a pile of clumps, its critical step against the measured threshold, refusal and stop.
dfcouple_add_catch(NAME dem.pile_stability FILTER "[dem][pile_stability]" LABELS dem)
