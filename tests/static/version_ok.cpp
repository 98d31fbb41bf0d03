// Compile test (static.version_ok): must compile.
#include <dfcouple/core/version.hpp>

static_assert(DFCOUPLE_VERSION_MAJOR >= 0, "dfcouple version macros must be usable in constant expressions");
static_assert(dfcouple::version_major == DFCOUPLE_VERSION_MAJOR);
