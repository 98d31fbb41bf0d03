# Rigid footings on Tresca clay and the footing / mapped grids (tests/test_fdm_footing.cpp,
# tags [fdm][footing]...; label fdm). The fine footings carry [slow] and the label slow;
# their coarse versions run by default (and in the sanitizer build).
dfcouple_add_catch(NAME fdm_footing.grid FILTER "[fdm][footing][grid]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.bad_input FILTER "[fdm][footing][bad_input]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.reaction FILTER "[fdm][footing][reaction]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.prandtl FILTER "[fdm][footing][prandtl]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.shield FILTER "[fdm][footing][shield]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.incompressible FILTER "[fdm][footing][incompressible]~[slow]" LABELS fdm)
dfcouple_add_catch(NAME fdm_footing.prandtl_fine FILTER "[fdm][footing][prandtl][slow]" LABELS fdm slow)
dfcouple_add_catch(NAME fdm_footing.shield_fine FILTER "[fdm][footing][shield][slow]" LABELS fdm slow)
dfcouple_add_catch(NAME fdm_footing.incompressible_fine FILTER "[fdm][footing][incompressible][slow]" LABELS fdm slow)
