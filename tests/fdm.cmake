# The FDM reference domain's tests (label fdm); include()d by tests/CMakeLists.txt.
# The cases live in tests/test_fdm.cpp and tests/test_fdm_stability.cpp (tag [fdm][stability])
# and carry the tag [fdm]; long ones also [slow].
dfcouple_add_catch(NAME fdm.patch FILTER "[fdm][patch]" LABELS fdm)
dfcouple_add_catch(NAME fdm.layer FILTER "[fdm][static]" LABELS fdm)
dfcouple_add_catch(NAME fdm.lame FILTER "[fdm][lame]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm.wave FILTER "[fdm][wave]" LABELS fdm)
dfcouple_add_catch(NAME fdm.stability FILTER "[fdm][stability]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm.input FILTER "[fdm][input]" LABELS fdm)
dfcouple_add_catch(NAME fdm.stability_long FILTER "[fdm][stability][slow]" LABELS fdm slow)
dfcouple_add_catch(NAME fdm.loads FILTER "[fdm][loads]" LABELS fdm)
dfcouple_add_catch(NAME fdm.output FILTER "[fdm][output]~[runtime]" LABELS fdm)
dfcouple_add_catch(NAME fdm.locking FILTER "[fdm][locking]" LABELS fdm)
dfcouple_add_catch(NAME fdm.circular FILTER "[fdm][circular]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm.circular_domain_size FILTER "[fdm][circular][slow]" LABELS fdm slow)
# Mohr-Coulomb at the element level (tests/test_mohr_coulomb.cpp, tags [fdm][mc]).
dfcouple_add_catch(NAME fdm.mohr_coulomb FILTER "[mc]" LABELS fdm)
# Several materials in one domain (tests/test_fdm_materials.cpp, tags [fdm][materials]...).
dfcouple_add_catch(NAME fdm.materials_two_layers FILTER "[fdm][materials][two_layers]" LABELS fdm)
dfcouple_add_catch(NAME fdm.materials_interface_patch FILTER "[fdm][materials][interface_patch]" LABELS fdm)
dfcouple_add_catch(NAME fdm.materials_own_step FILTER "[fdm][materials][own_step]" LABELS fdm)
dfcouple_add_catch(NAME fdm.materials_state_init FILTER "[fdm][materials][state_init]" LABELS fdm)
dfcouple_add_catch(NAME fdm.materials_state FILTER "[fdm][materials][material_state]" LABELS fdm)
dfcouple_add_catch(NAME fdm.materials_bad_input FILTER "[fdm][materials][bad_materials]" LABELS fdm)
# tests/test_reliability_fdm.cpp: provoked faults stop cleanly (docs/reliability.md).
dfcouple_add_catch(NAME fdm.reliability FILTER "[fdm][reliability]" LABELS fdm)
# tests/test_stability.cpp: nearly incompressible clay (nu = 0.45-0.499), the estimate against the
# measured threshold and the runaway stop; locking of the plain discretization against nu (Lame ring).
dfcouple_add_catch(NAME fdm.incompressible_step FILTER "[fdm][incompressible_step]" LABELS fdm)
dfcouple_add_catch(NAME fdm.locking_trend FILTER "[fdm][locking_trend]" LABELS fdm)
