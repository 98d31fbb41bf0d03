#pragma once
// The VTK writers for ParaView: PolyData (.vtp) for particles and contacts,
// UnstructuredGrid (.vtu) for continuum zones, and the .pvd time series.
#include "dfcouple/io/pvd.hpp"
#include "dfcouple/io/vtk_grid.hpp"
#include "dfcouple/io/vtk_polydata.hpp"
