# The scene builders' tests (tests/test_scenes.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
# The axisymmetric slice (tests/test_axisymmetric_slice.cpp): the oedometer and the rigid block.
dfcouple_add_catch(NAME scene.axisymmetric FILTER "[scene][axisymmetric]" LABELS scene)
