#include "collapse/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace runout {
namespace {

using nlohmann::json;
using M = const MetricInputs&;

const CollapseState& st(M m) { return *m.run->st; }
const Snapshot& last(M m) { return st(m).series.back(); }
double L_f(M m) { return last(m).front.front_x; }
double H_f(M m) { return last(m).front.height; }
double measure_s(M m) { return st(m).measure_s; }

/// Peak, time of the peak and area under KE / E_0 against t / tau_c (trapezoids; zero after a settled
/// stop: the series ends there).
void integrate_kinetic_energy(const std::vector<Snapshot>& series, double E_0, MetricInputs& m) {
  for (std::size_t k = 0; k < series.size(); ++k) {
    const double ke = (series[k].all.translational + series[k].all.rotational) / E_0;
    if (ke > m.ke_peak) m.ke_peak = ke, m.t_ke_peak = series[k].t_tau_c;
    if (k > 0) {
      const double ke_prev = (series[k - 1].all.translational + series[k - 1].all.rotational) / E_0;
      m.ke_area += 0.5 * (ke + ke_prev) * (series[k].t_tau_c - series[k - 1].t_tau_c);
    }
  }
}

/// The submerged series: Froude peak and its time, time with Fr_d > 0.4 (between consecutive samples both
/// above), the effective stress at tau_c (NaN when no sample is there), the largest lattice speed sampled.
void summarise_wet_series(const CollapseState& s, MetricInputs& m) {
  m.effective_stress_tau_c = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < s.wet_series.size(); ++k) {
    const double fr = s.wet_series[k].froude;
    if (fr > m.froude_peak) m.froude_peak = fr, m.t_froude_peak = s.series[k].t_tau_c;
    if (k > 0 && fr > 0.4 && s.wet_series[k - 1].froude > 0.4)
      m.froude_above_0_4 += s.series[k].t_tau_c - s.series[k - 1].t_tau_c;
    if (std::abs(s.series[k].t_tau_c - 1.0) < 1e-9)
      m.effective_stress_tau_c = s.wet_series[k].effective_stress_base_front;
    m.max_sample_lattice_velocity =
        std::max(m.max_sample_lattice_velocity, s.wet_series[k].max_lattice_velocity);
  }
}

constexpr MetricScope kAll = MetricScope::every_run;
constexpr MetricScope kCheckpoints = MetricScope::with_checkpoints;
constexpr MetricScope kWet = MetricScope::submerged;

