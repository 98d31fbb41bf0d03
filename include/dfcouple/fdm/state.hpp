#pragma once
// Binary state files of fdm::Domain (Domain::save / Domain::restore): the writer and
// the reader of the format, and its checks (the file kind and the domain type in a
// signature line, array lengths, truncation, trailing data). Owns: the file stream it
// opens. Which fields a domain writes, and in which order, is the domain's (save()
// and restore() list them side by side).
//
// A state file is the domain's whole mutable state written as raw bytes: a restored
// domain continues bit-identically on the same build (same compiler, flags and
// policy types). It is not portable between architectures (byte order, padding).
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"

namespace dfcouple::fdm::detail {

/// Writes the signature, then trivially copyable values and vectors of them (each
/// vector as its length, then its bytes); io_error naming the path on failure.
class StateWriter {
public:
    StateWriter(const std::filesystem::path& path, const std::string& signature)
        : path_(path), f_(path, std::ios::binary | std::ios::trunc) {
        if (!f_)
            throw io_error(fmt::format("dfcouple: fdm::Domain::save: cannot open '{}' for writing", path_.string()));
        value(signature.size());
        f_.write(signature.data(), static_cast<std::streamsize>(signature.size()));
    }
    template <class T>
    void value(const T& x) {
        f_.write(reinterpret_cast<const char*>(&x), sizeof(T));
    }
    template <class T>
    void vector(const std::vector<T>& v) {
        value(v.size());
        f_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
    }
    void close() {
        f_.flush();
        if (!f_) throw io_error(fmt::format("dfcouple: fdm::Domain::save: writing '{}' failed", path_.string()));
    }

private:
    std::filesystem::path path_;
    std::ofstream f_;
};

/// Reads what StateWriter wrote: a file of another kind or domain type is a
/// state_error naming both signatures; a short, corrupt or over-long file an io_error
/// naming the path.
class StateReader {
public:
    StateReader(const std::filesystem::path& path, const std::string& signature) : path_(path), f_(path, std::ios::binary) {
        if (!f_) throw io_error(fmt::format("dfcouple: fdm::Domain::restore: cannot open '{}'", path_.string()));
        const auto n = value<std::size_t>();
        if (n > 4096) bad_kind(signature);
        std::string s(n, '\0');
        f_.read(s.data(), static_cast<std::streamsize>(n));
        check();
        if (s != signature) bad_kind(signature, s);
    }
    template <class T>
    T value() {
        T x{};
        f_.read(reinterpret_cast<char*>(&x), sizeof(T));
        check();
        return x;
    }
    /// A vector that must have n entries.
    template <class T>
    std::vector<T> vector(std::size_t n) {
        const auto m = value<std::size_t>();
        if (m != n)
            throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' has an array of {} entries where {} "
                                       "were expected (corrupt file)",
                                       path_.string(), m, n));
        std::vector<T> v(n);
        f_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
        check();
        return v;
    }
    /// The file must end here.
    void end() {
        f_.peek();
        if (!f_.eof())
            throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' has trailing data (corrupt file)",
                                       path_.string()));
    }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

private:
    void check() {
        if (!f_)
            throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' is truncated or unreadable",
                                       path_.string()));
    }
    [[noreturn]] void bad_kind(const std::string& sig, const std::string& got = "not a domain state") {
        throw state_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' holds \"{}\", this domain needs \"{}\"",
                                      path_.string(), got, sig));
    }
    std::filesystem::path path_;
    std::ifstream f_;
};

}  // namespace dfcouple::fdm::detail
