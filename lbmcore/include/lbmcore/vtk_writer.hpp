// VTK XML image data (.vti, raw appended Float64, UInt64 headers) that ParaView/VTK read.
#pragma once

#include <string>
#include <vector>

namespace runout::lbm {

class Solver;
class Units;

/// Writes point data on the cell centres: density (lattice), pressure, velocity (3 components), vorticity and
/// solid (1 on bounce-back obstacle cells). With units, pressure [Pa] (excess over the reference density),
/// velocity [m/s], vorticity [1/s] and coordinates [m] are physical; without, all in lattice units with
/// pressure = (rho - 1)/3. Throws IoError naming the path on failure.
void write_vti(const std::string& path, const Solver& solver, const Units* units = nullptr);

/// Reads one named array back from a .vti written by write_vti (this writer's layout only; for tests and
/// tools). Returns the values and sets the grid extents and the number of components.
std::vector<double> read_vti_array(const std::string& path, const std::string& name, int* nx, int* ny,
                                   int* components);

}  // namespace runout::lbm
