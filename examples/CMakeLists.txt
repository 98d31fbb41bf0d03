# Every examples/<stem>.cpp becomes the executable dfcouple_<stem>
# (examples/main.cpp -> dfcouple_main, the main job that scripts/run.sh runs).
file(GLOB DFCOUPLE_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT DFCOUPLE_EXAMPLE_SOURCES)
foreach(src IN LISTS DFCOUPLE_EXAMPLE_SOURCES)
  get_filename_component(stem "${src}" NAME_WE)
  add_executable(dfcouple_${stem} "${src}")
  target_link_libraries(dfcouple_${stem} PRIVATE dfcouple::dfcouple)
  dfcouple_project_options(dfcouple_${stem})
endforeach()
