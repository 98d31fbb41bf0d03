// The version macros agree with the version CMake configured the project with
// (CMake reads them from version.hpp; this checks the round trip and the
// derived macros).
#include <catch2/catch.hpp>

#include <dfcouple/core/version.hpp>

#include <string>

#if !defined(DFCOUPLE_CMAKE_VERSION_MAJOR) || !defined(DFCOUPLE_CMAKE_VERSION_MINOR) || \
    !defined(DFCOUPLE_CMAKE_VERSION_PATCH) || !defined(DFCOUPLE_CMAKE_VERSION)
#error "tests/CMakeLists.txt must define DFCOUPLE_CMAKE_VERSION{,_MAJOR,_MINOR,_PATCH} for this file"
#endif

TEST_CASE("version macros", "[package]") {
    CHECK(DFCOUPLE_VERSION_MAJOR == DFCOUPLE_CMAKE_VERSION_MAJOR);
    CHECK(DFCOUPLE_VERSION_MINOR == DFCOUPLE_CMAKE_VERSION_MINOR);
    CHECK(DFCOUPLE_VERSION_PATCH == DFCOUPLE_CMAKE_VERSION_PATCH);
    CHECK(std::string(DFCOUPLE_VERSION_STRING) == DFCOUPLE_CMAKE_VERSION);
    CHECK(DFCOUPLE_VERSION ==
          DFCOUPLE_VERSION_MAJOR * 10000 + DFCOUPLE_VERSION_MINOR * 100 + DFCOUPLE_VERSION_PATCH);

    STATIC_REQUIRE(dfcouple::version_major == DFCOUPLE_VERSION_MAJOR);
    STATIC_REQUIRE(dfcouple::version_minor == DFCOUPLE_VERSION_MINOR);
    STATIC_REQUIRE(dfcouple::version_patch == DFCOUPLE_VERSION_PATCH);
    CHECK(std::string(dfcouple::version_string) == DFCOUPLE_VERSION_STRING);
}
