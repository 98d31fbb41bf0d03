#pragma once
// The binary state file of dfcouple: StateWriter and StateReader. Owns the file stream
// it opens and the bytes of the section being written or read; which values a section
// holds, and in which order, is its owner's (a domain's save/restore, the coupler's).
//
// Layout: the magic "DFCSTATE", the format version (uint32), then named sections one
// after another, each as its name (uint32 length + bytes), its payload length (uint64)
// and its payload. A payload is raw values and arrays (uint64 count + the bytes).
// One file holds several parts (a coupled scene: the coupler, the DEM, the FDM); a
// part that reads its section checks the name and reads exactly its payload.
//
// The reader trusts no length: a section's length is checked against the bytes left
// in the file, and an array's count against the bytes left in its section, before
// anything is allocated; a short file, a forged count or a section read past its end
// is an io_error naming the path. A section records the policy types of its writer
// (expect_types) so that a state of other types is refused naming both. The values
// are written as raw bytes: a restored run continues bit-identically on the same
// build; the file is not portable between architectures (byte order, padding).
// A value's bytes must all be its members': a struct with padding would write whatever
// the padding holds, so two saves of one state could differ. Such a struct names its
// spare bytes (zero-initialised members); GCC builds refuse a padded type at its first
// write (detail::has_padding), which every state test of the gcc stage exercises.
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/type_name.hpp"

namespace dfcouple {

/// Values stored as raw bytes: trivially copyable ones, and fixed-size Eigen vectors
/// (plain arrays of scalars that Eigen does not declare trivially copyable).
template <class T>
concept raw_storable = std::is_trivially_copyable_v<T> ||
                       (std::is_trivially_destructible_v<T> && std::is_standard_layout_v<T> && !std::is_pointer_v<T>);

namespace detail {
/// Whether this compiler can tell a type's padding (has_padding below).
#if defined(__GNUC__) && !defined(__clang__)
inline constexpr bool padding_detectable = true;
#else
inline constexpr bool padding_detectable = false;
#endif
/// Whether T has bytes that are no member's (GCC: __builtin_clear_padding clears exactly
/// those, in a trivially copyable type; otherwise it cannot tell and answers false).
template <class T>
[[nodiscard]] bool has_padding() noexcept {
#if defined(__GNUC__) && !defined(__clang__)
    if constexpr (std::is_trivially_copyable_v<T> && !std::is_empty_v<T>) {  // padding_detectable
        alignas(T) unsigned char b[sizeof(T)];
        std::memset(b, 0xff, sizeof b);
        __builtin_clear_padding(reinterpret_cast<T*>(b));
        for (const unsigned char c : b)
            if (c != 0xff) return true;
    }
#endif
    return false;
}
}  // namespace detail

/// One recorded policy type of a section: its role ("contact law") and its name.
struct StateType {
    std::string_view role;
    std::string_view name;
};

namespace detail {
inline constexpr char state_magic[8] = {'D', 'F', 'C', 'S', 'T', 'A', 'T', 'E'};
inline constexpr std::uint32_t state_format_version = 1;
}  // namespace detail

/// Writes a state file section by section; io_error naming the path on failure.
class StateWriter {
public:
    explicit StateWriter(const std::filesystem::path& path) : path_(path) {
        errno = 0;
        f_.open(path, std::ios::binary | std::ios::trunc);
        if (!f_)
            throw io_error(fmt::format("dfcouple: cannot open the state file '{}' for writing: {}", path_.string(),
                                       errno_reason(errno)));
        f_.write(detail::state_magic, sizeof detail::state_magic);
        const std::uint32_t v = detail::state_format_version;
        f_.write(reinterpret_cast<const char*>(&v), sizeof v);
    }

    /// Starts the section `name`; the values up to end_section() are its payload.
    void begin_section(std::string_view name) {
        if (open_) throw state_error(fmt::format("dfcouple: state file '{}': section '{}' begun inside '{}'",
                                                 path_.string(), name, name_));
        open_ = true;
        name_ = name;
        buf_.clear();
    }
    void end_section() {
        if (!open_) throw state_error(fmt::format("dfcouple: state file '{}': no section to end", path_.string()));
        const auto n = static_cast<std::uint32_t>(name_.size());
        const auto len = static_cast<std::uint64_t>(buf_.size());
        f_.write(reinterpret_cast<const char*>(&n), sizeof n);
        f_.write(name_.data(), static_cast<std::streamsize>(n));
        f_.write(reinterpret_cast<const char*>(&len), sizeof len);
        f_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
        counts_.push_back(written_);              // the name's length
        counts_.push_back(written_ + sizeof n + n);  // the payload's length
        const std::uint64_t payload = written_ + sizeof n + n + sizeof len;
        for (const std::uint64_t at : pending_) counts_.push_back(payload + at);
        written_ = payload + len;
        pending_.clear();
        open_ = false;
        buf_.clear();
    }

