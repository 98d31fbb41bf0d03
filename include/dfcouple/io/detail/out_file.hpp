#pragma once
// A write-only file that turns every failure into an io_error naming its path.
//
// Why not std::ofstream: a stream only says "failed", and errno after a failed
// flush is not promised. Here the text is formatted into our own buffer and
// handed to an unbuffered FILE*, so the call that moves bytes to the OS is the
// one that sees the failure (disk full, /dev/full, a vanished NFS mount) and
// errno still describes it when we build the message.
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"

namespace dfcouple::io::detail {

/// "dfcouple: cannot write '<path>': <reason from errno>".
[[noreturn]] inline void throw_write_error(const std::filesystem::path& path, int err) {
    const std::string reason = err != 0 ? std::error_code(err, std::generic_category()).message() : "unknown error";
    throw io_error(fmt::format("dfcouple: cannot write '{}': {}", path.string(), reason));
}

class OutFile {
public:
    /// Opens (and truncates) `path`; a missing folder or a directory is an io_error now, not at close.
    explicit OutFile(std::filesystem::path path) : path_(std::move(path)) {
        errno = 0;
        file_ = std::fopen(path_.string().c_str(), "wb");
        if (file_ == nullptr) throw_write_error(path_, errno);
        (void)std::setvbuf(file_, nullptr, _IONBF, 0);  // we buffer; see the top of the file
    }

    OutFile(const OutFile&) = delete;
    OutFile& operator=(const OutFile&) = delete;
    OutFile(OutFile&& other) noexcept
        : path_(std::move(other.path_)),
          file_(std::exchange(other.file_, nullptr)),
          buf_(std::move(other.buf_)),
          failed_(other.failed_) {}
    OutFile& operator=(OutFile&& other) noexcept {
        if (this != &other) {
            (void)close_quietly();
            path_ = std::move(other.path_);
            file_ = std::exchange(other.file_, nullptr);
            buf_ = std::move(other.buf_);
            failed_ = other.failed_;
        }
        return *this;
    }
    /// Never throws: a failure here is lost, so callers that care call close() first.
    ~OutFile() { (void)close_quietly(); }

    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    [[nodiscard]] bool is_open() const noexcept { return file_ != nullptr; }

    template <class... T>
    void print(fmt::format_string<T...> format, T&&... args) {
        require_open();
        fmt::format_to(fmt::appender(buf_), format, std::forward<T>(args)...);
        if (buf_.size() >= flush_at) flush();
    }

    void write(std::string_view text) {
        require_open();
        buf_.append(text.data(), text.data() + text.size());
        if (buf_.size() >= flush_at) flush();
    }

    /// A real that reads back bit-identical: fmt's shortest round-trip form (what
    /// `{:.17g}` guarantees, without its noise: 0.001, not 0.0010000000000000000).
    /// Every NaN is written "nan" (fmt would write "-nan" for a negative one).
    void real(double x) {
        if (std::isnan(x))
            write("nan");
        else
            print("{}", x);
    }

    /// Hands the buffer to the OS; a short write closes the file and throws.
    void flush() {
        require_open();
        if (buf_.size() == 0) return;
        errno = 0;
        const std::size_t n = std::fwrite(buf_.data(), 1, buf_.size(), file_);
        if (n != buf_.size()) fail(errno);
        buf_.clear();
    }

    /// Flushes and closes; throws io_error if either fails (close reports late errors, e.g. NFS).
    void close() {
        flush();
        std::FILE* f = std::exchange(file_, nullptr);
        errno = 0;
        if (std::fclose(f) != 0) {
            failed_ = true;
            throw_write_error(path_, errno);
        }
    }

    /// Flushes and closes without throwing; false if data may be lost. Nothing
    /// to do (and true) when already closed, including after a reported failure.
    [[nodiscard]] bool close_quietly() noexcept {
        if (file_ == nullptr) return true;
        bool ok = buf_.size() == 0 || std::fwrite(buf_.data(), 1, buf_.size(), file_) == buf_.size();
        buf_.clear();
        ok = std::fclose(std::exchange(file_, nullptr)) == 0 && ok;
        failed_ = failed_ || !ok;
        return ok;
    }

private:
    static constexpr std::size_t flush_at = std::size_t{1} << 16;

    void require_open() const {
        if (file_ != nullptr) return;
        throw state_error(
            fmt::format("dfcouple: '{}' is closed{}", path_.string(), failed_ ? " after a failed write" : ""));
    }

    [[noreturn]] void fail(int err) {
        // Close first so that the destructor does not retry the write; keep errno from the failure.
        (void)std::fclose(std::exchange(file_, nullptr));
        buf_.clear();
        failed_ = true;
        throw_write_error(path_, err);
    }

    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
    fmt::memory_buffer buf_;
    bool failed_ = false;
};

}  // namespace dfcouple::io::detail
