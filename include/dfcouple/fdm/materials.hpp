#pragma once
// The materials of fdm::Domain: several parameter sets of its constitutive policy,
// a density per material, and the material index of every zone (material 0, the
// constructor's, everywhere until zones are assigned another). Owns those three
// arrays and their checks; reads zone centroids it is handed; writes its part of a
// state file. The domain derives its masses, critical step and p-wave speeds from it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/core/state.hpp"

namespace dfcouple::fdm {

template <class Constitutive>
class Materials {
public:
    using params = typename Constitutive::params;

    /// The largest material count (indices are 32-bit per zone, and a state file with a
    /// larger count is corrupt).
    static constexpr std::size_t max_count = std::size_t{1} << 16;

    Materials() = default;
    /// Material 0 (p: checked by Constitutive::validate, density > 0) on all `zones`.
    Materials(const params& p, real density, std::size_t zones) : zone_(zones, 0) {
        Constitutive::validate(p);
        require_positive("fdm::Domain density", density);
        check_wave_speed(p, density, "fdm::Domain p-wave speed sqrt(wave_modulus / density)");
        params_.push_back(p);
        rho_.push_back(density);
    }

    /// Adds a material; returns its index.
    std::size_t add(const params& p, real density) {
        const std::size_t m = params_.size();
        if (m + 1 > max_count) fail_input("fdm material count", m + 1, fmt::format("must be <= {}", max_count));
        Constitutive::validate(p);
        require_positive(fmt::format("fdm material {} density", m), density);
        check_wave_speed(p, density, fmt::format("fdm material {} p-wave speed sqrt(wave_modulus / density)", m));
        params_.push_back(p);
        rho_.push_back(density);
        return m;
    }

    /// Gives zone z material m (input_error naming the index when it is not one).
    void assign(std::size_t z, std::size_t m) {
        require_index("fdm zone", z, zone_.size());
        check_index(m);
        zone_[z] = static_cast<std::uint32_t>(m);
    }
    void check_index(std::size_t m) const {
        if (m >= params_.size())
            fail_input("fdm material index", m,
                       fmt::format("must be < {} (the material count; add_material() first)", params_.size()));
    }

    [[nodiscard]] std::size_t count() const noexcept { return params_.size(); }
    [[nodiscard]] const params& material(std::size_t m) const { return params_[m]; }
    [[nodiscard]] real density(std::size_t m) const { return rho_[m]; }
    [[nodiscard]] real wave_speed(std::size_t m) const { return std::sqrt(Constitutive::wave_modulus(params_[m]) / rho_[m]); }
    [[nodiscard]] real max_wave_speed() const {
        real c = 0;
        for (std::size_t m = 0; m < count(); ++m) c = std::max(c, wave_speed(m));
        return c;
    }
    [[nodiscard]] std::size_t of_zone(std::size_t z) const { return zone_[z]; }
    [[nodiscard]] real density_of_zone(std::size_t z) const { return rho_[zone_[z]]; }
    [[nodiscard]] real modulus_of_zone(std::size_t z) const { return Constitutive::wave_modulus(params_[zone_[z]]); }
    [[nodiscard]] const std::vector<params>& all() const noexcept { return params_; }
    [[nodiscard]] const std::vector<std::uint32_t>& zone_index() const noexcept { return zone_; }

    /// The count, the parameter sets, the densities, the zone indices.
    void write(StateWriter& w) const {
        w.value(count());
        w.vector(params_);
        w.vector(rho_);
        w.vector(zone_);
    }
    /// Reads what write() wrote for a domain of nz zones (io_error when the file does not
    /// fit: a count or an index out of range, a material that add() would refuse).
    void read(StateReader& r, std::size_t nz) {
        const auto n = r.template value<std::size_t>();
        if (n == 0 || n > max_count)
            throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}' has {} materials (corrupt file)",
                                       r.path().string(), n));
        params_ = r.template vector<params>(n);
        rho_ = r.template vector<real>(n);
        // each material as add() checks it
        for (std::size_t m = 0; m < n; ++m) try {
                Constitutive::validate(params_[m]);
                require_positive(fmt::format("fdm material {} density", m), rho_[m]);
                check_wave_speed(params_[m], rho_[m], fmt::format("fdm material {} p-wave speed", m));
            } catch (const input_error& e) {
                throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}': material {}: {} (corrupt file)",
                                           r.path().string(), m, e.what()));
            }
        zone_ = r.template vector<std::uint32_t>(nz);
        for (std::size_t z = 0; z < nz; ++z)
            if (zone_[z] >= n)
                throw io_error(fmt::format("dfcouple: fdm::Domain::restore: '{}': zone {} has material {} of {} "
                                           "(corrupt file)",
                                           r.path().string(), z, zone_[z], n));
    }

private:
    static void check_wave_speed(const params& p, real density, const std::string& field) {
        require_positive(field, std::sqrt(Constitutive::wave_modulus(p) / density));
    }
    std::vector<params> params_;
    std::vector<real> rho_;
    std::vector<std::uint32_t> zone_;  // per zone
};

}  // namespace dfcouple::fdm
