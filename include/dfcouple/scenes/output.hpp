#pragma once
// scenes::SceneOutput: the output folder of a coupled scene (scenes/scene.hpp). It owns
// the folder and the files in it; it reads the scene (the two domains, the interface,
// the coupler) through their public API and changes nothing in them, except that its
// construction builds the scene's coupler (the history's clock; so couple() first).
// It holds the scene by reference: the scene must outlive it and not be moved meanwhile.
//
//   scenes::SceneOutput out("run", scene, {.history_every = 10, .vtk_every = 100});
//   out.history().add("settlement", [&] { return -scene.soil().node_displacement(n).y(); });
//   out.record();                                  // the start state (step 0)
//   for (...) { scene.step(dt); out.record(); }    // a row every 10th step, VTK every 100th
//   out.write_vtk();                               // a snapshot now (e.g. the end state)
//   out.close();
//
// The folder (created with its parents if missing) holds
//   history.csv     step, time (the coupler's), the coupler's probes (couple/history.hpp),
//                   then dem_* and fdm_* (dem/history.hpp, fdm/history.hpp), then the
//                   user's probes (add them with history() before the first row);
//   particles.pvd   particles_NNNN.vtp   (dem/output.hpp)
//   contacts.pvd    contacts_NNNN.vtp    (dem/output.hpp, the contact network)
//   zones.pvd       zones_NNNN.vtu       (fdm/output.hpp)
//   interface.pvd   interface_NNNN.vtp   (write_interface_vtp below)
// NNNN is the snapshot's index; all four .pvd files list it at the coupler's time (not
// a domain's own clock: a soil brought to equilibrium alone first has another time),
// so ParaView's time slider walks the four series together.
// Steps are chosen by the coupler's step count, not by the count of record() calls, so
// a record() repeated at one step writes nothing twice. An unwritable folder is an
// io_error naming the path, at construction (not at the first row).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/history.hpp"
#include "dfcouple/dem/history.hpp"
#include "dfcouple/dem/output.hpp"
#include "dfcouple/fdm/history.hpp"
#include "dfcouple/fdm/output.hpp"
#include "dfcouple/io/history.hpp"
#include "dfcouple/io/pvd.hpp"
#include "dfcouple/io/vtk_polydata.hpp"
#include "dfcouple/scenes/scene.hpp"

namespace dfcouple::scenes {

/// The interface walls of a scene as VTK PolyData: one point per interface node, one
/// line cell per interface element (its wall) between its two nodes.
/// Points: where the walls' end points are now, i.e. the nodes' positions at the last
/// exchange (the walls stay there while the continuum steps on; the zones .vtu shows
/// the nodes one continuum step later). Point fields:
///   coupling_force  what the node received in the last exchange (N/m, or N/rad): the
///                   substeps' impulse / dt, as the coupler set it (fdm coupling_force());
///   node            the continuum node's index.
/// Cell fields (the last force pass: with substeps > 1 the last substep's, while the
/// coupling force is the mean over the substeps):
///   contact_force   sum of the wall's contact forces (N, as the DEM counts them);
///   load            the same weighted by the slice (N/m, or N/rad): what the split hands
///                   to the two nodes (with one substep the cells' loads sum to the
///                   points' coupling forces);
///   contact_count   the wall's contacts;  wall  the DEM wall's index.
template <class SceneT>
dem::VtpCounts write_interface_vtp(const SceneT& scene, const std::filesystem::path& path) {
    const auto& iface = scene.interface();
    const auto& dem = scene.dem();
    const std::span<const std::size_t> nodes = iface.nodes();  // sorted, distinct
    const auto point_of = [&](std::size_t node) {
        return static_cast<std::size_t>(std::lower_bound(nodes.begin(), nodes.end(), node) - nodes.begin());
    };
    std::vector<Vec2> x(nodes.size(), Vec2::Zero()), fc(nodes.size());
    std::vector<std::int64_t> node_id(nodes.size());
    for (std::size_t p = 0; p < nodes.size(); ++p) {
        fc[p] = scene.soil().coupling_force(nodes[p]);
        node_id[p] = static_cast<std::int64_t>(nodes[p]);
    }
    const std::span<const InterfaceElement> elements = iface.elements();
    std::vector<io::VtpWriter::Line> lines(elements.size());
    std::vector<Vec2> force(elements.size(), Vec2::Zero()), load(elements.size(), Vec2::Zero());
    std::vector<std::int32_t> count(elements.size());
    std::vector<std::int64_t> wall(elements.size());
    for (std::size_t k = 0; k < elements.size(); ++k) {
        const InterfaceElement& e = elements[k];
        const WallKinematics& w = dem.wall(e.wall);
        lines[k] = {point_of(e.node_a), point_of(e.node_b)};
        // walls of one chain share their end points exactly (both are the node's position)
        x[lines[k][0]] = w.a;
        x[lines[k][1]] = w.b;
        for (const WallContact& c : dem.wall_contacts(e.wall)) {
            force[k] += c.force;
            load[k] += iface.slice().factor(c.point) * c.force;
        }
        count[k] = static_cast<std::int32_t>(dem.wall_contacts(e.wall).size());
        wall[k] = static_cast<std::int64_t>(e.wall);
    }
    io::VtpWriter out(x);
    out.point_vector("coupling_force", fc).point_int("node", node_id);
    out.lines(lines);
    out.cell_vector("contact_force", force).cell_vector("load", load).cell_int("contact_count", count).cell_int("wall", wall);
    out.write(path);
    return {x.size(), lines.size()};
}

struct SceneOutputOptions {
    /// record() writes a history row at every k-th coupled step (step 0 included), k >= 1.
    std::size_t history_every = 1;
    /// record() writes a VTK snapshot at every k-th coupled step; 0: only write_vtk().
    std::size_t vtk_every = 0;
};

template <class SceneT>
class SceneOutput {
public:
    /// What one record() wrote.
    struct Recorded {
        bool row = false;
        bool vtk = false;
    };

