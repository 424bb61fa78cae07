#include "db/fluid_grid.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "db/blob_codec.hpp"
#include "db/run_files.hpp"

namespace runout::db {

namespace {

/// How far a coordinate may sit from its grid position, as a fraction of the spacing.
constexpr double kOffGridTolerance = 1e-3;
/// A grid may hold at most this many times as many blocks as there are points (missing blocks are covered).
constexpr std::size_t kMaxBlocksPerPoint = 4;

/// (first centre, spacing, count) of the uniform axis behind `values`, the rule report/figures.py applied to
/// version 2's rows: the spacing is the smallest step between distinct values, steps below 1e-9 of the span
/// being rounding noise.
struct Axis {
  double first = 0.0, spacing = 0.0;
  std::size_t count = 1;
};

Axis regular_axis(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  Axis axis;
  axis.first = values.front();
  const double span = values.back() - values.front();
  const double noise = 1e-9 * std::max(span, 1e-12);
  for (std::size_t k = 1; k < values.size(); ++k) {
    const double step = values[k] - values[k - 1];
    if (step > noise && (axis.spacing == 0.0 || step < axis.spacing)) axis.spacing = step;
  }
  if (axis.spacing > 0.0) axis.count = static_cast<std::size_t>(std::llround(span / axis.spacing)) + 1;
  return axis;
}

/// The index of `value` on `axis`, or an IngestError when it lies off the grid.
std::size_t grid_index(const Axis& axis, double value, const char* name, const std::string& shown) {
  if (axis.spacing == 0.0) return 0;
  const double position = (value - axis.first) / axis.spacing;
  const double index = std::nearbyint(position);
  if (std::abs(position - index) > kOffGridTolerance)
    throw IngestError(shown + ": " + name + " = " + std::to_string(value) +
                      " is not on the uniform grid of block centres (first " + std::to_string(axis.first) +
                      ", spacing " + std::to_string(axis.spacing) + ")");
  return static_cast<std::size_t>(index);
}

}  // namespace

FluidSnapshotGrid fluid_grid_from_points(const std::vector<FluidSnapshotPoint>& points,
                                         const std::string& shown) {
  if (points.empty()) throw IngestError(shown + ": a fluid snapshot without blocks");
  std::vector<double> xs, ys;
  for (const FluidSnapshotPoint& p : points) {
    if (p.t_tau_c != points.front().t_tau_c)
      throw IngestError(shown + ": blocks of two times (" + std::to_string(points.front().t_tau_c) + " and " +
                        std::to_string(p.t_tau_c) + ") in one grid");
    xs.push_back(p.x_m);
    ys.push_back(p.y_m);
  }
  const Axis x = regular_axis(xs), y = regular_axis(ys);
  if (x.count * y.count > kMaxBlocksPerPoint * points.size())
    throw IngestError(shown + ": " + std::to_string(points.size()) + " blocks spread over a grid of " +
                      std::to_string(x.count) + " x " + std::to_string(y.count) +
                      " (spacing the smallest step): not a coarse grid");
  FluidSnapshotGrid grid;
  grid.t_tau_c = points.front().t_tau_c;
  grid.nx = static_cast<int>(x.count);
  grid.ny = static_cast<int>(y.count);
  grid.x0_m = x.first;
  grid.y0_m = y.first;
  grid.dx_m = x.spacing;
  grid.dy_m = y.spacing;
  const std::size_t blocks = x.count * y.count;
  grid.ux_m_s.assign(blocks, 0.0f);
  grid.uy_m_s.assign(blocks, 0.0f);
  grid.fluid_fraction.assign(blocks, 0.0f);
  std::vector<bool> seen(blocks, false);
  for (const FluidSnapshotPoint& p : points) {
    const std::size_t k = grid_index(y, p.y_m, "y_m", shown) * x.count + grid_index(x, p.x_m, "x_m", shown);
    if (seen[k])
      throw IngestError(shown + ": two blocks at (" + std::to_string(p.x_m) + ", " + std::to_string(p.y_m) +
                        ") on the grid");
    seen[k] = true;
    // Round to nearest (IEEE 754): relative error <= 2^-24 of each value.
    grid.ux_m_s[k] = static_cast<float>(p.ux_m_s);
    grid.uy_m_s[k] = static_cast<float>(p.uy_m_s);
    grid.fluid_fraction[k] = static_cast<float>(p.fluid_fraction);
  }
  return grid;
}

std::vector<FluidSnapshotGrid> fluid_grids_from_points(const std::vector<FluidSnapshotPoint>& points,
                                                       const std::string& shown) {
  std::map<double, std::vector<FluidSnapshotPoint>> by_time;
  for (const FluidSnapshotPoint& p : points) by_time[p.t_tau_c].push_back(p);
  std::vector<FluidSnapshotGrid> grids;
  for (const auto& [t, at_t] : by_time) grids.push_back(fluid_grid_from_points(at_t, shown));
  return grids;
}

void insert_fluid_snapshot(const Connection& connection, const std::string& run_id,
                           const FluidSnapshotGrid& grid) {
  connection
      .prepare(
          "INSERT INTO fluid_snapshot_grids (run_id, t_tau_c, nx, ny, x0_m, y0_m, dx_m, dy_m, ux_m_s, "
          "uy_m_s, "
          "fluid_fraction) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, run_id)
      .bind(2, grid.t_tau_c)
      .bind(3, grid.nx)
      .bind(4, grid.ny)
      .bind(5, grid.x0_m)
      .bind(6, grid.y0_m)
      .bind(7, grid.dx_m)
      .bind(8, grid.dy_m)
      .bind_blob(9, encode_float32(grid.ux_m_s))
      .bind_blob(10, encode_float32(grid.uy_m_s))
      .bind_blob(11, encode_float32(grid.fluid_fraction))
      .run();
}

std::vector<FluidSnapshotGrid> load_fluid_snapshots(const Connection& connection, const std::string& run_id) {
  Statement s = connection.prepare(
      "SELECT t_tau_c, nx, ny, x0_m, y0_m, dx_m, dy_m, ux_m_s, uy_m_s, fluid_fraction FROM "
      "fluid_snapshot_grids "
      "WHERE run_id = ? ORDER BY t_tau_c");
  s.bind(1, run_id);
  std::vector<FluidSnapshotGrid> grids;
  while (s.step()) {
    FluidSnapshotGrid g;
    g.t_tau_c = s.column_double(0);
    g.nx = static_cast<int>(s.column_int64(1));
    g.ny = static_cast<int>(s.column_int64(2));
    g.x0_m = s.column_double(3);
    g.y0_m = s.column_double(4);
    g.dx_m = s.column_double(5);
    g.dy_m = s.column_double(6);
    const std::string where =
        connection.path() + " fluid_snapshot_grids run " + run_id + " t_tau_c " + std::to_string(g.t_tau_c);
    g.ux_m_s = decode_float32(s.column_blob(7), where);
    g.uy_m_s = decode_float32(s.column_blob(8), where);
    g.fluid_fraction = decode_float32(s.column_blob(9), where);
    const std::size_t blocks = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
    if (g.ux_m_s.size() != blocks || g.uy_m_s.size() != blocks || g.fluid_fraction.size() != blocks)
      throw DbError(where, "read", "a field's length differs from nx * ny = " + std::to_string(blocks));
    grids.push_back(std::move(g));
  }
  return grids;
}

}  // namespace runout::db
