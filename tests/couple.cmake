# The coupling framework's tests (label couple); include()d by tests/CMakeLists.txt.
dfcouple_add_catch(NAME couple.mapping FILTER "[mapping]" LABELS couple)
dfcouple_add_catch(NAME couple.concepts FILTER "[concepts]" LABELS couple)
dfcouple_add_catch(NAME couple.coupler FILTER "[coupler]~[slow]" LABELS couple)
dfcouple_add_catch(NAME couple.balance FILTER "[balance]~[mapping]~[dem]" LABELS couple)
dfcouple_add_catch(NAME couple.energy_1e4_periods FILTER "[coupler][slow]" LABELS couple slow)

# Compile-time checks of the concepts: a foreign solver conforms through the traits;
# a type that misses a requirement is rejected with the requirement's name.
dfcouple_add_compile_test(NAME static.foreign_continuum SOURCE static/foreign_domain_ok.cpp LABELS couple)
dfcouple_add_compile_test(NAME static.dem_missing_wall_stiffness SOURCE static/dem_missing_wall_stiffness.cpp
  WILL_FAIL REGEX "discrete_reports_wall_stiffness" LABELS couple)
dfcouple_add_compile_test(NAME static.contact_law_may_throw SOURCE static/contact_law_may_throw.cpp
  WILL_FAIL REGEX "contact_computes_force" LABELS couple)
dfcouple_add_catch(NAME couple.state FILTER "[couple][state]" LABELS couple)
# tests/test_reliability_couple.cpp: a refused coupled step changes nothing (docs/reliability.md).
dfcouple_add_catch(NAME couple.reliability FILTER "[couple][reliability]" LABELS couple)
