#pragma once
// Damping policies of the FDM domain: the common ones of core/damping.hpp, applied per
// node and per free component to the out-of-balance force before it accelerates the
// node, with v the node's current (half-step) velocity component. fdm::LocalDamping
// defaults to FLAC's alpha = 0.8.
#include "dfcouple/core/damping.hpp"

namespace dfcouple::fdm {

using dfcouple::DampingPolicy;
using LocalDamping = damping::Local;
using NoDamping = damping::None;

}  // namespace dfcouple::fdm
