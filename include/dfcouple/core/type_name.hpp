#pragma once
// dfcouple::type_name<T>(): the compiler's spelling of a type's full name (for
// example "dfcouple::LinearContact"), taken from the function signature the compiler
// reports (g++ and clang). Owns nothing; used to record in state files which policy types wrote them.
// The spelling is the compiler's, so it is stable within one build, which is all a
// state file promises.
#include <cstddef>
#include <string_view>

// The probe lives outside namespace dfcouple: g++ spells a type relative to the
// namespace of the function that reports it, and so would drop "dfcouple::".
namespace dfcouple_type_name_probe {

template <class T>
[[nodiscard]] constexpr std::string_view probe() noexcept {
    constexpr std::string_view f = __PRETTY_FUNCTION__;
    // g++: "... probe() [with T = X; std::string_view = ...]"; clang: "... probe() [T = X]"
    constexpr std::string_view key = "T = ";
    constexpr std::size_t b = f.find(key) + key.size();
    constexpr std::size_t e = f.find_first_of(";]", b);
    return f.substr(b, e - b);
}

}  // namespace dfcouple_type_name_probe

namespace dfcouple {

template <class T>
[[nodiscard]] constexpr std::string_view type_name() noexcept {
    return dfcouple_type_name_probe::probe<T>();
}

}  // namespace dfcouple
