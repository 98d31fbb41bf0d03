// The concepts: conforming types satisfy them, types missing one requirement do not,
// and a foreign solver type conforms through the traits without inheriting anything.
#include <catch2/catch.hpp>

#include <span>
#include <vector>

#include "dfcouple/core/concepts.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/contact/linear_contact.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"

using namespace dfcouple;

namespace {

// A discrete domain whose requirement number `Skip` is missing (0 = none missing).
template <int Skip>
struct MockDem {
    std::size_t wall_count() const requires(Skip != 1) { return 0; }
    void set_wall(std::size_t, const WallKinematics&) requires(Skip != 2) {}
    void compute_forces() requires(Skip != 3) {}
    std::span<const WallContact> wall_contacts(std::size_t) const requires(Skip != 4) { return {}; }
    real wall_stiffness(std::size_t) const requires(Skip != 5) { return 0; }
    void integrate(real) requires(Skip != 6) {}
    real critical_dt() const requires(Skip != 7) { return 1; }
};

template <int Skip>
struct MockFdm {
    std::size_t node_count() const requires(Skip != 1) { return 0; }
    Vec2 node_position(std::size_t) const requires(Skip != 2) { return {}; }
    Vec2 node_velocity(std::size_t) const requires(Skip != 3) { return {}; }
    real node_mass(std::size_t) const requires(Skip != 4) { return 1; }
    void set_coupling_force(std::size_t, const Vec2&) requires(Skip != 5) {}
    void step(real) requires(Skip != 6) {}
    real critical_dt() const requires(Skip != 7) { return 1; }
};

// A wall load of the wrong type does not pass for a span of WallContact.
struct WrongWallLoads : MockDem<4> {
    std::vector<double> wall_contacts(std::size_t) const { return {}; }
};

// A foreign solver with its own vocabulary, adapted by specialising the traits.
struct ForeignDem {
    std::vector<WallKinematics> segments;
    std::vector<std::vector<WallContact>> loads;
    double limit = 1e-3;
};

template <int Skip>
struct MockContact {
    struct params {};
    struct state {};
    static ContactForce force(const params&, state&, const ContactKinematics&) noexcept requires(Skip != 3) {
        return {};
    }
    static real normal_stiffness(const params&, const ContactKinematics&) noexcept requires(Skip != 4) { return 1; }
    static void validate(const params&) requires(Skip != 5) {}
};
struct ContactWithoutParams {
    struct state {};
    static ContactForce force(const int&, state&, const ContactKinematics&) noexcept { return {}; }
};
struct ContactThatMayThrow {  // the hot function must be noexcept
    struct params {};
    struct state {};
    static ContactForce force(const params&, state&, const ContactKinematics&) { return {}; }
    static real normal_stiffness(const params&, const ContactKinematics&) noexcept { return 1; }
    static void validate(const params&) {}
};

// A small plane elastic law written against ConstitutiveModel.
struct PlaneElastic {
    struct params {
        real bulk = 0, shear = 0;
    };
    struct state {};
    static void validate(const params& p) {
        require_positive("PlaneElastic.bulk", p.bulk);
        require_positive("PlaneElastic.shear", p.shear);
    }
    static void update(const params& p, state&, SymTensor& s, const SymTensor& de) noexcept {
        const real ev = de.xx + de.yy + de.zz;
        const real lam = p.bulk - 2 * p.shear / 3;
        s.xx += lam * ev + 2 * p.shear * de.xx;
        s.yy += lam * ev + 2 * p.shear * de.yy;
        s.zz += lam * ev + 2 * p.shear * de.zz;
        s.xy += 2 * p.shear * de.xy;
    }
    static real wave_modulus(const params& p) noexcept { return p.bulk + 4 * p.shear / 3; }
};
template <int Skip>
struct MockConstitutive {
    struct params {};
    struct state {};
    static void update(const params&, state&, SymTensor&, const SymTensor&) noexcept requires(Skip != 3) {}
    static real wave_modulus(const params&) noexcept requires(Skip != 4) { return 1; }
    static void validate(const params&) requires(Skip != 5) {}
};

}  // namespace

