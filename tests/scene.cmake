# The scene tests (tests/test_scenes.cpp, tests/test_scene_output.cpp, tags [scene]...; label scene).
#
#   scene.builder    the edge-wall builder and scenes::Scene
#   scene.output     scenes::SceneOutput writes $DFCOUPLE_TEST_OUT/scene_output (fixture "scene_output")
#   scene.vtk_read   reads that folder back with VTK's own readers (tests/check_scene_vtk.py;
#                    DFCOUPLE_VTK_PYTHON comes from tests/io.cmake, included before this file)
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
dfcouple_add_catch(NAME scene.output FILTER "[scene][output]" LABELS scene io FIXTURES_SETUP scene_output)

if(NOT DEFINED DFCOUPLE_VTK_PYTHON)
  set(DFCOUPLE_VTK_PYTHON "/usr/bin/python3")
endif()
if(DEFINED DFCOUPLE_TEST_OUT_DIR)
  set(_dfcouple_scene_out "${DFCOUPLE_TEST_OUT_DIR}/scene_output")
else()
  set(_dfcouple_scene_out "${CMAKE_CURRENT_BINARY_DIR}/out/scene_output")
endif()
add_test(NAME scene.vtk_read
         COMMAND "${DFCOUPLE_VTK_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_scene_vtk.py" "${_dfcouple_scene_out}")
set_tests_properties(scene.vtk_read PROPERTIES FIXTURES_REQUIRED scene_output LABELS "scene;io")

# The axisymmetric slice (tests/test_axisymmetric_slice.cpp): the oedometer and the rigid block.
dfcouple_add_catch(NAME scene.axisymmetric FILTER "[scene][axisymmetric]" LABELS scene)

# The block on an elastic layer in plane strain (tests/test_block_on_layer.cpp, tags
# [scene][block]): the full-width granular block (both splits) and the narrow rigid block
# (smooth, rough) against the oedometric closed form and an FDM-only rigid footing.
dfcouple_add_catch(NAME scene.block FILTER "[scene][block]~[narrow]~[slow]" LABELS scene)
dfcouple_add_catch(NAME scene.block_narrow FILTER "[scene][block][narrow]~[slow]" LABELS scene)

# The granular block on the layer against its FDM-only twin (tests/test_granular_block.cpp).
dfcouple_add_catch(NAME scene.granular FILTER "[scene][granular]" LABELS scene)

# Where the coupled model fails (tests/test_scene_failures.cpp, tags [scene][failure]).
dfcouple_add_catch(NAME scene.failure_stability FILTER "[scene][failure][stability]" LABELS scene)
dfcouple_add_catch(NAME scene.failure_tunnelling FILTER "[scene][failure][tunnelling]" LABELS scene)
dfcouple_add_catch(NAME scene.failure_energy FILTER "[scene][failure][energy]~[slow]" LABELS scene)
dfcouple_add_catch(NAME scene.failure_subcycling FILTER "[scene][failure][subcycling]" LABELS scene)
dfcouple_add_catch(NAME scene.failure_slow FILTER "[scene][failure][slow]" LABELS scene slow)
# tests/test_stability.cpp: light interface nodes, the coupled window without its interface term is unsafe.
dfcouple_add_catch(NAME scene.failure_interface_term FILTER "[scene][failure][interface_term]" LABELS scene)

# The stone column cell, coarse (tests/test_stone_column.cpp, tags [scene][stone_column]):
# balances at every exchange, bit-identical restart, refused restart files and specs.
dfcouple_add_catch(NAME scene.stone_column FILTER "[scene][stone_column]~[bonded]" LABELS scene)
# ... with bonded and breakable grains: balances, no broken bond, counted breaks, refusals.
dfcouple_add_catch(NAME scene.stone_column_bonded FILTER "[scene][stone_column][bonded]" LABELS scene)

# The biaxial test of the stone column's material, small and short (tests/test_biaxial.cpp,
# tags [scene][biaxial]): consolidation to sigma3 on all four walls, the sample's force
# balance, a Mohr-Coulomb band for the peak angle, the analysis of a known curve, bad specs.
dfcouple_add_catch(NAME scene.biaxial FILTER "[scene][biaxial]" LABELS scene)

# The full policy set switched on but unused against the minimal set (tests/test_minimal_set.cpp,
# tags [scene][minimal_set]): bit-identical positions, settlement and stresses.
dfcouple_add_catch(NAME scene.minimal_set FILTER "[scene][minimal_set]" LABELS scene)
