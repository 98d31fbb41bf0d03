#pragma once
// The state file section of fdm::Domain: what Domain::save writes, what Domain::restore
// reads, and the checks of a restored state. Owns no state: fdm::StateIO<Domain> is a
// friend of the domain that reads it (save) or fills a copy of it (restore), checks the
// copy and only then moves it in, so a refused file leaves the domain as it was.
//
// Checked as the API would check them (io_error naming the field, the node, zone or
// triangle and the value): the materials (Materials::read: each through the model's
// validate, densities and wave speeds > 0, zone indices in range), the damping, every
// nodal value and stress finite, fixity flags of the two bits only (and u_r fixed on the
// axis in axisymmetry), the constitutive states (Mohr-Coulomb's flags and plastic
// strain), and the values that are derived from the rest and must equal what the domain
// would derive: the lumped and inertial masses, the critical step, the geometry
// coordinates (x0 in small strain), the p-wave speed and the velocity limit. docs/io.md
// lists them.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "dfcouple/core/error.hpp"
#include "dfcouple/core/state.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/boundary.hpp"
#include "dfcouple/fdm/mass_scaling.hpp"
#include "dfcouple/fdm/mesh.hpp"
#include "dfcouple/fdm/node_field.hpp"
#include "dfcouple/fdm/timestep.hpp"

namespace dfcouple::fdm {

template <class D>
struct StateIO {
    static void save(const D& d, StateWriter& w) {
        w.begin_part(D::state_section, D::policy_types(), D::state_version, D::layout());
        w.value(d.node_count());
        w.value(d.zone_count());
        w.vector(d.x0_);
        w.vector(d.mesh_.zones());
        d.mats_.write(w);
        w.value(d.damping_);
        for (const NodeField* nf : {&d.u_, &d.v_, &d.bc_.vp, &d.bc_.fext, &d.fc_}) {
            w.vector(nf->x);
            w.vector(nf->y);
        }
        w.vector(d.gx_);
        w.vector(d.gy_);
        w.vector(d.mass_);
        w.vector(d.inv_mass_);
        w.vector(d.bc_.fixed);
        w.vector(d.stress_);
        w.vector(d.state_);
        w.vector(d.cf_);
        w.value(d.g_);
        for (const real r : {d.cp_, d.critical_dt_, d.physical_critical_dt_, d.velocity_limit_, d.ratio_,
                             d.max_unbalanced_, d.time_, d.mass_scaling_dt_})
            w.value(r);
        w.value(d.steps_);
        w.flag(d.allow_unstable_, "allow_unstable");
        w.flag(d.large_strain_, "large_strain");
        w.flag(d.velocity_limit_set_, "velocity_limit_set");
        w.end_section();
    }