    SceneOutput(std::filesystem::path folder, SceneT& scene, SceneOutputOptions options = {})
        : scene_(scene),
          opt_(checked(options)),
          folder_(make_folder(std::move(folder))),
          history_(folder_ / "history.csv", scene.coupler()),
          particles_(folder_ / "particles.pvd"),
          contacts_(folder_ / "contacts.pvd"),
          zones_(folder_ / "zones.pvd"),
          interface_(folder_ / "interface.pvd") {
        add_history_probes(history_, scene_.coupler());  // dfcouple:: (couple/history.hpp)
        dem::add_history_probes(history_, scene_.dem(), "dem_");
        fdm::add_history_probes(history_, scene_.soil(), "fdm_");
    }
    SceneOutput(const SceneOutput&) = delete;
    SceneOutput& operator=(const SceneOutput&) = delete;

    /// The history writer: add probes before the first row (io::History refuses later ones).
    [[nodiscard]] io::History& history() noexcept { return history_; }

    /// The call for the step loop: a history row and a VTK snapshot when the coupler's
    /// step count is due (SceneOutputOptions) and nothing was written at this step yet.
    Recorded record() {
        const std::size_t n = scene_.step_count();
        Recorded r;
        if (n % opt_.history_every == 0 && last_row_ != n) {
            record_row();
            r.row = true;
        }
        if (opt_.vtk_every > 0 && n % opt_.vtk_every == 0 && last_vtk_ != n) {
            write_vtk();
            r.vtk = true;
        }
        return r;
    }

    /// A history row now.
    void record_row() {
        history_.record_now();
        last_row_ = scene_.step_count();
    }

    /// A snapshot now: particles, contacts, zones and interface walls, each the next file
    /// of its series, listed in its .pvd at the coupler's time.
    void write_vtk() {
        const std::size_t i = snapshots_;
        const real t = scene_.time();
        const std::string p = file("particles", i, "vtp"), c = file("contacts", i, "vtp"), z = file("zones", i, "vtu"),
                          w = file("interface", i, "vtp");
        dem::write_particles_vtp(scene_.dem(), folder_ / p);
        dem::write_contacts_vtp(scene_.dem(), folder_ / c);
        fdm::zone_vtu(scene_.soil()).write(folder_ / z);
        write_interface_vtp(scene_, folder_ / w);
        // list a snapshot only once all four files are written, so the .pvd files agree
        particles_.add(t, p);
        contacts_.add(t, c);
        zones_.add(t, z);
        interface_.add(t, w);
        ++snapshots_;
        last_vtk_ = scene_.step_count();
    }

    /// Closes the history; io_error naming the path if a row failed to reach it.
    void close() { history_.close(); }

    [[nodiscard]] const std::filesystem::path& folder() const noexcept { return folder_; }
    [[nodiscard]] const SceneOutputOptions& options() const noexcept { return opt_; }
    [[nodiscard]] std::size_t rows() const noexcept { return history_.rows(); }
    [[nodiscard]] std::size_t snapshots() const noexcept { return snapshots_; }
    /// The .pvd of series "particles", "contacts", "zones" or "interface".
    [[nodiscard]] const io::PvdWriter& series(std::string_view name) const {
        if (name == "particles") return particles_;
        if (name == "contacts") return contacts_;
        if (name == "zones") return zones_;
        if (name == "interface") return interface_;
        throw input_error(fmt::format("dfcouple: scenes::SceneOutput::series(\"{}\"): no such series (particles, "
                                      "contacts, zones, interface)",
                                      name));
    }

private:
    static SceneOutputOptions checked(const SceneOutputOptions& o) {
        if (o.history_every < 1) fail_input("SceneOutputOptions.history_every", o.history_every, "must be >= 1");
        return o;
    }
    static std::filesystem::path make_folder(std::filesystem::path folder) {
        if (folder.empty()) fail_input("scenes::SceneOutput folder", "\"\"", "must name a folder");
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec)
            throw io_error(
                fmt::format("dfcouple: scenes::SceneOutput: cannot create '{}': {}", folder.string(), ec.message()));
        return folder;
    }
    static std::string file(std::string_view stem, std::size_t i, std::string_view ext) {
        return fmt::format("{}_{:04d}.{}", stem, i, ext);
    }

    SceneT& scene_;
    SceneOutputOptions opt_;
    std::filesystem::path folder_;
    io::History history_;
    io::PvdWriter particles_, contacts_, zones_, interface_;
    std::size_t snapshots_ = 0;
    std::optional<std::size_t> last_row_, last_vtk_;
};

}  // namespace dfcouple::scenes
