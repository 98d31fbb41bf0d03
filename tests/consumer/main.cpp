// Consumer of dfcouple (package tests): computes something with a dfcouple
// type and returns non-zero if the answer is wrong.
#include <dfcouple/dfcouple.hpp>

#include <dfcouple/core/types.hpp>
#include <dfcouple/core/version.hpp>

#include <fmt/core.h>

int main() {
    const dfcouple::Vec2 a(1.0, 2.0);
    const dfcouple::Vec2 b(3.0, -1.0);
    const dfcouple::real c = dfcouple::cross(a, b);  // 1*(-1) - 2*3 = -7
    fmt::print("dfcouple {}: cross((1, 2), (3, -1)) = {}\n", DFCOUPLE_VERSION_STRING, c);
    if (c != -7.0) {
        fmt::print(stderr, "wrong: expected -7\n");
        return 1;
    }
    return 0;
}
