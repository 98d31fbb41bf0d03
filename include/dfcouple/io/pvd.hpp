#pragma once
// A ParaView collection (.pvd): the time series of a run, one entry per
// written file. Open the .pvd in ParaView and the time slider walks the steps.
//
//   io::PvdWriter series("out/particles.pvd");    // writes an empty collection now
//   ...
//   w.write("out/particles_0007.vtp");
//   series.add(t, "particles_0007.vtp");          // rewrites the whole .pvd
//
// The collection is rewritten on every add(), into a temporary file that then
// replaces the old one, so a run that dies at any moment leaves a valid .pvd
// listing every step written so far. File names are stored as given; ParaView
// resolves relative ones against the .pvd's folder.
#include <cstddef>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/io/detail/out_file.hpp"
#include "dfcouple/io/detail/vtk_xml.hpp"

namespace dfcouple::io {

class PvdWriter {
public:
    struct Entry {
        real time;
        std::string file;
        int part;
    };

    /// Writes an empty collection at once, so that a bad path fails before the run, not after it.
    explicit PvdWriter(std::filesystem::path path) : path_(std::move(path)) { write(); }

    /// Adds a dataset (time, file relative to the .pvd's folder, part for
    /// multi-block steps, e.g. 0 particles and 1 zones) and rewrites the collection.
    void add(real time, std::string relative_file, int part = 0) {
        require_finite("PvdWriter time", time);
        if (relative_file.empty()) throw input_error("dfcouple: PvdWriter file name is empty");
        if (part < 0) fail_input("PvdWriter part", part, "must be >= 0");
        entries_.push_back({time, std::move(relative_file), part});
        try {
            write();
        } catch (...) {
            entries_.pop_back();  // the collection on disc does not have it: neither does entries()
            throw;
        }
    }

    /// Rewrites the whole collection; io_error naming the path on failure.
    void write() const {
        // Write beside the target and rename over it (atomic on POSIX). A
        // device or other non-regular target (e.g. /dev/full) is written in place.
        std::error_code ec;
        const auto status = std::filesystem::status(path_, ec);
        const bool in_place = std::filesystem::exists(status) && !std::filesystem::is_regular_file(status);
        const std::filesystem::path target = in_place ? path_ : std::filesystem::path(path_.string() + ".tmp");

        try {
            detail::OutFile f(target);
            f.write(
                "<?xml version=\"1.0\"?>\n"
                "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                "<Collection>\n");
            for (const Entry& e : entries_) {
                f.write("<DataSet timestep=\"");
                f.real(e.time);
                f.print("\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.part, detail::xml_escape(e.file));
            }
            f.write("</Collection>\n</VTKFile>\n");
            f.close();
        } catch (const io_error&) {
            if (!in_place) std::filesystem::remove(target, ec);  // no half-written leftovers
            throw;
        }

        if (in_place) return;
        std::filesystem::rename(target, path_, ec);
        if (ec)
            throw io_error(fmt::format("dfcouple: cannot write '{}': rename from '{}' failed: {}", path_.string(),
                                       target.string(), ec.message()));
    }

    [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
    [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return entries_; }

private:
    std::filesystem::path path_;
    std::vector<Entry> entries_;
};

}  // namespace dfcouple::io
