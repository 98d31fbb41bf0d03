// The main job (until the stone column scene lands): the smallest coupled run.
// A disc dropped onto a wall whose two end nodes hang on springs: the discrete side
// is dfcouple::testing::DiscWallDomain, the continuum side dfcouple::testing::SpringNodes,
// coupled through an EdgeWallInterface. It prints the settlement against the static
// solution and the interface balances, and writes a CSV history.
//
//   dfcouple_main [substeps=1] [out.csv]
#include <cstdio>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "dfcouple/dfcouple.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/testing/balance.hpp"
#include "dfcouple/testing/disc_wall.hpp"
#include "dfcouple/testing/spring_nodes.hpp"

int main(int argc, char** argv) try {
    using namespace dfcouple;
    // 1. Pick the policies: linear contact (inside DiscWallDomain), shape-function split, plane.
    using Interface = EdgeWallInterface<ShapeFunctionSplit, PlaneSlice>;
    const int substeps = argc > 1 ? std::atoi(argv[1]) : 1;
    const std::string csv_path = argc > 2 ? argv[2] : "main_history.csv";

    // 2. The scene: a 1 kg disc (r = 10 mm) falls 2 mm onto a 0.1 m wall whose nodes
    //    (10 kg each) hang on 1e4 N/m springs; contact kn = 1e4 N/m with 10 % damping,
    //    local damping 0.8 on the nodes.
    const double g = 9.81, m = 1, M = 10, K = 1e4, kn = 1e4, r = 0.01;
    testing::DiscWallDomain dem(LinearContact::params{kn, 5e3, 0.5, 0.1}, Vec2(0, -g));
    testing::SpringNodes fdm;
    fdm.set_local_damping(0.8);  // quasi-static: FLAC's default local damping on the nodes
    fdm.add_node(Vec2(-0.05, 0), M, Vec2(K, K));
    fdm.add_node(Vec2(0.05, 0), M, Vec2(K, K));
    dem.add_wall(Vec2(-0.05, 0), Vec2(0.05, 0));
    dem.add_disc(Vec2(0, r + 0.002), r, m);
    Interface iface;
    iface.add(0, 1, 0);

    // 3. The coupler and its stable step.
    Coupler cpl(dem, fdm, iface, CouplerOptions{substeps});
    const double dt = 0.5 * cpl.stable_step().window;
    fmt::print("dfcouple main: disc on a spring-supported wall, substeps {}, dt {:.4g} s\n", substeps, dt);

    // 4. The visible loop, with a CSV history.
    io::CsvWriter csv(csv_path, {"t", "disc_y", "node_y", "interface_fy"});
    const long steps = std::lround(3.0 / dt);
    for (long k = 0; k < steps; ++k) {
        cpl.step(dt);
        if (k % 10 == 0) {
            const double fy = cpl.last_exchange().continuum_impulse.y() / dt;
            csv.row({cpl.time(), dem.position(0).y(), fdm.node_position(0).y(), fy});
        }
    }
    csv.close();

    // 5. The balance report: settled load vs weight, node settlement vs m g / 2K.
    iface.apply_kinematics(fdm, dem);
    dem.compute_forces();
    const auto loads = testing::interface_loads(iface, dem, fdm);
    Vec2 total = Vec2::Zero();
    for (const auto& p : loads.nodal) total += p.force;
    const double settle = -fdm.node_position(0).y(), settle_exact = m * g / (2 * K);
    fmt::print("interface load {:.6f} N (weight {:.6f} N), node settlement {:.6e} m (static {:.6e} m, error {:.2e})\n",
               -total.y(), m * g, settle, settle_exact, std::abs(settle / settle_exact - 1));
    fmt::print("balances: force {:.1e}, moment {:.1e}, power {:.1e}; history in {}\n",
               testing::force_residual(loads.applied, loads.nodal),
               testing::moment_residual(loads.applied, loads.nodal, Vec2(0, 0)),
               testing::power_residual(loads.applied, loads.nodal), csv_path);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}