    static void restore(D& self, StateReader& r) {
        const std::filesystem::path& path = r.path();
        static constexpr const char* what[] = {"sizeof(params)", "sizeof(state)", "sizeof(damping)"};
        r.part<state_error>(D::state_section, D::policy_types(), D::state_version, D::layout(), what);
        const auto nn = r.template value<std::size_t>();
        const auto nz = r.template value<std::size_t>();
        if (nn != self.node_count() || nz != self.zone_count())
            throw state_error(fmt::format("dfcouple: fdm::Domain::restore '{}': the file holds {} nodes and {} zones, "
                                          "this domain has {} and {} (restore onto the same mesh)",
                                          path.string(), nn, nz, self.node_count(), self.zone_count()));
        if (r.template vector<Vec2>(nn) != self.x0_ || r.template vector<Quad>(nz) != self.mesh_.zones())
            throw state_error(fmt::format("dfcouple: fdm::Domain::restore '{}': the node positions or zones differ "
                                          "from this domain's mesh (restore onto the same mesh)",
                                          path.string()));
        D d = self;  // read into a copy: self stays as it was if the file is bad
        d.mats_.read(r, nz);
        d.damping_ = r.template value<typename D::damping_type>();
        for (NodeField* nf : {&d.u_, &d.v_, &d.bc_.vp, &d.bc_.fext, &d.fc_}) {
            nf->x = r.template vector<real>(nn);
            nf->y = r.template vector<real>(nn);
        }
        d.gx_ = r.template vector<real>(nn);
        d.gy_ = r.template vector<real>(nn);
        d.mass_ = r.template vector<real>(nn);
        d.inv_mass_ = r.template vector<real>(nn);
        d.bc_.fixed = r.template vector<unsigned char>(nn);
        d.stress_ = r.template vector<SymTensor>(4 * nz);
        d.state_ = r.template vector<typename D::state>(4 * nz);
        d.cf_ = r.template vector<real>(8 * nz);
        d.g_ = r.template value<Vec2>();
        for (real* x : {&d.cp_, &d.critical_dt_, &d.physical_critical_dt_, &d.velocity_limit_, &d.ratio_,
                        &d.max_unbalanced_, &d.time_, &d.mass_scaling_dt_})
            *x = r.template value<real>();
        d.steps_ = r.template value<std::size_t>();
        r.flag(d.allow_unstable_, "allow_unstable");
        r.flag(d.large_strain_, "large_strain");
        r.flag(d.velocity_limit_set_, "velocity_limit_set");
        r.end_section();
        check(d, path);
        self = std::move(d);
    }

private:
    /// "fdm::Domain::restore '<path>': <field> = <value>: <why> (corrupt file)".
    template <class T>
    [[noreturn]] static void fail(const std::filesystem::path& path, std::string_view field, const T& v,
                                  std::string_view why) {
        throw io_error(fmt::format("dfcouple: fdm::Domain::restore '{}': {} = {}: {} (corrupt file)", path.string(),
                                   field, v, why));
    }
    static void finite(const std::filesystem::path& path, std::string_view name, const std::vector<real>& v) {
        for (std::size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i])) fail(path, fmt::format("{}[{}]", name, i), v[i], "must be finite");
    }
    /// A derived value must be the one the domain derives (same build: the same bits).
    static void derived(const std::filesystem::path& path, std::string_view name, real got, real want) {
        if (!(got == want)) fail(path, name, got, fmt::format("must be {} (derived from the mesh and materials)", want));
    }

    static void check(const D& d, const std::filesystem::path& path) {
        const std::size_t nn = d.node_count(), nz = d.zone_count();
        try {
            d.damping_.validate();
        } catch (const input_error& e) {
            throw io_error(fmt::format("dfcouple: fdm::Domain::restore '{}': the damping: {} (corrupt file)",
                                       path.string(), e.what()));
        }
        const std::pair<const char*, const NodeField*> fields[] = {{"displacement", &d.u_},
                                                                   {"velocity", &d.v_},
                                                                   {"prescribed velocity", &d.bc_.vp},
                                                                   {"external force", &d.bc_.fext},
                                                                   {"coupling force", &d.fc_}};
        for (const auto& [name, f] : fields) {
            finite(path, fmt::format("node {} x", name), f->x);
            finite(path, fmt::format("node {} y", name), f->y);
        }
        finite(path, "node geometry x", d.gx_);
        finite(path, "node geometry y", d.gy_);
        finite(path, "zone corner force", d.cf_);
        if (!d.large_strain_)  // small strain: the geometry is the initial one
            for (std::size_t i = 0; i < nn; ++i) {
                derived(path, fmt::format("node geometry x[{}] (small strain)", i), d.gx_[i], d.x0_[i].x());
                derived(path, fmt::format("node geometry y[{}] (small strain)", i), d.gy_[i], d.x0_[i].y());
            }
        for (std::size_t i = 0; i < nn; ++i) {
            const unsigned f = d.bc_.fixed[i];
            if (f > 3) fail(path, fmt::format("node fixity[{}]", i), f, "must be 0..3 (bit 0: x, bit 1: y)");
        }
        if constexpr (D::geometry_type::axisymmetric) {
            auto bc = d.bc_;  // released in full, a node keeps u_r fixed when it is on the axis
            for (std::size_t i = 0; i < nn; ++i) {
                bc.release(d.x0_, i, Fix::xy);
                if (bc.is_fixed(i, 0) && (d.bc_.fixed[i] & 1U) == 0)
                    fail(path, fmt::format("node fixity[{}]", i), unsigned{d.bc_.fixed[i]},
                         "must fix x (u_r = 0: the node is on the axis)");
            }
        }
        for (std::size_t k = 0; k < 4 * nz; ++k) {
            const SymTensor& s = d.stress_[k];
            if (!(std::isfinite(s.xx) && std::isfinite(s.yy) && std::isfinite(s.zz) && std::isfinite(s.xy)))
                fail(path, fmt::format("stress of zone {} triangle {}", k / 4, k % 4),
                     fmt::format("({}, {}, {}, {})", s.xx, s.yy, s.zz, s.xy), "must be finite");
            check_state(path, k, d.state_[k]);
        }
        if (!(std::isfinite(d.g_.x()) && std::isfinite(d.g_.y())))
            fail(path, "gravity", fmt::format("({}, {})", d.g_.x(), d.g_.y()), "must be finite");
        // derived values: the masses of the zones' materials, the inertial masses (scaled
        // with mass scaling), the critical step, the p-wave speed and the velocity limit
        const auto m = lumped_masses<typename D::geometry_type>(d.mesh_, d.x0_,
                                                                [&d](std::size_t z) { return d.mats_.density_of_zone(z); });
        for (std::size_t i = 0; i < nn; ++i) derived(path, fmt::format("node mass[{}]", i), d.mass_[i], m[i]);
        if (!(std::isfinite(d.mass_scaling_dt_) && d.mass_scaling_dt_ >= 0))
            fail(path, "the mass scaling step", d.mass_scaling_dt_, "must be finite and >= 0");
        std::vector<real> inertial = d.mass_;
        if (d.mass_scaling_dt_ > 0) {
            real amplification = 1;  // as Domain::enable_mass_scaling
            if constexpr (requires { real(d.damping_.alpha); }) amplification += d.damping_.alpha;
            inertial = scaled_masses<typename D::geometry_type>(
                d.mesh_, d.x0_, [&d](std::size_t z) { return d.mats_.modulus_of_zone(z); }, d.mass_scaling_dt_,
                amplification);
        }
        for (std::size_t i = 0; i < nn; ++i)
            derived(path, fmt::format("node inverse inertial mass[{}]", i), d.inv_mass_[i], 1 / inertial[i]);
        const real dt = fdm::critical_dt(d.mesh_, d.x0_, d.mats_);
        derived(path, "the physical critical step", d.physical_critical_dt_, dt);
        derived(path, "the critical step", d.critical_dt_, d.mass_scaling_dt_ > 0 ? d.mass_scaling_dt_ : dt);
        // the p-wave speed is of the materials when they were last assigned (a material
        // added since, on no zone yet, does not count): one of them, at least each zone's
        bool one = false;
        for (std::size_t k = 0; k < d.mats_.count(); ++k) one = one || d.cp_ == d.mats_.wave_speed(k);
        if (!one) fail(path, "the p-wave speed", d.cp_, "must be the wave speed of one of the materials");
        for (std::size_t z = 0; z < nz; ++z)
            if (!(d.cp_ >= d.mats_.wave_speed(d.mats_.of_zone(z))))
                fail(path, "the p-wave speed", d.cp_,
                     fmt::format("must be >= {} (the wave speed of zone {})", d.mats_.wave_speed(d.mats_.of_zone(z)), z));
        if (!d.velocity_limit_set_)
            derived(path, "the velocity limit", d.velocity_limit_, d.cp_);
        else if (!(std::isfinite(d.velocity_limit_) && d.velocity_limit_ > 0))
            fail(path, "the velocity limit", d.velocity_limit_, "must be finite and > 0");
        for (const auto& [name, v] : {std::pair<const char*, real>{"the unbalanced-force ratio", d.ratio_},
                                      std::pair<const char*, real>{"the largest unbalanced force", d.max_unbalanced_},
                                      std::pair<const char*, real>{"time", d.time_}})
            if (!(std::isfinite(v) && v >= 0)) fail(path, name, v, "must be finite and >= 0");
    }

    /// A constitutive state: the known members of the models' states (Mohr-Coulomb's
    /// yield flags and accumulated plastic shear strain).
    template <class S>
    static void check_state(const std::filesystem::path& path, std::size_t k, const S& s) {
        if constexpr (requires { unsigned(s.flags); })
            if (unsigned(s.flags) > 15)
                fail(path, fmt::format("yield flags of zone {} triangle {}", k / 4, k % 4), unsigned(s.flags),
                     "must be 0..15 (shear and tension, now and past)");
        if constexpr (requires { real(s.plastic_shear); })
            if (!(std::isfinite(s.plastic_shear) && s.plastic_shear >= 0))
                fail(path, fmt::format("plastic shear strain of zone {} triangle {}", k / 4, k % 4), s.plastic_shear,
                     "must be finite and >= 0");
        if constexpr (requires { s.spare[0]; })
            for (const auto b : s.spare)
                if (b != 0)
                    fail(path, fmt::format("spare byte of zone {} triangle {}", k / 4, k % 4), unsigned(b), "must be 0");
        (void)path;
        (void)k;
        (void)s;
    }
};

}  // namespace dfcouple::fdm