    template <class T>
        requires raw_storable<T>
    void value(const T& v) {
        require_no_padding<T>();
        if constexpr (std::is_empty_v<T>)
            put_zeros(sizeof(T));  // an empty policy's one byte holds nothing
        else
            put(&v, sizeof(T));
    }
    template <class T>
        requires raw_storable<T>
    void vector(const std::vector<T>& v) {
        require_no_padding<T>();
        pending_.push_back(buf_.size());
        value(static_cast<std::uint64_t>(v.size()));
        if constexpr (std::is_empty_v<T>)
            put_zeros(v.size() * sizeof(T));
        else if (!v.empty())
            put(v.data(), v.size() * sizeof(T));
    }
    /// The number of entries that follow, each at least `min_bytes` long (see StateReader::count).
    void count(std::size_t n, std::size_t /*min_bytes*/) {
        pending_.push_back(buf_.size());
        value(static_cast<std::uint64_t>(n));
    }
    /// A bool as one byte, 0 or 1 (see StateReader::flag).
    void flag(bool b, std::string_view /*what*/) { value(static_cast<std::uint8_t>(b ? 1 : 0)); }
    void text(std::string_view s) {
        pending_.push_back(buf_.size());
        value(static_cast<std::uint64_t>(s.size()));
        put(s.data(), s.size());
    }
    /// The policy types of this section's writer (checked by StateReader::expect_types).
    void types(std::span<const StateType> ts) {
        count(ts.size(), 0);
        for (const StateType& t : ts) {
            text(t.role);
            text(t.name);
        }
    }
    /// Opens a part's section with its header: the policy types, the part's own format
    /// version and its layout (the sizes of the types it stores raw).
    void begin_part(std::string_view name, std::span<const StateType> ts, std::uint32_t version,
                    std::span<const std::uint64_t> layout) {
        begin_section(name);
        types(ts);
        value(version);
        for (const std::uint64_t n : layout) value(n);
    }

    void close() {
        if (open_) end_section();
        // the error of a failed write (a full disc, a quota) shows at the flush or the close
        const int before = errno;
        errno = 0;
        f_.flush();
        int err = errno;
        f_.close();
        if (err == 0) err = errno;
        if (!f_) throw io_error(fmt::format("dfcouple: writing the state file '{}' failed: {}", path_.string(),
                                            errno_reason(err)));
        errno = before;
    }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    /// The file offsets of every length and count written so far (each section's name
    /// length and payload length, each array's and text's count), in file order: where
    /// the counts sit, for a test that forges them.
    [[nodiscard]] const std::vector<std::uint64_t>& count_offsets() const noexcept { return counts_; }

private:
    /// A padded type is a defect of its declaration (see the top of this file).
    template <class T>
    static void require_no_padding() {
        static const bool padded = detail::has_padding<T>();
        if (padded)
            throw state_error(fmt::format("dfcouple: a state file cannot store {} as raw bytes: it has padding "
                                          "(bytes no member owns); name the spare bytes as zeroed members",
                                          type_name<T>()));
    }
    void require_open() const {
        if (!open_) throw state_error(fmt::format("dfcouple: state file '{}': a value written outside a section",
                                                  path_.string()));
    }
    void put_zeros(std::size_t n) {
        require_open();
        buf_.insert(buf_.end(), n, '\0');
    }
    void put(const void* p, std::size_t n) {
        require_open();
        const auto* c = static_cast<const char*>(p);
        buf_.insert(buf_.end(), c, c + n);
    }
    std::filesystem::path path_;
    std::ofstream f_;
    std::string name_;
    std::vector<char> buf_;
    std::vector<std::uint64_t> pending_;  ///< offsets in buf_ of the counts of the open section
    std::vector<std::uint64_t> counts_;   ///< file offsets of the counts of the ended sections
    std::uint64_t written_ = sizeof detail::state_magic + sizeof(std::uint32_t);  ///< bytes written (ended sections)
    bool open_ = false;
};

/// Reads what StateWriter wrote; io_error naming the path on a short, foreign or
/// corrupt file. The checks that a section fits its reader (types, layout) throw the
/// error type the reader asks for (io_error unless told).
class StateReader {
public:
    explicit StateReader(const std::filesystem::path& path) : path_(path), f_(path, std::ios::binary) {
        if (!f_) throw io_error(fmt::format("dfcouple: cannot open the state file '{}' for reading", path_.string()));
        f_.seekg(0, std::ios::end);
        size_ = static_cast<std::uint64_t>(f_.tellg());
        f_.seekg(0, std::ios::beg);
        if (!f_) throw io_error(fmt::format("dfcouple: cannot read the state file '{}'", path_.string()));
        char magic[sizeof detail::state_magic] = {};
        raw(magic, sizeof magic, "the magic");
        if (std::memcmp(magic, detail::state_magic, sizeof magic) != 0)
            throw io_error(fmt::format("dfcouple: '{}' is not a dfcouple state file (bad magic)", path_.string()));
        std::uint32_t v = 0;
        raw(&v, sizeof v, "the format version");
        if (v != detail::state_format_version)
            throw io_error(fmt::format("dfcouple: the state file '{}' has format version {}, this build reads {}",
                                       path_.string(), v, detail::state_format_version));
    }

