// run_collapse: resumes or prepares the column (column.cpp), records the column's origin in the
// provenance, runs the submerged rest and opens the gate, runs the time loop (time_loop.cpp), and writes
// the metrics (the catalogue, metrics.cpp), the series and the profiles.
#include "collapse/collapse_run.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "atom.h"
#include "case/fluid_plan.hpp"
#include "case/velocity_perturbation.hpp"
#include "collapse/checkpoint.hpp"
#include "collapse/collapse_state.hpp"
#include "collapse/metrics.hpp"
#include "collapse/run_support.hpp"
#include "collapse/time_loop.hpp"
#include "common/errors.hpp"
#include "common/run_layout.hpp"
#include "lammps-fix/fix_lbm_psm.h"
#include "lammps.h"

namespace runout {
namespace {

using detail::Clock;
using detail::log_path;
using detail::seconds_since;
using detail::write_file;
using nlohmann::json;

/// What the prepared column brings into the measurement state.
void take_column(const PreparedColumn& column, CollapseState& st) {
  st.deposited = column.deposited;
  st.compaction_steps = column.compaction_steps;
  st.relax_time_s = column.relaxation.time_s;
  st.relax_steps = column.relaxation.steps;
  st.relax_converged = column.relaxation.converged;
  st.relax_final_ke_ratio = column.relaxation.final_ke_ratio;
  st.preparation_wall_s = column.wall_s;
  st.column_cache = to_string(column.cache);
  st.column_key = column.cache_key;
  st.column_entry = column.cache_entry;
}

void record_provenance(json& provenance, const CollapseState& st, LammpsSession& lmp,
                       const CheckpointInfo* resume) {
  provenance["column_cache"] = st.column_cache;
  provenance["column_key"] = st.column_key;
  provenance["column_entry"] = st.column_entry;
  provenance["lammps_version"] = lmp.version();
  provenance["resumed"] = resume != nullptr;
  if (resume) {
    provenance["resumed_from_t_tau_c"] = resume->t_tau_c;
    // Another count than this run's only with --other-ranks (not bit-identical then).
    provenance["resumed_from_mpi_ranks"] = resume->manifest.value("mpi_ranks", 0);
    provenance["resumed_from_omp_threads"] = resume->manifest.value("omp_threads", 0);
  }
}

/// The chaos floor's kick at t = 0 (dem.velocity_perturbation_m_s): every local grain's velocity shifted by
/// its seeded, tag-keyed amount (case/velocity_perturbation.hpp), after E_0 was taken.
void perturb_velocities(const CaseSpec& spec, LammpsSession& lmp) {
  auto* atom = lmp.lammps()->atom;
  for (int i = 0; i < atom->nlocal; ++i)
    for (int c = 0; c < 2; ++c)
      atom->v[i][c] += velocity_kick(spec.seed, atom->tag[i], c, spec.dem.velocity_perturbation_m_s);
}

/// Up to the gate's removal on a prepared column: submerged, the closed tank, the coupling and a coupled
/// rest with the gate closed so that column and water settle together under the grains' weight in water
/// (buoyant, or full with water.buoyancy false; the column was relaxed dry: it is the dry twin's); then the
/// initial state (packing, dimensions, E_0 with the dry weight, the paper's) and the gate removed
/// instantaneously. A column from a file has no gate and no rest: its initial state is the file's.
void open_gate(const CaseSpec& spec, const CaseGeometry& geo, LammpsSession& lmp, int rank, FluidPlan* plan,
               double& dt, bool& first, CollapseState& st) {
  const bool wet = plan != nullptr;
  if (wet) {
    const auto t_rest = Clock::now();
    *plan = submerge_column(spec, lmp, first, &st.rest_steps);
    dt = plan->dt_dem;
    st.rest_wall_s = seconds_since(t_rest);
  }
  const GrainState s0 = lmp.gather();
  const ColumnStats initial = column_stats(s0, geo);
  st.packing_box = initial.packing_box;
  st.packing_bulk = initial.packing_bulk;
  st.column_height = initial.height;
  st.column_length = initial.length;
  st.n_discs = s0.size();
  if (rank == 0) {
    const Energies e0 = energies(s0, nullptr, spec.dem.gravity);
    st.E_0 = e0.potential;
    if (wet) st.rest_ke_norm = (e0.translational + e0.rotational) / st.E_0;
  }
  st.pore_pressure_tau_c = std::numeric_limits<double>::quiet_NaN();
  st.aoa = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(), 0};
  if (wet) {
    const FixLbmPsm::Timers t = fluid_fix(lmp).timers();
    st.timers0 = {t.mapping_s, t.fluid_s, t.exchange_s, t.fluid_steps};
  }
  if (has_gate(spec)) lmp.command(std::string("unfix ") + kGateFix);
  if (spec.dem.velocity_perturbation_m_s > 0.0) perturb_velocities(spec, lmp);
  first = true;  // fixes changed: the next run needs LAMMPS's setup
  st.step0 = lmp.step();
}

/// What the metrics need of the coupling fix once the collapse is over.
FluidRunInfo fluid_run_info(LammpsSession& lmp, const FluidPlan& plan) {
  FixLbmPsm& fix = fluid_fix(lmp);
  const FixLbmPsm::Timers& t = fix.timers();
  FluidRunInfo f;
  f.tau = fix.units().tau();
  f.dx = fix.units().dx();
  f.dt = fix.units().dt();
  f.nx = plan.nx;
  f.ny = plan.ny;
  f.tank_length = plan.tank_length;
  f.tank_height = plan.tank_height;
  f.substeps = fix.substeps();
  f.max_lattice_velocity_seen = fix.max_lattice_velocity_seen();
  f.umax_lattice_velocity = fix.units().max_lattice_velocity();
  f.timers = {t.mapping_s, t.fluid_s, t.exchange_s, t.fluid_steps};
  return f;
}

/// series.csv: one row per sample (docs/METRICS.md).
std::string series_csv(const CollapseState& st, const CaseGeometry& geo, bool wet, double E_0,
                       double E_0_buoyant) {
  std::ostringstream csv;
  csv.precision(10);
  csv << "t_tau_c,t_s,front_m,runout_norm,height_m,height_norm,ke_translational_J,ke_rotational_J,ke_norm,"
         "ke_main_norm,n_main,n_front";
  if (wet)
    csv << ",ke_norm_buoyant,pore_pressure_norm,froude,front_velocity_m_s,front_thickness_m,"
           "front_mixture_density_kg_m3,effective_stress_base_front_Pa,max_lattice_velocity,flow_front_m";
  csv << '\n';
  for (std::size_t k = 0; k < st.series.size(); ++k) {
    const auto& sn = st.series[k];
    csv << sn.t_tau_c << ',' << sn.t_tau_c * geo.tau_c << ',' << sn.front.front_x << ','
        << (sn.front.front_x - geo.L_i) / geo.L_i << ',' << sn.front.height << ','
        << sn.front.height / geo.H_i << ',' << sn.all.translational << ',' << sn.all.rotational << ','
        << (sn.all.translational + sn.all.rotational) / E_0 << ','
        << (sn.main_mass.translational + sn.main_mass.rotational) / E_0 << ',' << sn.n_main << ','
        << sn.front.count;
    if (wet) {
      const WetSample& w = st.wet_series[k];
      csv << ',' << (sn.all.translational + sn.all.rotational) / E_0_buoyant << ',' << w.pore_pressure_norm
          << ',' << w.froude << ',' << w.front_velocity << ',' << w.front_thickness << ','
          << w.front_mixture_density << ',' << w.effective_stress_base_front << ',' << w.max_lattice_velocity
          << ',' << w.flow_front;
    }
    csv << '\n';
  }
  return csv.str();
}

/// profiles.csv: the free-surface profiles at the profile times.
std::string profiles_csv(const CollapseState& st) {
  std::ostringstream prof;
  prof.precision(8);
  prof << "t_tau_c,from_final_state,x_m,h_m\n";
  for (const auto& p : st.profiles)
    for (std::size_t k = 0; k < p.x.size(); ++k)
      prof << p.t_tau_c << ',' << (p.from_final_state ? 1 : 0) << ',' << p.x[k] << ',' << p.h[k] << '\n';
  return prof.str();
}

}  // namespace

