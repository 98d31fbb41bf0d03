# Every examples/<stem>.cpp becomes the executable dfcouple_<stem>
# (examples/block_on_layer.cpp -> dfcouple_block_on_layer, the main job that
# scripts/run.sh runs).
# The examples read their command lines with CLI11 (Debian: libcli11-dev, header-only).
find_package(CLI11 CONFIG REQUIRED)
file(GLOB DFCOUPLE_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT DFCOUPLE_EXAMPLE_SOURCES)
foreach(src IN LISTS DFCOUPLE_EXAMPLE_SOURCES)
  get_filename_component(stem "${src}" NAME_WE)
  add_executable(dfcouple_${stem} "${src}")
  target_link_libraries(dfcouple_${stem} PRIVATE dfcouple::dfcouple CLI11::CLI11)
  dfcouple_project_options(dfcouple_${stem})
endforeach()

# The tours check their own results against closed forms (exit code): run them as
# tests when the test suite is built too.
if(DFCOUPLE_BUILD_TESTS)
  set(_dfcouple_example_labels main=couple contact_law=dem constitutive_model=fdm block_on_layer=scene)
  foreach(pair IN LISTS _dfcouple_example_labels)
    string(REPLACE "=" ";" pair "${pair}")
    list(GET pair 0 stem)
    list(GET pair 1 label)
    if(TARGET dfcouple_${stem})
      add_test(NAME example.${stem} COMMAND dfcouple_${stem}
               WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
      set_tests_properties(example.${stem} PROPERTIES LABELS "${label}" ENVIRONMENT "OMP_NUM_THREADS=1")
    endif()
  endforeach()
endif()

# The main job refuses bad input before any step, naming the option or field.
if(DFCOUPLE_BUILD_TESTS AND TARGET dfcouple_stone_column)
  set(_sc_bad
      "diameter|--diameter,0.3|StoneColumnSpec.column_diameter = 0.3: must be below the cell diameter"
      "rate|--rate,-1|StoneColumnSpec.rate = -1"
      "geometry|--geometry,cube|--geometry: cube not in"
      "out|--out,/proc/dfcouple|--out = /proc/dfcouple: cannot be created"
      "restart|--restart,/nonexistent/x.state|--restart = /nonexistent/x.state: is not a file"
      "restart_two|--diameter,0.04,0.05,--restart,x|--restart = x: continues one run"
      "grains|--grains,sand|--grains: sand not in"
      "bond_strength|--grains,breakable,--bond-strength,0|--bond-strength = 0: must be finite and > 0"
      "bond_strength_inf|--grains,breakable,--bond-strength,inf|--bond-strength = inf: must be finite and > 0"
      "bond_strength_missing|--grains,breakable|--bond-strength = [(]none[)]: must be given with --grains breakable"
      "bond_strength_unused|--grains,bonded,--bond-strength,50|--bond-strength = 50: is used with --grains breakable only"
      "substeps|--substeps,0|StoneColumnSpec.substeps = 0: must lie in [[]1, 64[]]")
  foreach(entry IN LISTS _sc_bad)
    string(REPLACE "|" ";" entry "${entry}")
    list(GET entry 0 name)
    list(GET entry 1 args)
    list(GET entry 2 expect)
    string(REPLACE "," ";" args "${args}")
    add_test(NAME example.stone_column_refuses_${name} COMMAND dfcouple_stone_column ${args}
             WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set_tests_properties(example.stone_column_refuses_${name} PROPERTIES LABELS scene
                         PASS_REGULAR_EXPRESSION "${expect}")
  endforeach()
endif()
