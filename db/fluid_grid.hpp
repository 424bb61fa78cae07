// The compact form of a fluid snapshot in the results database (db/SCHEMA.md, `fluid_snapshot_grids`,
// schema version 3): one row per run and snapshot time holding the coarse grid's geometry and its three
// fields as float32 arrays. The long form of version 2 (one row of seven REALs and the 64-character run id
// per block) cost ~125 bytes per block, ~90 % of a database; float32 keeps 7 significant digits (relative
// rounding error <= 2^-24 = 6.0e-8 of each value), more than a plotted velocity field or its vorticity
// needs.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "db/sqlite.hpp"

namespace runout::db {

struct FluidSnapshotPoint;  // db/run_files.hpp, which holds the grids of a run's files

/// One fluid snapshot on its regular grid of block centres x_i = x0 + i dx, y_j = y0 + j dy, the fields
/// row-major with y outer: the value of block (i, j) is field[j * nx + i].
struct FluidSnapshotGrid {
  double t_tau_c = 0.0;
  int nx = 0, ny = 0;
  double x0_m = 0.0, y0_m = 0.0;
  double dx_m = 0.0, dy_m = 0.0;  // 0 for a single column (row): no spacing to tell
  std::vector<float> ux_m_s, uy_m_s, fluid_fraction;
};

/// The grid of the blocks of one snapshot time (every point at the same t_tau_c, any order). The spacing of
/// an axis is its smallest step between distinct coordinates (as report/figures.py read version 2); a block
/// of the grid without a point is stored covered (fluid fraction 0, velocity 0), which is how the figures
/// always drew one. Throws IngestError, naming `shown`, for coordinates off that grid (by more than 1e-3 of
/// the spacing; the CSV's 8 digits are ~1e-5 of it) or a grid more than 4x larger than the points.
FluidSnapshotGrid fluid_grid_from_points(const std::vector<FluidSnapshotPoint>& points,
                                         const std::string& shown);

/// The points of several snapshot times, one grid per time, by ascending time.
std::vector<FluidSnapshotGrid> fluid_grids_from_points(const std::vector<FluidSnapshotPoint>& points,
                                                       const std::string& shown);

/// Inserts one grid as one row of fluid_snapshot_grids (the caller holds the transaction).
void insert_fluid_snapshot(const Connection& connection, const std::string& run_id,
                           const FluidSnapshotGrid& grid);
/// Every fluid snapshot of a run, by ascending time; a field whose length is not nx * ny is a DbError.
std::vector<FluidSnapshotGrid> load_fluid_snapshots(const Connection& connection, const std::string& run_id);

}  // namespace runout::db
