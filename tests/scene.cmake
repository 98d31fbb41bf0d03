# The scene builders' tests (tests/test_scenes.cpp, tags [scene]...; label scene).
dfcouple_add_catch(NAME scene.builder FILTER "[scene][builder]" LABELS scene)
# Where the coupled model fails (tests/test_scene_failures.cpp, tags [scene][failure]).
dfcouple_add_catch(NAME scene.failure FILTER "[scene][failure]~[slow]" LABELS scene)
dfcouple_add_catch(NAME scene.failure_slow FILTER "[scene][failure][slow]" LABELS scene slow)
