# The FDM domain's runtime features (tests/test_fdm_runtime.cpp, tags [fdm][runtime]):
# mass scaling, threads, large strain, save/restore and output; label fdm.
dfcouple_add_catch(NAME fdm.runtime_mass_scaling FILTER "[fdm][runtime][mass_scaling]" LABELS fdm)
dfcouple_add_catch(NAME fdm.runtime_threads FILTER "[fdm][runtime][threads]" LABELS fdm)
dfcouple_add_catch(NAME fdm.runtime_large_strain FILTER "[fdm][runtime][large_strain]" LABELS fdm)
dfcouple_add_catch(NAME fdm.runtime_state FILTER "[fdm][runtime][state]" LABELS fdm)
dfcouple_add_catch(NAME fdm.runtime_output FILTER "[fdm][runtime][output]" LABELS fdm)