    /// Reads the next section, which must be `name` (Error naming both otherwise).
    template <class Error = io_error>
    void section(std::string_view name) {
        if (open_) end_section();
        std::uint32_t n = 0;
        raw(&n, sizeof n, "a section name");
        if (n > file_left()) truncated(fmt::format("a section name of {} bytes", n));
        std::string got(n, '\0');
        raw(got.data(), n, "a section name");
        std::uint64_t len = 0;
        raw(&len, sizeof len, "a section length");
        if (got != name)
            throw Error(fmt::format("dfcouple: the state file '{}' holds the section '{}' where '{}' was expected",
                                    path_.string(), got, name));
        if (len > file_left())
            truncated(fmt::format("section '{}' declares {} bytes, {} are left", got, len, file_left()));
        buf_.resize(static_cast<std::size_t>(len));
        raw(buf_.data(), buf_.size(), "a section");
        name_ = std::move(got);
        pos_ = 0;
        open_ = true;
    }
    /// The section must have been read to its end.
    void end_section() {
        if (open_ && pos_ != buf_.size())
            throw io_error(fmt::format("dfcouple: the state file '{}' is corrupt: section '{}' has {} bytes left "
                                       "unread",
                                       path_.string(), name_, buf_.size() - pos_));
        open_ = false;
        buf_.clear();
    }
    /// The file must end here.
    void end() {
        end_section();
        if (offset_ != size_)
            throw io_error(fmt::format("dfcouple: the state file '{}' has {} bytes of trailing data (corrupt file)",
                                       path_.string(), size_ - offset_));
    }

