#pragma once
// dfcouple's version. This file is the single source of truth: the top-level
// CMakeLists.txt reads the three numbers below (file(STRINGS) + regex) for
// project(VERSION) and for dfcoupleConfigVersion.cmake. Keep the
// "#define DFCOUPLE_VERSION_<PART> <number>" lines in this exact form.

#define DFCOUPLE_VERSION_MAJOR 0
#define DFCOUPLE_VERSION_MINOR 1
#define DFCOUPLE_VERSION_PATCH 0

#define DFCOUPLE_DETAIL_STR2(x) #x
#define DFCOUPLE_DETAIL_STR(x) DFCOUPLE_DETAIL_STR2(x)

/// "MAJOR.MINOR.PATCH"
#define DFCOUPLE_VERSION_STRING                                                     \
    DFCOUPLE_DETAIL_STR(DFCOUPLE_VERSION_MAJOR)                                     \
    "." DFCOUPLE_DETAIL_STR(DFCOUPLE_VERSION_MINOR) "." DFCOUPLE_DETAIL_STR(DFCOUPLE_VERSION_PATCH)

/// MAJOR * 10000 + MINOR * 100 + PATCH, for preprocessor comparisons.
#define DFCOUPLE_VERSION \
    (DFCOUPLE_VERSION_MAJOR * 10000 + DFCOUPLE_VERSION_MINOR * 100 + DFCOUPLE_VERSION_PATCH)

namespace dfcouple {

// The version of the dfcouple headers this translation unit was compiled with.
// (Not a struct with `major`/`minor` members: glibc's <sys/sysmacros.h> defines
// macros of those names.)
inline constexpr int version_major = DFCOUPLE_VERSION_MAJOR;
inline constexpr int version_minor = DFCOUPLE_VERSION_MINOR;
inline constexpr int version_patch = DFCOUPLE_VERSION_PATCH;
inline constexpr const char* version_string = DFCOUPLE_VERSION_STRING;

}  // namespace dfcouple
