// Compile test (static.version_fail): must FAIL to compile with the message
// below -- the demonstration of a negative compile test.
#include <dfcouple/core/version.hpp>

static_assert(DFCOUPLE_VERSION_MAJOR < 0, "dfcouple_expected_failure");