    template <class T>
        requires raw_storable<T>
    void value(T& v) {
        get(&v, sizeof(T));
    }
    template <class T>
        requires raw_storable<T>
    [[nodiscard]] T value() {
        T v{};
        get(&v, sizeof(T));
        return v;
    }
    /// An array of any length the section can hold.
    template <class T>
        requires raw_storable<T>
    void vector(std::vector<T>& v) {
        const std::size_t n = count(sizeof(T));
        v.resize(n);
        if (n > 0) get(v.data(), n * sizeof(T));
    }
    /// An array that must have n entries.
    template <class T>
        requires raw_storable<T>
    [[nodiscard]] std::vector<T> vector(std::size_t n) {
        const std::size_t m = count(sizeof(T));
        if (m != n)
            throw io_error(fmt::format("dfcouple: the state file '{}' has, in section '{}', an array of {} entries "
                                       "where {} were expected (corrupt file)",
                                       path_.string(), name_, m, n));
        std::vector<T> v(n);
        if (n > 0) get(v.data(), n * sizeof(T));
        return v;
    }
    /// A count of entries that follow, each at least `min_bytes` long: io_error when the
    /// section cannot hold them.
    [[nodiscard]] std::size_t count(std::size_t min_bytes) {
        const auto n = value<std::uint64_t>();
        if (min_bytes > 0 && n > left() / min_bytes)
            throw io_error(fmt::format("dfcouple: the state file '{}' is corrupt or truncated: section '{}' declares "
                                       "{} entries of {} bytes, {} bytes are left",
                                       path_.string(), name_, n, min_bytes, left()));
        return static_cast<std::size_t>(n);
    }
    void count(std::size_t& n, std::size_t min_bytes) { n = count(min_bytes); }
    /// A bool written by StateWriter::flag: a byte other than 0 or 1 is an io_error naming
    /// `what` (the byte is never read as a bool: that would be undefined behaviour).
    void flag(bool& b, std::string_view what) {
        const auto v = value<std::uint8_t>();
        if (v > 1)
            throw io_error(fmt::format("dfcouple: the state file '{}' is corrupt: section '{}' holds {} = {} where a "
                                       "flag (0 or 1) was expected",
                                       path_.string(), name_, what, v));
        b = v == 1;
    }
    [[nodiscard]] std::string text() {
        const std::size_t n = count(1);
        std::string s(n, '\0');
        get(s.data(), n);
        return s;
    }
    /// The policy types recorded by StateWriter::types must be these (same roles, same
    /// names): Error naming the role and both types otherwise.
    template <class Error = io_error>
    void expect_types(std::span<const StateType> ts) {
        const std::size_t n = count(2 * sizeof(std::uint64_t));
        if (n != ts.size())
            throw Error(fmt::format("dfcouple: the state file '{}' records {} policy types in section '{}', this "
                                    "reader has {}",
                                    path_.string(), n, name_, ts.size()));
        for (const StateType& t : ts) {
            const std::string role = text(), name = text();
            if (role != t.role || name != t.name)
                throw Error(fmt::format("dfcouple: the state file '{}' was written by a {} of {} '{}', this one has "
                                        "{} '{}'",
                                        path_.string(), name_, role, name, t.role, t.name));
        }
    }
    /// Reads a part's section header written by StateWriter::begin_part; Error naming
    /// the section, the type or the layout entry (what[k]) that does not fit.
    template <class Error = io_error>
    void part(std::string_view name, std::span<const StateType> ts, std::uint32_t version,
              std::span<const std::uint64_t> layout, std::span<const char* const> what) {
        section<Error>(name);
        expect_types<Error>(ts);
        expect<Error>(version, "the format version");
        for (std::size_t k = 0; k < layout.size(); ++k) expect<Error>(layout[k], what[k]);
    }
    /// A recorded value that must equal the expected one (layout checks).
    template <class Error = io_error, class T>
    void expect(const T& expected, std::string_view what) {
        const T got = value<T>();
        if (!(got == expected))
            throw Error(fmt::format("dfcouple: the state file '{}' does not fit this {}: {} is {} in the file, {} here",
                                    path_.string(), name_, what, got, expected));
    }
    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    /// Bytes left unread in the current section.
    [[nodiscard]] std::size_t left() const noexcept { return buf_.size() - pos_; }

private:
    [[nodiscard]] std::uint64_t file_left() const noexcept { return size_ - offset_; }
    [[noreturn]] void truncated(const std::string& what) const {
        throw io_error(fmt::format("dfcouple: the state file '{}' is truncated ({})", path_.string(), what));
    }
    void raw(void* p, std::size_t n, std::string_view what) {
        if (n > file_left()) truncated(fmt::format("{} of {} bytes, {} are left", what, n, file_left()));
        f_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
        if (!f_) truncated(fmt::format("{} could not be read", what));
        offset_ += n;
    }
    void get(void* p, std::size_t n) {
        if (!open_)
            throw state_error(fmt::format("dfcouple: state file '{}': a value read outside a section", path_.string()));
        if (n > left())
            throw io_error(fmt::format("dfcouple: the state file '{}' is truncated or corrupt: section '{}' ends "
                                       "{} bytes short of a value of {} bytes",
                                       path_.string(), name_, n - left(), n));
        std::memcpy(p, buf_.data() + pos_, n);
        pos_ += n;
    }
    std::filesystem::path path_;
    std::ifstream f_;
    std::uint64_t size_ = 0, offset_ = 0;
    std::string name_;
    std::vector<char> buf_;
    std::size_t pos_ = 0;
    bool open_ = false;
};

/// A part with save(StateWriter&) written alone to a file.
template <class Part>
void save_state_file(const Part& part, const std::filesystem::path& path) {
    StateWriter w(path);
    part.save(w);
    w.close();
}
/// A part with restore(StateReader&) read from a file that holds it alone.
template <class Part>
void restore_state_file(Part& part, const std::filesystem::path& path) {
    StateReader r(path);
    part.restore(r);
    r.end();
}

}  // namespace dfcouple
