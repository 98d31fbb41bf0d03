#pragma once
// The argument checks of fdm::Domain's public accessors and setters: an index in range
// (input_error naming the index and the count), a vector set on a node finite
// (input_error naming the call, the node and the value). Owns nothing. The messages are
// formatted only for an argument that fails: the coupler reads and sets interface nodes
// at every step. The step's loops never call these (they use the arrays directly).
#include <cmath>
#include <cstddef>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm::checks {

/// i < count, else "dfcouple: <what> = i: must be < count (the count)".
inline void index(const char* what, std::size_t i, std::size_t count) {
    if (i >= count) [[unlikely]]
        require_index(what, i, count);
}

/// Zone z < count and triangle t in 0..3.
inline void triangle(const char* what, std::size_t z, int t, std::size_t count) {
    if (z >= count) [[unlikely]]
        require_index(fmt::format("{} zone", what), z, count);
    if (t < 0 || t > 3) [[unlikely]]
        fail_input(fmt::format("{} triangle of zone {}", what, z), t, "must be 0..3");
}

/// v finite, else "dfcouple: <what> i <field> = (x, y): must be finite".
inline void finite_vector(const char* what, std::size_t i, const char* field, const Vec2& v) {
    if (std::isfinite(v.x()) && std::isfinite(v.y())) [[likely]]
        return;
    fail_input(fmt::format("{} {} {}", what, i, field), fmt::format("({}, {})", v.x(), v.y()), "must be finite");
}

}  // namespace dfcouple::fdm::checks
