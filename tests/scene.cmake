# The scene tests (tests/test_scenes.cpp, tests/test_scene_output.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
dfcouple_add_catch(NAME scene.output FILTER "[scene][output]" LABELS scene io)
