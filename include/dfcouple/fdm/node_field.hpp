#pragma once
// fdm::NodeField: a 2D field over the nodes of an FDM domain (displacement, velocity,
// prescribed velocity, loads) as two plain arrays, the structure of arrays the step
// loops read. Owns its two arrays; touches nothing else.
#include <cstddef>
#include <vector>

#include "dfcouple/core/types.hpp"

namespace dfcouple::fdm {

struct NodeField {
    std::vector<real> x, y;
    void assign(std::size_t n) {
        x.assign(n, 0.0);
        y.assign(n, 0.0);
    }
    [[nodiscard]] Vec2 operator[](std::size_t i) const { return {x[i], y[i]}; }
    void add(std::size_t i, const Vec2& f) {
        x[i] += f.x();
        y[i] += f.y();
    }
    [[nodiscard]] std::vector<real>& c(int component) { return component == 0 ? x : y; }
    [[nodiscard]] const std::vector<real>& c(int component) const { return component == 0 ? x : y; }
};

}  // namespace dfcouple::fdm
