// The metric catalogue of a collapse run: one table (name, unit, description, and how the value is computed
// from the run's measured state), from which metrics.json is written. docs/METRICS.md defines the metrics
// (a test checks that it names every entry of the table). No LAMMPS here: what a metric needs of the
// coupling fix is copied into FluidRunInfo before the table is evaluated.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "case/case_spec.hpp"
#include "case/dem_setup.hpp"
#include "collapse/collapse_state.hpp"

namespace runout {

/// The coupling as it ran (fix lbm/psm and the fluid plan), read when the collapse is over. Submerged only.
struct FluidRunInfo {
  double tau = 0.0, dx = 0.0, dt = 0.0;  // relaxation time, lattice spacing [m], fluid step [s]
  int nx = 0, ny = 0;                    // cells
  double tank_length = 0.0, tank_height = 0.0;
  int substeps = 0;                        // DEM steps per fluid step
  double max_lattice_velocity_seen = 0.0;  // the fix's largest lattice speed seen
  double umax_lattice_velocity = 0.0;      // lattice velocity of the expected peak speed
  CouplingTimers timers;                   // the coupling's timers at the end of the run
};

/// A finished run: its case, its measured state and what it knows of itself.
struct FinishedRun {
  CaseGeometry geo;
  DemParameters dem;
  const CollapseState* st = nullptr;  // final (angle of attack included)
  bool wet = false;
  bool checkpoints = false;     // checkpoints were on
  bool aoa_from_final = false;  // the angle of attack was measured on the final state
  double dt = 0.0;              // DEM step of the collapse [s]
  double buoyant_share = 1.0;   // 1 - rho_w / rho_s submerged, 1 dry or with water.buoyancy false
  int mpi_ranks = 1;
  long long dem_steps = 0;  // after gate removal
  int checkpoints_written = 0;
  double total_wall_s = 0.0, run_wall_s = 0.0;  // whole run, collapse phase [s]
  std::string stop_reason;                      // "t_end" or "settled"
  FluidRunInfo fluid;                           // submerged only
};

/// Which runs a metric is written for.
enum class MetricScope {
  every_run,
  with_checkpoints,  // only then: a run without checkpoints keeps the metrics it always had
  submerged,
};

/// What several metrics share, computed once from a finished run.
struct MetricInputs {
  const FinishedRun* run = nullptr;
  double E_0 = 0.0, E_0_buoyant = 0.0;  // [J/m]
  // Kinetic energy (translational + rotational) / E_0 over the series: peak, its time, and the area under
  // it against t / tau_c (trapezoids; zero after a settled stop).
  double ke_peak = 0.0, t_ke_peak = 0.0, ke_area = 0.0;
  // Submerged: the densimetric Froude number at the front (peak, its time, time above 0.4), the effective
  // stress at tau_c, the largest lattice speed of the samples, and the coupling's share of the stepping time.
  double froude_peak = 0.0, t_froude_peak = 0.0, froude_above_0_4 = 0.0, effective_stress_tau_c = 0.0;
  double max_sample_lattice_velocity = 0.0;
  double step_s = 0.0, fluid_s = 0.0, mapping_s = 0.0, exchange_s = 0.0;  // collapse stepping wall time
};

/// One entry of the catalogue.
struct MetricDefinition {
  const char* name;
  const char* unit;
  const char* description;
  MetricScope scope;
  nlohmann::json (*value)(const MetricInputs&);
};

/// Every metric a run may write, in one table.
const std::vector<MetricDefinition>& metric_catalogue();

MetricInputs metric_inputs(const FinishedRun& run);

/// metrics.json's object: {name: {"value", "unit", "description"}} for the entries that apply to `run`.
nlohmann::json metrics_json(const FinishedRun& run);

}  // namespace runout