template <>
struct dfcouple::discrete_traits<ForeignDem> {
    static std::size_t wall_count(const ForeignDem& d) { return d.segments.size(); }
    static void set_wall(ForeignDem& d, std::size_t w, const WallKinematics& k) { d.segments[w] = k; }
    static void compute_forces(ForeignDem&) {}
    static std::span<const WallContact> wall_contacts(const ForeignDem& d, std::size_t w) { return d.loads[w]; }
    static real wall_stiffness(const ForeignDem&, std::size_t) { return 0; }
    static void integrate(ForeignDem&, real) {}
    static real critical_dt(const ForeignDem& d) { return d.limit; }
};

// --- DiscreteDomain ---------------------------------------------------------
static_assert(DiscreteDomain<MockDem<0>>);
static_assert(DiscreteDomain<testing::DiscWallDomain>);
static_assert(DiscreteDomain<ForeignDem>);
static_assert(!requirement::discrete_counts_walls<MockDem<1>> && !DiscreteDomain<MockDem<1>>);
static_assert(!requirement::discrete_sets_wall<MockDem<2>> && !DiscreteDomain<MockDem<2>>);
static_assert(!requirement::discrete_computes_forces<MockDem<3>> && !DiscreteDomain<MockDem<3>>);
static_assert(!requirement::discrete_reports_wall_contacts<MockDem<4>> && !DiscreteDomain<MockDem<4>>);
static_assert(!requirement::discrete_reports_wall_stiffness<MockDem<5>> && !DiscreteDomain<MockDem<5>>);
static_assert(!requirement::discrete_integrates<MockDem<6>> && !DiscreteDomain<MockDem<6>>);
static_assert(!requirement::discrete_reports_critical_dt<MockDem<7>> && !DiscreteDomain<MockDem<7>>);
static_assert(!DiscreteDomain<WrongWallLoads>);
static_assert(!DiscreteDomain<int>);

// --- ContinuumDomain --------------------------------------------------------
static_assert(ContinuumDomain<MockFdm<0>>);
static_assert(ContinuumDomain<testing::SpringNodes>);
static_assert(!requirement::continuum_counts_nodes<MockFdm<1>> && !ContinuumDomain<MockFdm<1>>);
static_assert(!requirement::continuum_reports_positions<MockFdm<2>> && !ContinuumDomain<MockFdm<2>>);
static_assert(!requirement::continuum_reports_velocities<MockFdm<3>> && !ContinuumDomain<MockFdm<3>>);
static_assert(!requirement::continuum_reports_masses<MockFdm<4>> && !ContinuumDomain<MockFdm<4>>);
static_assert(!requirement::continuum_accepts_coupling_force<MockFdm<5>> && !ContinuumDomain<MockFdm<5>>);
static_assert(!requirement::continuum_steps<MockFdm<6>> && !ContinuumDomain<MockFdm<6>>);
static_assert(!requirement::continuum_reports_critical_dt<MockFdm<7>> && !ContinuumDomain<MockFdm<7>>);

// --- Interface --------------------------------------------------------------
static_assert(Interface<EdgeWallInterface<>, testing::DiscWallDomain, testing::SpringNodes>);
static_assert(Interface<EdgeWallInterface<OmegaSplit, AxisymmetricSlice>, ForeignDem, MockFdm<0>>);
static_assert(!Interface<EdgeWallInterface<>, MockDem<5>, testing::SpringNodes>);  // domain fails
static_assert(!Interface<int, testing::DiscWallDomain, testing::SpringNodes>);
struct InterfaceWithoutLoads {
    std::span<const InterfaceElement> elements() const { return {}; }
    void apply_kinematics(const testing::SpringNodes&, testing::DiscWallDomain&) const {}
};
static_assert(requirement::interface_lists_elements<InterfaceWithoutLoads>);
static_assert(!requirement::interface_maps_loads<InterfaceWithoutLoads, testing::DiscWallDomain, testing::SpringNodes>);
static_assert(!Interface<InterfaceWithoutLoads, testing::DiscWallDomain, testing::SpringNodes>);
// an interface that sends loads by a consistent (interpolating) map is refused
struct ConsistentLoads : EdgeWallInterface<> {
    static constexpr Transfer load_map = Transfer::consistent;
};
static_assert(!requirement::interface_declares_transfers<ConsistentLoads>);
static_assert(!Interface<ConsistentLoads, testing::DiscWallDomain, testing::SpringNodes>);
static_assert(requirement::interface_declares_transfers<EdgeWallInterface<OmegaSplit>>);
static_assert(ShapeFunctionSplit::keeps_power && !OmegaSplit::keeps_power);

