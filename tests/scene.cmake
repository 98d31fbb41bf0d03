# The scene builders' tests (tests/test_scenes.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
# The block on an elastic layer in plane strain (tests/test_block_on_layer.cpp, tags
# [scene][block]): the full-width granular block (both splits) and the narrow rigid block
# (smooth, rough) against the oedometric closed form and an FDM-only rigid footing.
dfcouple_add_catch(NAME scene.block FILTER "[scene][block]~[slow]" LABELS scene)
