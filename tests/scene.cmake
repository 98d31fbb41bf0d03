# The scene builders' tests (tests/test_scenes.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
# The granular block on the layer against its FDM-only twin (tests/test_granular_block.cpp).
dfcouple_add_catch(NAME scene.granular FILTER "[scene][granular]" LABELS scene)