// --- ContactModel -----------------------------------------------------------
static_assert(ContactModel<LinearContact>);
static_assert(ContactModel<MockContact<0>>);
static_assert(!requirement::contact_has_params<ContactWithoutParams> && !ContactModel<ContactWithoutParams>);
static_assert(!requirement::contact_computes_force<MockContact<3>> && !ContactModel<MockContact<3>>);
static_assert(!requirement::contact_reports_stiffness<MockContact<4>> && !ContactModel<MockContact<4>>);
static_assert(!requirement::contact_validates_params<MockContact<5>> && !ContactModel<MockContact<5>>);
static_assert(!requirement::contact_computes_force<ContactThatMayThrow> && !ContactModel<ContactThatMayThrow>);

// --- ConstitutiveModel ------------------------------------------------------
static_assert(ConstitutiveModel<PlaneElastic>);
static_assert(ConstitutiveModel<MockConstitutive<0>>);
static_assert(!requirement::constitutive_updates_stress<MockConstitutive<3>> && !ConstitutiveModel<MockConstitutive<3>>);
static_assert(!requirement::constitutive_reports_modulus<MockConstitutive<4>> && !ConstitutiveModel<MockConstitutive<4>>);
static_assert(!requirement::constitutive_validates_params<MockConstitutive<5>> && !ConstitutiveModel<MockConstitutive<5>>);
static_assert(!ConstitutiveModel<LinearContact>);

TEST_CASE("a policy written against ConstitutiveModel is usable through the concept", "[couple][concepts]") {
    // uniaxial strain: sigma_xx = (K + 4G/3) e, sigma_yy = sigma_zz = (K - 2G/3) e
    const PlaneElastic::params p{10e6, 3e6};
    PlaneElastic::validate(p);
    PlaneElastic::state s;
    SymTensor sig;
    PlaneElastic::update(p, s, sig, SymTensor{1e-4, 0, 0, 0});
    CHECK(sig.xx == Approx(PlaneElastic::wave_modulus(p) * 1e-4));
    CHECK(sig.yy == Approx((10e6 - 2e6) * 1e-4));
    CHECK_THROWS_WITH(PlaneElastic::validate({-1, 3e6}), Catch::Contains("PlaneElastic.bulk") && Catch::Contains("-1"));
}

TEST_CASE("linear contact law: Eq. 2 normal force, incremental shear with the Coulomb limit", "[couple][concepts]") {
    const LinearContact::params p{1e6, 5e5, 0.5, 0};
    LinearContact::state s;
    ContactKinematics k;
    k.overlap = 1e-4;
    k.normal = Vec2(0, -1);  // particle above a wall
    k.displacement = Vec2(1e-5, 0);  // the wall moved +x relative to the particle
    const ContactForce f1 = LinearContact::force(p, s, k);
    CHECK(f1.normal == Approx(100.0));
    CHECK(f1.force.y() == Approx(-100.0));  // F^[C] pushes the wall down, away from the particle
    CHECK(f1.force.x() == Approx(-5.0));    // friction on the wall opposes its relative motion
    CHECK_FALSE(f1.sliding);
    k.displacement = Vec2(1e-3, 0);  // a large slip: capped at mu |F_n| = 50 N
    const ContactForce f2 = LinearContact::force(p, s, k);
    CHECK(f2.sliding);
    CHECK(f2.force.x() == Approx(-50.0));
    k.overlap = -1e-6;  // separation clears the history
    CHECK(LinearContact::force(p, s, k).force.norm() == 0.0);
    CHECK(s.shear == 0.0);
    CHECK_THROWS_WITH(LinearContact::validate({-1, 0, 0, 0}), Catch::Contains("LinearContact.kn") && Catch::Contains("-1"));
    CHECK_THROWS_WITH(LinearContact::validate({1, 0, 0, 1.5}), Catch::Contains("LinearContact.damping"));
}
