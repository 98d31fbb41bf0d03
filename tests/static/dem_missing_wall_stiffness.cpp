// Must NOT compile: a discrete domain without wall_stiffness() cannot be coupled, and
// the diagnostic names the missing requirement.
#include <span>

#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/testing/spring_nodes.hpp"

struct DemWithoutStiffness {
    std::size_t wall_count() const { return 1; }
    void set_wall(std::size_t, const dfcouple::WallKinematics&) {}
    void compute_forces() {}
    std::span<const dfcouple::WallContact> wall_contacts(std::size_t) const { return {}; }
    void integrate(double) {}
    double critical_dt() const { return 1; }
};

int main() {
    DemWithoutStiffness d;
    dfcouple::testing::SpringNodes c;
    dfcouple::EdgeWallInterface<> i;
    dfcouple::Coupler<DemWithoutStiffness, dfcouple::testing::SpringNodes, dfcouple::EdgeWallInterface<>> coupler(d, c, i);
    coupler.step(1e-3);
}
