# A research code that uses an INSTALLED dfcouple, and nothing else.
cmake_minimum_required(VERSION 3.20)
project(dfcouple_consumer LANGUAGES CXX)

find_package(dfcouple CONFIG REQUIRED)

add_executable(dfcouple_consumer main.cpp)
target_link_libraries(dfcouple_consumer PRIVATE dfcouple::dfcouple)
# A generator expression keeps multi-config generators from adding a
# per-configuration subfolder: the test runs bin/dfcouple_consumer.
set_target_properties(dfcouple_consumer PROPERTIES RUNTIME_OUTPUT_DIRECTORY "$<1:${CMAKE_BINARY_DIR}/bin>")
