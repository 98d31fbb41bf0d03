#pragma once
// What the FDM test files share: the seed's clay, a deterministic random sequence and a
// rectangle grid with its interior nodes moved at random. Header-only, for tests/ alone.
#include <cstddef>
#include <cstdint>

#include "dfcouple/core/types.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"

namespace dfcouple::test {

// Seed clay (continuum.md): E = 4000 kPa, nu = 0.4, rho = 1529 kg/m^3.
inline constexpr fdm::Elastic::params clay{4.0e6, 0.4};
inline constexpr real clay_rho = 1529.0;

// Deterministic uniform numbers in [-1, 1].
struct Lcg {
    std::uint64_t s;
    real next() {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<real>(s >> 11) / static_cast<real>(1ULL << 53) * 2 - 1;
    }
};

// A W x H rectangle of nx x ny zones whose interior nodes are moved at random by up to
// amp times the zone size (amp < 0.25 keeps every zone convex).
inline fdm::Mesh distorted_grid(std::size_t nx, std::size_t ny, real x0, real W, real H, real amp,
                                std::uint64_t seed) {
    const auto xs = fdm::graded_axis(x0, x0 + W, nx), ys = fdm::graded_axis(0, H, ny);
    fdm::Mesh m = fdm::rectangle_grid(xs, ys);
    Lcg r{seed};
    for (std::size_t j = 1; j < ny; ++j)
        for (std::size_t i = 1; i < nx; ++i) {
            const std::size_t n = fdm::grid_node(nx, i, j);
            m.set_node(n, m.node(n) + Vec2(amp * W / nx * r.next(), amp * H / ny * r.next()));
        }
    return m;
}

}  // namespace dfcouple::test
