#pragma once
// CSV output for histories and tables (stress-settlement curves, profiles,
// per-particle dumps): one header line of column names, then rows of reals.
//
// Rows are checked against the header, values are written so that they read
// back bit-identical, and every failed write is an io_error naming the path.
// The destructor cannot throw, so call close() to learn about a failure at the
// end; a destructor that finds a failure nobody was told about prints one
// warning line to stderr rather than losing it silently.
#include <array>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/detail/out_file.hpp"

namespace dfcouple::io {

class CsvWriter {
public:
    /// each_row: every row reaches the OS at once (a history you can `tail -f`,
    /// kept if the run dies, a failure seen by that row()). buffered: 64 KiB at
    /// a time, for large dumps; failures surface at a later row(), flush() or close().
    enum class Flush { each_row, buffered };

    /// Opens (truncates) `path` and writes the header. Column names must be
    /// non-empty and distinct; names with a comma, quote or line break are quoted (RFC 4180).
    CsvWriter(std::filesystem::path path, std::vector<std::string> columns, Flush flush = Flush::each_row)
        : columns_(std::move(columns)), flush_(flush), file_(check_columns(path, columns_)) {
        for (std::size_t i = 0; i < columns_.size(); ++i) {
            if (i > 0) file_.write(",");
            write_name(columns_[i]);
        }
        end_line();
    }

    CsvWriter(CsvWriter&&) noexcept = default;
    CsvWriter& operator=(CsvWriter&&) noexcept = default;
    ~CsvWriter() {
        if (!file_.close_quietly())
            std::fprintf(stderr, "dfcouple: warning: CsvWriter lost data for '%s' (call close() to get the error)\n",
                         file_.path().string().c_str());
    }

    /// One row; its length must equal the number of columns.
    void row(std::span<const real> values) {
        if (values.size() != columns_.size())
            throw input_error(fmt::format("dfcouple: CSV row {} of '{}' has {} values, expected {} (one per column)",
                                          rows_ + 1, file_.path().string(), values.size(), columns_.size()));
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (i > 0) file_.write(",");
            file_.real(values[i]);
        }
        end_line();
        ++rows_;
    }
    void row(std::initializer_list<real> values) { row(std::span<const real>(values.begin(), values.size())); }
    /// row(t, x, y): any numbers, converted to real (integers beyond 2^53 lose digits).
    template <class... T>
    requires(sizeof...(T) > 0 && (std::is_arithmetic_v<T> && ...)) void row(T... values) {
        const std::array<real, sizeof...(T)> a{static_cast<real>(values)...};
        row(std::span<const real>(a));
    }

    /// Hands buffered rows to the OS (only needed with Flush::buffered).
    void flush() { file_.flush(); }
    /// Flushes and closes; throws io_error on failure. Further rows are a state_error.
    void close() { file_.close(); }

    [[nodiscard]] const std::filesystem::path& path() const noexcept { return file_.path(); }
    [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
    [[nodiscard]] std::size_t rows() const noexcept { return rows_; }

private:
    // Runs before the file is opened, so a bad header never truncates an existing file.
    static std::filesystem::path check_columns(const std::filesystem::path& path,
                                               const std::vector<std::string>& columns) {
        if (columns.empty())
            throw input_error(fmt::format("dfcouple: CSV '{}': the column list is empty", path.string()));
        for (std::size_t i = 0; i < columns.size(); ++i) {
            if (columns[i].empty())
                throw input_error(fmt::format("dfcouple: CSV '{}': column {} has an empty name", path.string(), i));
            for (std::size_t j = 0; j < i; ++j)
                if (columns[j] == columns[i])
                    throw input_error(fmt::format("dfcouple: CSV '{}': column '{}' appears twice (columns {} and {})",
                                                  path.string(), columns[i], j, i));
        }
        return path;
    }

    void write_name(const std::string& name) {
        if (name.find_first_of(",\"\r\n") == std::string::npos) {
            file_.write(name);
            return;
        }
        file_.write("\"");
        for (const char c : name) file_.write(c == '"' ? std::string_view("\"\"") : std::string_view(&c, 1));
        file_.write("\"");
    }

    void end_line() {
        file_.write("\n");
        if (flush_ == Flush::each_row) file_.flush();
    }

    std::vector<std::string> columns_;
    Flush flush_;
    detail::OutFile file_;
    std::size_t rows_ = 0;
};

}  // namespace dfcouple::io
