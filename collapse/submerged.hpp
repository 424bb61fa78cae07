// The submerged collapse (fluid "water"): the coupling fix of the fluid planned from the case
// (case/fluid_plan.hpp) in a live instance, and the wet measurements (pore pressure on the failure plane,
// densimetric Froude number at the front, effective stress at the base near the front, vortices near the
// front, fluid fields). Definitions in docs/METRICS.md. The dry case never reaches this file.
#pragma once

#include <string>
#include <vector>

#include "case/case_spec.hpp"
#include "case/dem_setup.hpp"
#include "case/fluid_plan.hpp"
#include "collapse/lammps_session.hpp"

namespace runout {

class FixLbmPsm;

/// The coupling fix of a live instance (after plan's fix command was issued).
FixLbmPsm& fluid_fix(LammpsSession& lmp);

/// Wet measurements of one snapshot.
struct WetSample {
  double pore_pressure_norm = 0.0;           // mean excess pore pressure on the failure plane / (gamma_w H_i)
  double froude = 0.0;                       // densimetric Froude number at the front (paper's variant)
  double front_velocity = 0.0;               // mean horizontal grain velocity in the front window [m/s]
  double front_thickness = 0.0;              // mean surface height in the front window [m]
  double front_mixture_density = 0.0;        // phi rho_s + (1 - phi) rho_w in the front window [kg/m^3]
  double effective_stress_base_front = 0.0;  // grain normal force on the base in the window / its length [Pa]
  double max_lattice_velocity = 0.0;
  double flow_front = 0.0;  // [m]: the front of the flow the window is anchored at (flow_front())
};

/// The front of the flow: from the main mass's contact front front_x, the furthest grain edge reached through
/// grains whose left edge lies within `gap` of the front found so far. The sparse leading grains of a
/// submerged flow run out along the base with fewer than measure.front_min_contacts enduring contacts, so the
/// contact front lags them (examples/small_wet.json: by up to 0.04 m, 7 d, at 3-4 tau_c; docs/METRICS.md).
double flow_front(const GrainState& s, const std::vector<bool>& main, double front_x, double gap);

/// What the measurements need of a snapshot: grains (rank 0's gather), the main mass, the front.
struct WetContext {
  const CaseSpec* spec;
  const CaseGeometry* geo;
  double front_window;  // [m]: grains whose right edge is within this of the front
  /// Several MPI ranks: the grains' normal force on the base (fix base) in tag order, as the snapshot's
  /// grains are, from gather_base_normal (rank 0 holds only its own atoms). Null on one rank.
  const std::vector<double>* base_normal = nullptr;
};

/// Collective: each grain's normal force on the base (fix base, column 2 of its per-atom array) in tag
/// order, on rank 0 (empty elsewhere).
std::vector<double> gather_base_normal(LammpsSession& lmp);

/// Collective with several ranks (a no-op on one): what rank 0's measurements of a submerged sample need
/// beyond the grains, the whole lattice (FixLbmPsm::gather_lattice) and the base forces.
void gather_for_wet_measurements(LammpsSession& lmp, std::vector<double>& base_normal);

/// Measures a snapshot. `main` marks the grains of the main mass, front_x the front.
WetSample measure_wet(const WetContext& ctx, LammpsSession& lmp, const GrainState& s,
                      const std::vector<bool>& main, double front_x);

/// Vortices near the front (docs/METRICS.md): connected fluid regions with Q > Q_min, centroid within H_i of
/// the front, area >= pi d_mean^2. Returns their number and the peak fluid speed in them [m/s].
struct Vortices {
  int count = 0;
  double peak_speed = 0.0;
};
Vortices find_vortices(const WetContext& ctx, LammpsSession& lmp, double front_x);

/// The fluid velocity block-averaged onto a coarse grid, for the flow snapshots of the paper's Figures 2, 8
/// and 9 (the database's fluid_snapshots): square blocks of b x b cells, b the smallest that leaves at most
/// `max_blocks` blocks. Each block holds the fluid-weighted mean velocity, sum((1 - B) u) / sum(1 - B) with B
/// the PSM solid fraction, so that covered cells (whose velocity is the grains') do not count, and the
/// fluid fraction sum(1 - B) / cells (0: velocity 0).
struct CoarseFluid {
  int block = 1;                                     // cells per block edge
  double spacing = 0;                                // block edge [m]
  std::vector<double> x, y, ux, uy, fluid_fraction;  // block centres [m], velocity [m/s], [0, 1]
};
CoarseFluid coarse_fluid_velocity(LammpsSession& lmp, std::size_t max_blocks);
/// The block budget of the snapshots a run writes: 10,000 cm^3 at paper scale gives 280 x 56 blocks of
/// 16 x 16 cells (1.6 mm, ~1.1 mean diameters).
inline constexpr std::size_t kSnapshotMaxFluidBlocks = 16000;

/// Writes the fluid fields (.vti, physical units) atomically.
void write_fluid_fields(LammpsSession& lmp, const std::string& path);

}  // namespace runout