// The catalogue. Values keep their C++ types (integers stay integers in metrics.json).
const std::vector<MetricDefinition> kCatalogue = {
    {"n_discs", "1", "grains in the column", kAll, [](M m) -> json { return st(m).n_discs; }},
    {"n_deposited", "1", "grains deposited before compaction and trimming", kAll,
     [](M m) -> json { return st(m).deposited; }},
    {"packing_fraction", "1", "disc area / (L_i H_i) after relaxation (the bounding box, as the authors)",
     kAll, [](M m) -> json { return st(m).packing_box; }},
    {"packing_fraction_bulk", "1",
     "disc area fraction of the window 3 d_max inside the walls and the top (each disc clipped to it; null "
     "when the column is under 6 d_max tall)",
     kAll, [](M m) -> json { return st(m).packing_bulk; }},
    {"L_i", "m", "initial column length (gate position), sqrt(V / a)", kAll,
     [](M m) -> json { return m.run->geo.L_i; }},
    {"H_i", "m", "initial column height, a L_i", kAll, [](M m) -> json { return m.run->geo.H_i; }},
    {"L_i_measured", "m", "furthest grain edge of the relaxed column", kAll,
     [](M m) -> json { return st(m).column_length; }},
    {"H_i_measured", "m", "highest grain top of the relaxed column", kAll,
     [](M m) -> json { return st(m).column_height; }},
    {"tau_c", "s", "sqrt(H_i / g)", kAll, [](M m) -> json { return m.run->geo.tau_c; }},
    {"E_0", "J/m", "initial potential energy sum m g y (dry weight), per metre of depth", kAll,
     [](M m) -> json { return m.E_0; }},
    {"L_f", "m", "final front: furthest edge of a grain with >= front_min_contacts contacts to the main mass",
     kAll, [](M m) -> json { return L_f(m); }},
    {"H_f", "m", "final height: highest top of such a grain", kAll, [](M m) -> json { return H_f(m); }},
    {"runout_norm", "1", "(L_f - L_i) / L_i", kAll,
     [](M m) -> json { return (L_f(m) - m.run->geo.L_i) / m.run->geo.L_i; }},
    {"height_norm", "1", "H_f / H_i", kAll, [](M m) -> json { return H_f(m) / m.run->geo.H_i; }},
    {"ke_peak_norm", "1", "peak of (translational + rotational KE) / E_0", kAll,
     [](M m) -> json { return m.ke_peak; }},
    {"t_ke_peak_tau_c", "tau_c", "time of the KE peak", kAll, [](M m) -> json { return m.t_ke_peak; }},
    {"ke_total_norm", "tau_c", "area under KE / E_0 against t / tau_c (KE = 0 after a settled stop)", kAll,
     [](M m) -> json { return m.ke_area; }},
    {"aoa_min_deg", "deg", "angle of attack at aoa_time_tau_c, minimum (docs/METRICS.md)", kAll,
     [](M m) -> json { return st(m).aoa.min_deg; }},
    {"aoa_max_deg", "deg", "angle of attack at aoa_time_tau_c, maximum", kAll,
     [](M m) -> json { return st(m).aoa.max_deg; }},
    {"aoa_samples", "1", "profile samples in the angle-of-attack window", kAll,
     [](M m) -> json { return st(m).aoa.samples; }},
    {"aoa_from_final_state", "bool", "true when the run settled before aoa_time_tau_c", kAll,
     [](M m) -> json { return m.run->aoa_from_final; }},
    {"t_end_tau_c_reached", "tau_c", "last simulated time after gate removal", kAll,
     [](M m) -> json { return last(m).t_tau_c; }},
    {"stop_reason", "", "\"t_end\" or \"settled\"", kAll, [](M m) -> json { return m.run->stop_reason; }},
    {"wall_time_s", "s", "wall time of the whole run, deposition included", kAll,
     [](M m) -> json { return m.run->total_wall_s; }},
    {"wall_time_preparation_s", "s", "deposition, compaction and relaxation", kAll,
     [](M m) -> json { return st(m).preparation_wall_s; }},
    {"wall_time_collapse_s", "s", "collapse phase (DEM and measurements)", kAll,
     [](M m) -> json { return m.run->run_wall_s; }},
    {"wall_time_measure_s", "s", "measurements and gathers during the collapse", kAll,
     [](M m) -> json { return measure_s(m); }},
    {"dem_steps", "1", "DEM steps after gate removal", kAll, [](M m) -> json { return m.run->dem_steps; }},
    {"dem_steps_preparation", "1", "DEM steps of compaction + relaxation", kAll,
     [](M m) -> json { return st(m).compaction_steps + st(m).relax_steps; }},
    {"preparation_converged", "bool",
     "the relaxation with friction reached its KE threshold before its time limit", kAll,
     [](M m) -> json { return st(m).relax_converged; }},
    {"relaxation_ke_norm", "1", "KE / E_pot at the end of the relaxation", kAll,
     [](M m) -> json { return st(m).relax_final_ke_ratio; }},
    {"dem_dt", "s", "DEM time step (submerged: the fluid step / substeps)", kAll,
     [](M m) -> json { return m.run->dt; }},
    {"contact_time_min", "s", "contact time of the smallest pair", kAll,
     [](M m) -> json { return m.run->dem.contact_time_min; }},
    {"atom_steps_per_s", "1/s", "DEM throughput of the collapse phase, measurements excluded", kAll,
     [](M m) -> json {
       const double atom_steps = static_cast<double>(m.run->dem_steps) * static_cast<double>(st(m).n_discs);
       return atom_steps / std::max(1e-9, m.run->run_wall_s - measure_s(m));
     }},
    {"mpi_ranks", "1", "MPI ranks of the LAMMPS run", kAll, [](M m) -> json { return m.run->mpi_ranks; }},

    {"checkpoints_written", "1",
     "checkpoints of the collapse written (output.checkpoint_interval_tau_c), by this run and any it "
     "resumed",
     kCheckpoints, [](M m) -> json { return m.run->checkpoints_written; }},
    {"wall_time_checkpoint_s", "s",
     "writing the checkpoints and rebuilding the instance from them (counted in wall_time_collapse_s)",
     kCheckpoints, [](M m) -> json { return st(m).checkpoint_wall_s; }},

    // Submerged: energies with the buoyant weight; KE peak/area as above (the dry-weight ones are the
    // paper's).
    {"E_0_buoyant", "J/m",
     "initial potential energy with the buoyant weight, E_0 (1 - rho_w/rho_s); = E_0 with water.buoyancy "
     "false",
     kWet, [](M m) -> json { return m.E_0_buoyant; }},
    {"ke_peak_norm_buoyant", "1", "peak of KE / E_0_buoyant", kWet,
     [](M m) -> json { return m.ke_peak / m.run->buoyant_share; }},
    {"ke_total_norm_buoyant", "tau_c", "area under KE / E_0_buoyant", kWet,
     [](M m) -> json { return m.ke_area / m.run->buoyant_share; }},
    {"rest_ke_norm", "1", "KE / E_0 at the end of the coupled rest, gate closed", kWet,
     [](M m) -> json { return st(m).rest_ke_norm; }},
    {"pore_pressure_norm_tau_c", "1",
     "mean excess pore pressure on the failure plane from the gate foot (water.failure_plane_deg) at "
     "tau_c, "
     "/ (rho_w g H_i); excess over the lid's mean pressure",
     kWet, [](M m) -> json { return st(m).pore_pressure_tau_c; }},
    {"froude_peak", "1",
     "peak densimetric Froude number at the front, U / sqrt((rho_d / rho_w) g H) (the paper's variant)", kWet,
     [](M m) -> json { return m.froude_peak; }},
    {"t_froude_peak_tau_c", "tau_c", "time of the Froude peak", kWet,
     [](M m) -> json { return m.t_froude_peak; }},
    {"froude_above_0_4_tau_c", "tau_c", "time with Fr_d > 0.4 (hydroplaning, Harbitz 2003)", kWet,
     [](M m) -> json { return m.froude_above_0_4; }},
    {"effective_stress_base_front_tau_c_Pa", "Pa",
     "grains' normal force on the base within 15 d of the front / the window length, at tau_c", kWet,
     [](M m) -> json { return m.effective_stress_tau_c; }},
    {"vortices_front_3tau_c", "1",
     "vortices near the front at 3 tau_c: Q > (g' H_i)/H_i^2 regions of >= pi d^2 within H_i of the "
     "front",
     kWet, [](M m) -> json { return st(m).vortices.count; }},
    {"vortex_peak_speed_3tau_c", "m/s", "peak fluid speed inside those vortices", kWet,
     [](M m) -> json { return st(m).vortices.peak_speed; }},
    {"lbm_tau", "1", "relaxation time", kWet, [](M m) -> json { return m.run->fluid.tau; }},
    {"lbm_dx", "m", "lattice spacing", kWet, [](M m) -> json { return m.run->fluid.dx; }},
    {"lbm_dt", "s", "fluid time step", kWet, [](M m) -> json { return m.run->fluid.dt; }},
    {"lbm_nx", "1", "cells along x", kWet, [](M m) -> json { return m.run->fluid.nx; }},
    {"lbm_ny", "1", "cells along y", kWet, [](M m) -> json { return m.run->fluid.ny; }},
    {"tank_length", "m", "closed tank length (grains' end wall too)", kWet,
     [](M m) -> json { return m.run->fluid.tank_length; }},
    {"tank_height", "m", "closed tank height (lid)", kWet,
     [](M m) -> json { return m.run->fluid.tank_height; }},
    {"substeps", "1", "DEM steps per fluid step", kWet, [](M m) -> json { return m.run->fluid.substeps; }},
    {"max_lattice_velocity", "1",
     "largest lattice speed seen (scans every water.check_interval fluid steps and at the samples)", kWet,
     [](M m) -> json {
       return std::max(m.max_sample_lattice_velocity, m.run->fluid.max_lattice_velocity_seen);
     }},
    {"umax_lattice_velocity", "1", "lattice velocity of the expected peak speed checked at start", kWet,
     [](M m) -> json { return m.run->fluid.umax_lattice_velocity; }},
    {"time_fraction_fluid", "1", "share of the collapse's stepping time in the fluid step", kWet,
     [](M m) -> json { return m.fluid_s / m.step_s; }},
    {"time_fraction_mapping", "1", "share in mapping discs to the lattice", kWet,
     [](M m) -> json { return m.mapping_s / m.step_s; }},
    {"time_fraction_exchange", "1", "share in the force exchange", kWet,
     [](M m) -> json { return m.exchange_s / m.step_s; }},
    {"time_fraction_dem", "1", "share in LAMMPS DEM", kWet,
     [](M m) -> json { return std::max(0.0, m.step_s - m.fluid_s - m.mapping_s - m.exchange_s) / m.step_s; }},
    {"fluid_steps", "1", "fluid steps after gate removal", kWet,
     [](M m) -> json { return m.run->fluid.timers.fluid_steps - st(m).timers0.fluid_steps; }},
    {"wall_time_rest_s", "s", "submerging and the coupled rest before the gate opens", kWet,
     [](M m) -> json { return st(m).rest_wall_s; }},
    {"rest_dem_steps", "1", "DEM steps of the coupled rest", kWet,
     [](M m) -> json { return st(m).rest_steps; }},
};

