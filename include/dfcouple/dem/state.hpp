#pragma once
// Binary state files of dem::Domain (Domain::save / Domain::restore).
//
// A state file is the domain's whole mutable state written as raw bytes: a restored
// domain continues bit-identically on the same build (same compiler, same flags,
// same contact law and damping types). The header records a magic string, a format
// version and the sizes of the law's parameter and state types, so that a file of
// another law or another build layout is refused with an io_error instead of being
// misread. The format is not portable between architectures (byte order, padding).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"

namespace dfcouple::dem::detail {

/// Values stored as raw bytes: trivially copyable ones, and fixed-size Eigen vectors
/// (plain arrays of scalars that Eigen does not declare trivially copyable).
template <class T>
concept raw_storable = std::is_trivially_copyable_v<T> ||
                       (std::is_trivially_destructible_v<T> && std::is_standard_layout_v<T> && !std::is_pointer_v<T>);

inline constexpr char state_magic[8] = {'D', 'F', 'C', 'D', 'E', 'M', 'S', '1'};

/// Writes trivially copyable values and vectors of them; io_error naming the path on failure.
class StateWriter {
public:
    explicit StateWriter(const std::filesystem::path& path) : path_(path), f_(path, std::ios::binary | std::ios::trunc) {
        if (!f_) throw io_error(fmt::format("dfcouple: cannot open the DEM state file '{}' for writing", path_.string()));
        f_.write(state_magic, sizeof state_magic);
    }
    template <class T>
        requires raw_storable<T>
    void value(const T& v) {
        f_.write(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <class T>
        requires raw_storable<T>
    void vector(const std::vector<T>& v) {
        value(static_cast<std::uint64_t>(v.size()));
        if (!v.empty()) f_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
    }
    void close() {
        f_.flush();
        f_.close();
        if (!f_) throw io_error(fmt::format("dfcouple: writing the DEM state file '{}' failed", path_.string()));
    }

private:
    std::filesystem::path path_;
    std::ofstream f_;
};

/// Reads what StateWriter wrote; io_error naming the path on a short, foreign or corrupt file.
class StateReader {
public:
    explicit StateReader(const std::filesystem::path& path) : path_(path), f_(path, std::ios::binary) {
        if (!f_) throw io_error(fmt::format("dfcouple: cannot open the DEM state file '{}' for reading", path_.string()));
        char magic[sizeof state_magic] = {};
        f_.read(magic, sizeof magic);
        if (!f_ || std::memcmp(magic, state_magic, sizeof magic) != 0)
            throw io_error(fmt::format("dfcouple: '{}' is not a dfcouple DEM state file (bad magic)", path_.string()));
    }
    template <class T>
        requires raw_storable<T>
    void value(T& v) {
        f_.read(reinterpret_cast<char*>(&v), sizeof(T));
        if (!f_) throw io_error(fmt::format("dfcouple: the DEM state file '{}' is truncated", path_.string()));
    }
    template <class T>
        requires raw_storable<T>
    void vector(std::vector<T>& v) {
        std::uint64_t n = 0;
        value(n);
        if (n > (std::uint64_t(1) << 40) / sizeof(T))
            throw io_error(fmt::format("dfcouple: the DEM state file '{}' is corrupt (array of {} entries)",
                                       path_.string(), n));
        v.resize(static_cast<std::size_t>(n));
        if (n > 0) {
            f_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
            if (!f_) throw io_error(fmt::format("dfcouple: the DEM state file '{}' is truncated", path_.string()));
        }
    }
    /// A recorded value that must equal the expected one (layout checks).
    template <class T>
    void expect(const T& expected, const char* what) {
        T got{};
        value(got);
        if (!(got == expected))
            throw io_error(fmt::format("dfcouple: the DEM state file '{}' does not fit this domain: {} is {} in the "
                                       "file, {} here (another contact law, damping or build?)",
                                       path_.string(), what, got, expected));
    }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

private:
    std::filesystem::path path_;
    std::ifstream f_;
};

}  // namespace dfcouple::dem::detail