nlohmann::json run_collapse(const CaseSpec& spec, const RunOptions& options) {
  const auto t_start = Clock::now();
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const std::filesystem::path out(options.out_dir);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(options.comm, &rank);
  MPI_Comm_size(options.comm, &ranks);
  const bool wet = spec.fluid == Fluid::water;
  // Dry checkpoints on one rank only: read_restart hands the atoms to the ranks by position, not in the
  // order they had, so a resumed multi-rank run would not match the uninterrupted one. A submerged run goes
  // on from the files it has just written at every checkpoint, t = 0 included (time_loop.cpp), resumed or
  // not, so it checkpoints and resumes on several ranks too (on the same number: the atoms' order is the
  // rank count's).
  const double ckpt_interval = spec.output.checkpoint_interval_tau_c;
  const bool checkpoints = ckpt_interval > 0.0 && (ranks == 1 || wet);
  if (ckpt_interval > 0.0 && !checkpoints && rank == 0)
    std::fprintf(
        stderr,
        "runout: output.checkpoint_interval_tau_c is ignored with %d MPI ranks (a dry run's checkpoints are "
        "written on one rank only)\n",
        ranks);
  const CheckpointInfo* resume = options.resume;
  if (resume && ranks > 1 && !wet)
    throw SimulationError("a dry run resumes from a checkpoint on one MPI rank only");
  CollapseState st;  // what the loop carries from sample to sample (rank 0's)
  std::unique_ptr<LammpsSession> session;
  bool first = true;   // the next run needs LAMMPS's setup
  double dt = dem.dt;  // the DEM step of the collapse (a submerged run divides the fluid step)
  FluidPlan plan;
  if (wet) plan = plan_fluid(spec, geo, dem);

  if (resume) {
    // The column, the coupled rest and the collapse up to sample st.k from the checkpoint.
    st = read_checkpoint_state(*resume);
    session = resume_instance(spec, options.comm, *resume, log_path(options.out_dir, run_layout::kLammpsLog),
                              wet ? &plan : nullptr);
    if (session->step() != st.step)
      throw SimulationError("the checkpoint's restart is at step " + std::to_string(session->step()) +
                            ", its measurement state at step " + std::to_string(st.step));
    if (wet) dt = plan.dt_dem;
  } else {
    PreparedColumn column = obtain_column(spec, options.comm, options.out_dir, options.column_cache);
    session = std::move(column.lmp);
    first = column.next_run_needs_setup;
    take_column(column, st);
  }
  if (options.provenance) record_provenance(*options.provenance, st, *session, resume);
  // The grains' weight in water / their weight: 1 - rho_w / rho_s, or 1 dry and with water.buoyancy false.
  const double buoyant_share = driving_gravity(spec) / spec.dem.gravity;
  if (!resume) open_gate(spec, geo, *session, rank, wet ? &plan : nullptr, dt, first, st);

  // Run to t_end or until settled.
  const TimeLoopSetup setup{&spec, &geo, &options, wet ? &plan : nullptr, dt, checkpoints, t_start};
  TimeLoopOutcome loop = run_time_loop(setup, st, session, first);
  if (rank != 0) return json();

  // A settled run is final: profiles and the angle of attack asked for later are its last state.
  const GrainState& s = loop.last_state;
  const Snapshot& last = st.series.back();
  const double profile_dx = spec.output.profile_dx_diameters * geo.mean_diameter;
  for (double tp : spec.output.profile_times_tau_c)
    if (tp > last.t_tau_c + 1e-9 && tp <= spec.t_end_tau_c)
      st.profiles.push_back(surface(s, last.main, profile_dx, tp, true));
  FinishedRun run;
  run.geo = geo;
  run.dem = dem;
  run.st = &st;
  run.wet = wet;
  run.checkpoints = checkpoints;
  if (!st.aoa_done) {
    st.aoa = angle_at(spec, geo, s, last);
    run.aoa_from_final = true;
  }
  run.dt = dt;
  run.buoyant_share = buoyant_share;
  run.mpi_ranks = ranks;
  run.dem_steps = loop.dem_steps;
  run.checkpoints_written = loop.checkpoints_written;
  run.total_wall_s = loop.total_wall_before + seconds_since(t_start);
  run.run_wall_s = loop.run_wall_s;
  run.stop_reason = loop.stop_reason;
  if (wet) run.fluid = fluid_run_info(*session, plan);
  const json metrics = metrics_json(run);

  write_file(out / run_layout::kSeriesFile, series_csv(st, geo, wet, st.E_0, st.E_0 * buoyant_share));
  write_file(out / run_layout::kProfilesFile, profiles_csv(st));
  write_file(out / run_layout::kMetricsFile, metrics.dump(2) + "\n");
  // The run is complete: its checkpoint can only repeat it (and a submerged one is large).
  if (checkpoints || resume || wet) remove_checkpoint(out);
  return metrics;
}

}  // namespace runout
