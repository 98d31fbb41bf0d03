# The scene builders' tests (tests/test_scenes.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
