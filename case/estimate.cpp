#include "case/estimate.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "case/dem_setup.hpp"
#include "case/fluid_plan.hpp"
#include "case/grain_sizes.hpp"
#include "common/errors.hpp"
#include "common/math_constants.hpp"

namespace runout {

namespace {
// 2-D random close packing of polydisperse discs, ~0.82 (Berryman 1983, PRA 27, 1053): the deposited column's
// solid fraction is a little below it.
constexpr double kPackingFraction = 0.8;
// The rates of docs/PERFORMANCE.md, one core: LAMMPS pair_style granular 5.45 M atom-steps/s (paper column,
// `runout bench dem`, 1 rank); the fluid step inside a coupled run 70-77 M node-updates/s (its "coupled
// fluid" row: the bare kernel's 180-251 M/s is not reached there), and the mapping and force exchange add
// 0.26 of the fluid time (same page), so ~56 M node-updates per second of run time. Preparation is ~30 % of a
// dry run (same page).
constexpr double kDemAtomStepsPerS = 5.45e6;
constexpr double kFluidNodeUpdatesPerS = 56e6;
constexpr double kPreparationShare = 0.3;
// lbmcore's solver (lbmcore/src/solver.cpp): 9 populations x 2 grids (A/B streaming) per cell, plus the
// solid index (int32) and the per-cell force pair (2 doubles) the coupling uses; the PSM's per-cell
// coverage is not counted (it scales with the grains' cells, not the tank's).
constexpr double kPopulations = 9.0, kGrids = 2.0, kPerCellExtraBytes = 4.0 + 16.0;
// LAMMPS per-atom storage of a granular disc (x, v, f, omega, torque, radius, rmass, tags, neighbour lists
// and contact histories): ~1 KB is generous.
constexpr double kBytesPerGrain = 1024.0;
// The paper's tank (case/fluid_plan.cpp).

std::string sci(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}
std::string gib(double bytes) { return sci(bytes / (1024.0 * 1024.0 * 1024.0)) + " GiB"; }
}  // namespace

RunEstimate estimate_run(const CaseSpec& spec) {
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  RunEstimate e;
  const double r = geo.mean_radius;
  e.grains = geo.area / (kPi * r * r) * kPackingFraction;
  double dt_dem = dem.dt;
  double fluid_steps = 0.0;
  if (spec.fluid == Fluid::water) {
    const CaseSpec::Water& w = spec.water;
    const FluidScales f = fluid_scales(spec, geo);  // in doubles: a case too large to plan is still estimated
    e.lattice_cells =
        std::max(1.0, std::round(f.tank_length / w.dx)) * std::max(1.0, std::round(f.tank_height / w.dx));
    const double elem = w.precision == "f32" ? 4.0 : 8.0;
    e.lattice_bytes = e.lattice_cells * (kPopulations * elem * kGrids + kPerCellExtraBytes);
    const double dt_fluid = std::isfinite(f.dt_fluid) ? f.dt_fluid : 0.0;  // grains lighter than water: none
    if (dt_fluid > 0.0) {
      dt_dem = dt_fluid / std::max(1.0, std::ceil(dt_fluid / dem.dt));
      fluid_steps = (w.rest_tau_c + spec.t_end_tau_c) * geo.tau_c / dt_fluid;
    }
  }
  const double collapse_steps = spec.t_end_tau_c * geo.tau_c / dt_dem;
  e.dem_atom_steps = e.grains * collapse_steps / (1.0 - kPreparationShare);
  e.fluid_node_updates = e.lattice_cells * fluid_steps;
  e.memory_bytes = e.lattice_bytes + e.grains * kBytesPerGrain;
  e.core_hours =
      (e.dem_atom_steps / kDemAtomStepsPerS + e.fluid_node_updates / kFluidNodeUpdatesPerS) / 3600.0;
  return e;
}

void check_run_size(const CaseSpec& spec, const RunEstimate& e, double physical_memory) {
  // The field that drives the excess: a column larger than its grain scale allows is volume_cm3's; for the
  // lattice, a dx finer than the grains' default (r_min x scale / 5) is dx's.
  if (e.grains > kMaxGrains)
    throw InputError("volume_cm3", sci(spec.volume_cm3),
                     "gives an estimated " + sci(e.grains) + " grains (column area / mean disc area x " +
                         sci(kPackingFraction) + "), above the limit of " + sci(kMaxGrains) +
                         " (raise grains.scale or lower volume_cm3)");
  if (e.memory_bytes > physical_memory) {
    const double default_dx = spec.grains.r_min * spec.grains.scale / 5.0;
    const bool dx_drives = spec.fluid == Fluid::water && spec.water.dx < default_dx * (1.0 - 1e-9);
    throw InputError(dx_drives ? "water.dx_m" : "volume_cm3",
                     sci(dx_drives ? spec.water.dx : spec.volume_cm3),
                     "needs an estimated " + gib(e.memory_bytes) + " (lattice " + sci(e.lattice_cells) +
                         " cells, " + gib(e.lattice_bytes) + "; " + sci(e.grains) +
                         " grains), above this machine's physical memory " + gib(physical_memory));
  }
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return 1e300;  // unknown: no memory bound
  return static_cast<double>(pages) * static_cast<double>(page);
}

double default_timeout_s(const RunEstimate& e) { return std::max(3600.0, 10.0 * e.core_hours * 3600.0); }

}  // namespace runout
