#pragma once
// A CSV time series of named probes, for any domain or the coupler: the columns
// "step" and "time" (read from a clock), then one column per probe (a name and a
// callable returning a real), one row per sampled record().
//
//   io::History h("out/history.csv", domain, {.every = 10});   // the clock: domain
//   h.add("ke", [&] { return domain.kinetic_energy(); });
//   for (...) { domain.step(dt); h.record(); }                 // a row every 10th call
//   h.record_now();                                            // a row now (e.g. the end state)
//   h.close();
//
// The header is written once, at the first row; a probe added after it is a
// state_error naming the path and the column. Values are written so that they
// read back bit-identical (io::CsvWriter), and every row reaches the OS at once, so
// a run that dies keeps the rows it wrote. The standard probe sets live beside the
// domains: dem/history.hpp, fdm/history.hpp, couple/history.hpp.
#include <concepts>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/io/detail/out_file.hpp"

namespace dfcouple::io {

/// Something that knows its time() and its step_count() (both domains and the coupler).
template <class T>
concept HistoryClock = requires(const T& c) {
    { c.time() } -> std::convertible_to<real>;
    { c.step_count() } -> std::convertible_to<std::size_t>;
};

struct HistoryOptions {
    /// record() writes a row at its 1st, (k+1)-th, (2k+1)-th, ... call (k >= 1).
    std::size_t every = 1;
};

class History {
public:
    /// Clock as two callables: the step count and the time of each row.
    History(std::filesystem::path path, std::function<std::size_t()> step, std::function<real()> time,
            HistoryOptions options = {})
        : path_(std::move(path)), step_(std::move(step)), time_(std::move(time)), opt_(options) {
        if (opt_.every < 1) fail_input(fmt::format("io::History '{}' HistoryOptions.every", path_.string()), opt_.every, "must be >= 1");
        if (!step_ || !time_) fail_input(fmt::format("io::History '{}' clock", path_.string()), "empty", "must be callable");
        detail::OutFile probe(path_);  // an unwritable path is an io_error naming it now, not at the first row
        probe.close();
    }
    /// Clock: an object with time() and step_count(), held by reference.
    template <HistoryClock Clock>
    History(std::filesystem::path path, const Clock& clock, HistoryOptions options = {})
        : History(std::move(path), step_of(clock), [&clock] { return static_cast<real>(clock.time()); }, options) {}

    /// A named probe, evaluated at every row. Names must be non-empty and distinct
    /// (from each other and from "step" and "time").
    History& add(std::string name, std::function<real()> probe) {
        if (csv_)
            throw state_error(fmt::format("dfcouple: io::History '{}': column \"{}\" added after the first row; add "
                                          "every column before recording",
                                          path_.string(), name));
        if (name.empty()) fail_input(fmt::format("io::History '{}' column {}", path_.string(), names_.size() + 2), "\"\"", "needs a name");
        if (!probe) fail_input(fmt::format("io::History '{}' column \"{}\"", path_.string(), name), "empty", "must be callable");
        for (const std::string& n : columns())
            if (n == name)
                throw input_error(fmt::format("dfcouple: io::History '{}': column \"{}\" added twice", path_.string(), name));
        names_.push_back(std::move(name));
        probes_.push_back(std::move(probe));
        return *this;
    }

    /// Counts a call; writes a row when it is the 1st, (k+1)-th, ... (HistoryOptions.every).
    /// Returns whether it wrote one.
    bool record() {
        const bool due = calls_ % opt_.every == 0;
        ++calls_;
        if (due) record_now();
        return due;
    }
    /// Writes a row now, whatever the count of record() calls.
    void record_now() {
        if (!csv_) {
            std::vector<std::string> cols{"step", "time"};
            cols.insert(cols.end(), names_.begin(), names_.end());
            csv_.emplace(path_, std::move(cols));
        }
        row_.assign({static_cast<real>(step_()), time_()});
        for (const auto& probe : probes_) row_.push_back(probe());
        csv_->row(std::span<const real>(row_));
    }
    /// Closes the file; io_error naming the path if anything failed to reach it.
    void close() {
        if (csv_) csv_->close();
    }

    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    /// "step", "time", then the probes' names.
    [[nodiscard]] std::vector<std::string> columns() const {
        std::vector<std::string> cols{"step", "time"};
        cols.insert(cols.end(), names_.begin(), names_.end());
        return cols;
    }
    [[nodiscard]] std::size_t rows() const noexcept { return csv_ ? csv_->rows() : 0; }

private:
    template <class Clock>
    static std::function<std::size_t()> step_of(const Clock& c) {
        return [&c] { return static_cast<std::size_t>(c.step_count()); };
    }

    std::filesystem::path path_;
    std::function<std::size_t()> step_;
    std::function<real()> time_;
    HistoryOptions opt_;
    std::vector<std::string> names_;
    std::vector<std::function<real()>> probes_;
    std::optional<CsvWriter> csv_;
    std::vector<real> row_;
    std::size_t calls_ = 0;
};

/// Adds "<prefix>step" and "<prefix>time" read from `clock` (held by reference); nothing
/// with an empty prefix, where the writer's own step and time are taken to be the clock's.
template <HistoryClock Clock>
History& add_clock_probes(History& h, const Clock& clock, const std::string& prefix) {
    if (prefix.empty()) return h;
    h.add(prefix + "step", [&clock] { return static_cast<real>(clock.step_count()); });
    return h.add(prefix + "time", [&clock] { return static_cast<real>(clock.time()); });
}

}  // namespace dfcouple::io
