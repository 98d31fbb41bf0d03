// Must compile: a foreign continuum solver conforms to ContinuumDomain through
// dfcouple::continuum_traits, without inheriting anything or renaming its members.
#include <vector>

#include "dfcouple/core/concepts.hpp"

namespace their {
struct Grid {
    std::vector<dfcouple::Vec2> x, v, f;
    std::vector<double> mass;
    double dt_limit = 1e-4;
    void advance(double) {}
};
}  // namespace their

template <>
struct dfcouple::continuum_traits<their::Grid> {
    static std::size_t node_count(const their::Grid& g) { return g.x.size(); }
    static Vec2 node_position(const their::Grid& g, std::size_t i) { return g.x[i]; }
    static Vec2 node_velocity(const their::Grid& g, std::size_t i) { return g.v[i]; }
    static real node_mass(const their::Grid& g, std::size_t i) { return g.mass[i]; }
    static void set_coupling_force(their::Grid& g, std::size_t i, const Vec2& f) { g.f[i] = f; }
    static void step(their::Grid& g, real dt) { g.advance(dt); }
    static real critical_dt(const their::Grid& g) { return g.dt_limit; }
};

static_assert(dfcouple::ContinuumDomain<their::Grid>);
int main() {}