bool applies(MetricScope scope, const FinishedRun& run) {
  switch (scope) {
    case MetricScope::with_checkpoints:
      return run.checkpoints;
    case MetricScope::submerged:
      return run.wet;
    case MetricScope::every_run:
      break;
  }
  return true;
}

}  // namespace

const std::vector<MetricDefinition>& metric_catalogue() { return kCatalogue; }

MetricInputs metric_inputs(const FinishedRun& run) {
  MetricInputs m;
  m.run = &run;
  const CollapseState& s = *run.st;
  m.E_0 = s.E_0;
  m.E_0_buoyant = m.E_0 * run.buoyant_share;
  integrate_kinetic_energy(s.series, m.E_0, m);
  if (run.wet) {
    summarise_wet_series(s, m);
    const CouplingTimers& t1 = run.fluid.timers;
    m.fluid_s = t1.fluid_s - s.timers0.fluid_s;
    m.mapping_s = t1.mapping_s - s.timers0.mapping_s;
    m.exchange_s = t1.exchange_s - s.timers0.exchange_s;
    m.step_s = std::max(1e-12, run.run_wall_s - s.measure_s);
  }
  return m;
}

json metrics_json(const FinishedRun& run) {
  const MetricInputs inputs = metric_inputs(run);
  json metrics = json::object();
  for (const MetricDefinition& d : kCatalogue)
    if (applies(d.scope, run))
      metrics[d.name] = {{"value", d.value(inputs)}, {"unit", d.unit}, {"description", d.description}};
  return metrics;
}

}  // namespace runout
