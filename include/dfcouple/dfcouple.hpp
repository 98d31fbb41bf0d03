#pragma once
// dfcouple: header-only coupled discrete-continuum simulation for geomechanics.
// The umbrella header; include single parts (<dfcouple/couple/coupler.hpp>, ...) to
// compile less.
#include "dfcouple/core/concepts.hpp"
#include "dfcouple/core/contact.hpp"
#include "dfcouple/core/error.hpp"
#include "dfcouple/core/geometry.hpp"
#include "dfcouple/core/types.hpp"
#include "dfcouple/couple/coupler.hpp"
#include "dfcouple/couple/interface.hpp"
#include "dfcouple/couple/linear_contact.hpp"
#include "dfcouple/couple/shape.hpp"
#include "dfcouple/couple/slice.hpp"
#include "dfcouple/couple/split.hpp"
#include "dfcouple/couple/stable_step.hpp"
#include "dfcouple/dem/clump.hpp"
#include "dfcouple/dem/domain.hpp"
#include "dfcouple/dem/stiffness.hpp"
#include "dfcouple/fdm/domain.hpp"
#include "dfcouple/fdm/grid_generator.hpp"
#include "dfcouple/fdm/output.hpp"
#include "dfcouple/io/csv.hpp"
#include "dfcouple/io/vtk.hpp"
