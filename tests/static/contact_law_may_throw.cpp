// Must NOT compile: a contact law whose hot function is not noexcept is not a
// dfcouple::ContactModel, and the diagnostic names the requirement.
#include "dfcouple/core/concepts.hpp"

struct LawThatMayThrow {
    struct params {};
    struct state {};
    static dfcouple::ContactForce force(const params&, state&, const dfcouple::ContactKinematics&) { return {}; }
    static double normal_stiffness(const params&, const dfcouple::ContactKinematics&) noexcept { return 1; }
    static void validate(const params&) {}
};

template <dfcouple::ContactModel Law>
void use_law() {}

int main() { use_law<LawThatMayThrow>(); }
