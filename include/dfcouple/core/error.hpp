#pragma once
// The dfcouple error family. Every message names the field (or path, or place)
// and the offending value, so that a user can tell what to change.
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace dfcouple {

/// Base of every exception dfcouple throws.
class error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input: a parameter, index or geometry that cannot be used as given.
class input_error : public error {
public:
    using error::error;
};

/// A run that went unstable or left the range where its scheme is valid.
class instability_error : public error {
public:
    using error::error;
};

/// A failed read or write; the message names the path.
class io_error : public error {
public:
    using error::error;
};

/// A call that does not fit the object's current state (e.g. a step before set-up).
class state_error : public error {
public:
    using error::error;
};

/// The reason of a failed system call from its errno (std::strerror), for io_error
/// messages: "No space left on device", "Is a directory", ...
[[nodiscard]] inline std::string errno_reason(int err) {
    return err != 0 ? std::string(std::strerror(err)) : std::string("no reason given by the system (errno 0)");
}

/// Throw an input_error of the form "field = value: requirement".
template <class T>
[[noreturn]] void fail_input(std::string_view field, const T& value, std::string_view requirement) {
    throw input_error(fmt::format("dfcouple: {} = {}: {}", field, value, requirement));
}

/// `value` must be finite and > 0.
inline void require_positive(std::string_view field, double value) {
    if (!(std::isfinite(value) && value > 0.0)) fail_input(field, value, "must be finite and > 0");
}

/// `value` must be finite and >= 0.
inline void require_non_negative(std::string_view field, double value) {
    if (!(std::isfinite(value) && value >= 0.0)) fail_input(field, value, "must be finite and >= 0");
}

/// `value` must be finite.
inline void require_finite(std::string_view field, double value) {
    if (!std::isfinite(value)) fail_input(field, value, "must be finite");
}

/// `value` must lie in the closed interval [lo, hi].
inline void require_in_range(std::string_view field, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi)) fail_input(field, value, fmt::format("must lie in [{}, {}]", lo, hi));
}

/// An index must be below `size`.
inline void require_index(std::string_view field, std::size_t index, std::size_t size) {
    if (index >= size) fail_input(field, index, fmt::format("must be < {} (the count)", size));
}

}  // namespace dfcouple
