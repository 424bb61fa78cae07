#include "collapse/time_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "collapse/checkpoint.hpp"
#include "collapse/column.hpp"
#include "collapse/submerged.hpp"
#include "common/errors.hpp"
#include "common/run_layout.hpp"
#include "lammps-fix/fix_lbm_psm.h"

namespace runout {
namespace {

using detail::bcast_flag;
using detail::Clock;
using detail::log_path;
using detail::seconds_since;
using detail::write_file;

Snapshot measure_snapshot(const GrainState& s, const CaseSpec& spec, double t_tau_c) {
  Snapshot snap;
  snap.t_tau_c = t_tau_c;
  const auto discs = s.discs();
  const auto graph = measure::build_contacts(discs, spec.measure.contact_gap_tolerance);
  snap.main = measure::main_cluster(graph);
  snap.n_main = static_cast<std::size_t>(std::count(snap.main.begin(), snap.main.end(), true));
  const auto qualifying = measure::qualifying_discs(graph, snap.main, spec.measure.front_min_contacts);
  snap.front = measure::extent(discs, qualifying);
  snap.all = energies(s, nullptr, spec.dem.gravity);
  // The settled test looks at the body of the deposit (the grains that count for the front), not at
  // surface grains still rolling over it with one or two contacts.
  snap.main_mass = energies(s, &qualifying, spec.dem.gravity);
  return snap;
}

/// The flow snapshots behind the paper's Figures 2, 8 and 9, written at each profile time to
/// OUT/snapshots/ (one file per time and kind, so that a resumed run rewrites a time it repeats instead of
/// appending it twice): every grain's position, radius and speed, and for a submerged run the fluid velocity
/// on a coarse grid (coarse_fluid_velocity). The database ingests them (db/SCHEMA.md, grain_snapshots and
/// fluid_snapshots).
void write_grain_snapshot(const GrainState& s, double t_tau_c, const std::filesystem::path& dir) {
  std::ostringstream csv;
  csv.precision(8);
  csv << "t_tau_c,grain,x_m,y_m,r_m,speed_m_s\n";
  for (std::size_t i = 0; i < s.size(); ++i)
    csv << t_tau_c << ',' << s.tag[i] << ',' << s.x[i] << ',' << s.y[i] << ',' << s.r[i] << ','
        << std::hypot(s.vx[i], s.vy[i]) << '\n';
  write_file(dir / run_layout::grain_snapshot_name(t_tau_c), csv.str());
}

/// The state of every grain at an output.grain_states_tau_c time (docs/METRICS.md, "Grain states"), for
/// `runout crosscheck`: position, radius, velocities, spin, the hydrodynamic load the coupling applies over
/// the next DEM sub-steps (0 in a dry run), and the contact counts: grain neighbours and walls (base, left
/// wall) by strict overlap, as the authors' code counts them, and grain neighbours in the main mass with
/// measure.contact_gap_tolerance, as the runout metric counts them (case/crosscheck.hpp).
void write_grain_state(const GrainState& s, const std::vector<bool>& main, double gap_tolerance,
                       double t_tau_c, LammpsSession* wet, const std::filesystem::path& dir) {
  const auto discs = s.discs();
  const measure::ContactGraph strict = measure::build_contacts(discs);
  const measure::ContactGraph near = measure::build_contacts(discs, gap_tolerance);
  std::ostringstream csv;
  csv.precision(10);
  csv << "t_tau_c,grain,x_m,y_m,r_m,vx_m_s,vy_m_s,omega_rad_s,fx_hydro_N_m,fy_hydro_N_m,contacts_grains,"
         "contacts_walls,contacts_main,in_main\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    FixLbmPsm::Load load;
    if (wet) load = fluid_fix(*wet).load_of(s.tag[i]);
    int to_main = 0;
    for (std::size_t k = near.offsets[i]; k < near.offsets[i + 1]; ++k)
      to_main += main[static_cast<std::size_t>(near.neighbours[k])] ? 1 : 0;
    const int walls = (s.y[i] < s.r[i] ? 1 : 0) + (s.x[i] < s.r[i] ? 1 : 0);
    csv << t_tau_c << ',' << s.tag[i] << ',' << s.x[i] << ',' << s.y[i] << ',' << s.r[i] << ',' << s.vx[i]
        << ',' << s.vy[i] << ',' << s.omega[i] << ',' << load.fx << ',' << load.fy << ',' << strict.degree(i)
        << ',' << walls << ',' << (main[i] ? to_main : 0) << ',' << (main[i] ? 1 : 0) << '\n';
  }
  std::filesystem::create_directories(dir);
  write_file(dir / run_layout::grain_state_name(t_tau_c), csv.str());
}

void write_fluid_snapshot(LammpsSession& lmp, double t_tau_c, const std::filesystem::path& dir) {
  const CoarseFluid f = coarse_fluid_velocity(lmp, kSnapshotMaxFluidBlocks);
  std::ostringstream csv;
  csv.precision(8);
  csv << "t_tau_c,x_m,y_m,ux_m_s,uy_m_s,fluid_fraction\n";
  for (std::size_t k = 0; k < f.x.size(); ++k)
    csv << t_tau_c << ',' << f.x[k] << ',' << f.y[k] << ',' << f.ux[k] << ',' << f.uy[k] << ','
        << f.fluid_fraction[k] << '\n';
  write_file(dir / run_layout::fluid_snapshot_name(t_tau_c), csv.str());
}

/// The runner's view of a run in progress: "t_tau_c t_end_tau_c", replaced atomically (a reader never sees
/// a half-written line). Best effort: a failed write does not stop the simulation.
void write_progress(const std::string& path, double t_tau_c, double t_end_tau_c) {
  const std::string tmp = path + ".tmp";
  if (std::FILE* f = std::fopen(tmp.c_str(), "w")) {
    std::fprintf(f, "%.4f %.4f\n", t_tau_c, t_end_tau_c);
    if (std::fclose(f) == 0) std::rename(tmp.c_str(), path.c_str());
  }
}

bool same_time(double a, double b) { return std::abs(a - b) < 1e-9; }

/// The frames of --dump [tau_c]: t = 0 and every output.dump_interval_tau_c up to t_end.
std::vector<double> dump_frame_times(const CaseSpec& spec) {
  std::vector<double> times;
  const double every = spec.output.dump_interval_tau_c;
  for (long long i = 0; i * every <= spec.t_end_tau_c + 1e-9; ++i)
    times.push_back(static_cast<double>(i) * every);
  return times;
}

/// The fluid-field times of a submerged run: water.vti_times_tau_c, with --dump also the profile times
/// (those within t_end: every one is an output time), sorted, without repeats.
std::vector<double> fluid_field_times(const CaseSpec& spec, bool dump) {
  std::vector<double> times;
  for (double t : spec.water.vti_times_tau_c)
    if (t <= spec.t_end_tau_c) times.push_back(t);
  if (dump)
    for (double t : spec.output.profile_times_tau_c)
      if (t <= spec.t_end_tau_c) times.push_back(t);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(), same_time), times.end());
  return times;
}

/// One grain frame in the LAMMPS text dump format (what `dump custom` with `dump_modify sort id time yes`
/// writes), so that OVITO and VMD read it as a LAMMPS dump: the step and the time counted from the gate
/// removal (ITEM: TIMESTEP, ITEM: TIME in s), the box, then one row per grain sorted by id, with its type.
void write_dump_frame(const GrainState& s, long long step, double time_s, const std::string& box,
                      const std::filesystem::path& path) {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "ITEM: TIMESTEP\n%lld\nITEM: TIME\n%.10g\nITEM: NUMBER OF ATOMS\n%zu\n",
                step, time_s, s.size());
  text += line;
  text += box;
  text += "ITEM: ATOMS id type x y vx vy omegaz radius\n";
  for (std::size_t i = 0; i < s.size(); ++i) {  // s is sorted by tag (LammpsSession::gather)
    std::snprintf(line, sizeof line, "%d %d %.10g %.10g %.10g %.10g %.10g %.10g\n", s.tag[i], s.type[i],
                  s.x[i], s.y[i], s.vx[i], s.vy[i], s.omega[i], s.r[i]);
    text += line;
  }
  write_file(path, text);
}

/// The ParaView time series of the fluid fields written so far (those of `times` up to t_tau_c): a VTK
/// "Collection" file listing each .vti with its t/tau_c, so that ParaView opens the run as one animation.
void write_fluid_field_series(const std::vector<double>& times, double t_tau_c,
                              const std::filesystem::path& dir) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (double t : times)
    if (t <= t_tau_c + 1e-9)
      xml << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\""
          << run_layout::fluid_field_name(t) << "\"/>\n";
  xml << "  </Collection>\n</VTKFile>\n";
  write_file(dir / run_layout::kFluidFieldSeriesFile, xml.str());
}

/// The loop of run_time_loop, its body in named steps.
class CollapseLoop {
 public:
  CollapseLoop(const TimeLoopSetup& setup, CollapseState& st, std::unique_ptr<LammpsSession>& session,
               bool& needs_setup)
      : spec_(*setup.spec),
        geo_(*setup.geo),
        options_(*setup.options),
        plan_(setup.plan),
        wet_(setup.plan != nullptr),
        dt_(setup.dt),
        checkpoints_(setup.checkpoints),
        t_start_(setup.t_start),
        out_(options_.out_dir),
        st_(st),
        session_(session),
        first_(needs_setup),
        wet_ctx_{&spec_, &geo_, 15.0 * geo_.mean_diameter},
        times_(output_times(spec_)),
        dump_times_(options_.dump ? dump_frame_times(spec_) : std::vector<double>{}),
        field_times_(wet_ ? fluid_field_times(spec_, options_.dump) : std::vector<double>{}),
        profile_dx_(spec_.output.profile_dx_diameters * geo_.mean_diameter) {
    MPI_Comm_rank(options_.comm, &rank_);
    MPI_Comm_size(options_.comm, &ranks_);
  }

  TimeLoopOutcome run();

 private:
  void sample(std::size_t k);
  void dump_frame(double t, const GrainState& s);
  bool measure(std::size_t k);  // rank 0; returns the stop test's decision
  void measure_profile_time(double t, const Snapshot& snap);
  void measure_submerged(std::size_t k, const Snapshot& snap);
  bool settled(std::size_t k, const Snapshot& snap);
  bool checkpoint_due(std::size_t k) const;
  void checkpoint(std::size_t k);

  const CaseSpec& spec_;
  const CaseGeometry& geo_;
  const RunOptions& options_;
  const FluidPlan* plan_;
  const bool wet_;
  const double dt_;
  const bool checkpoints_;
  const Clock::time_point t_start_;
  const std::filesystem::path out_;
  CollapseState& st_;
  std::unique_ptr<LammpsSession>& session_;
  bool& first_;         // the next run needs LAMMPS's setup
  WetContext wet_ctx_;  // base_normal set at every sample with several ranks
  const std::vector<double> times_;
  const std::vector<double> dump_times_;   // --dump frames [tau_c]
  const std::vector<double> field_times_;  // submerged: fluid fields [tau_c]
  std::size_t next_dump_ = 0;              // the next of dump_times_ to write
  const double profile_dx_;
  int rank_ = 0, ranks_ = 1;
  LammpsSession* lmp_ = nullptr;     // replaced when a checkpoint rebuilds the instance
  GrainState s_;                     // the grains at the latest sample
  std::vector<double> base_normal_;  // several ranks: the grains' base forces at it (tag order)
  // Wall time before this process (a resumed run's share of the interrupted one) plus this process's.
  double collapse_wall_before_ = 0.0, total_wall_before_ = 0.0;
  int checkpoints_written_ = 0;
  Clock::time_point t_run_;
};

/// A --dump frame at t (rank 0 writes it; every rank has gathered `s`).
void CollapseLoop::dump_frame(double t, const GrainState& s) {
  ++next_dump_;
  if (rank_ != 0) return;
  const long long step = lmp_->step() - st_.step0;
  write_dump_frame(s, step, static_cast<double>(step) * dt_, lmp_->dump_box_bounds(),
                   out_ / run_layout::kDumpDir / run_layout::dump_frame_name(t));
}

/// Sample: runs LAMMPS to output time k (the gather that follows counts as measurement time), stopping on
/// the way at the --dump frames between two output times. The runs are split without LAMMPS's setup
/// ("pre no"), as at every sample.
void CollapseLoop::sample(std::size_t k) {
  const auto step_at = [&](double t) { return st_.step0 + std::llround(t * geo_.tau_c / dt_); };
  while (next_dump_ < dump_times_.size() && dump_times_[next_dump_] < times_[k] - 1e-9) {
    const double t = dump_times_[next_dump_];
    run_steps(*lmp_, step_at(t) - lmp_->step(), first_);
    dump_frame(t, lmp_->gather());
  }
  run_steps(*lmp_, step_at(times_[k]) - lmp_->step(), first_);
}

/// At a profile time: the free surface and the flow snapshots.
void CollapseLoop::measure_profile_time(double tp, const Snapshot& snap) {
  st_.profiles.push_back(surface(s_, snap.main, profile_dx_, tp, false));
  const std::filesystem::path dir = out_ / run_layout::kSnapshotsDir;
  std::filesystem::create_directories(dir);
  write_grain_snapshot(s_, tp, dir);
  if (wet_) write_fluid_snapshot(*lmp_, tp, dir);
}

/// Submerged: the wet sample, the pore pressure at tau_c, the vortices at 3 tau_c and the fluid fields.
void CollapseLoop::measure_submerged(std::size_t k, const Snapshot& snap) {
  const double t = times_[k];
  st_.wet_series.push_back(measure_wet(wet_ctx_, *lmp_, s_, snap.main, snap.front.front_x));
  if (!st_.pore_done && same_time(t, 1.0)) {
    st_.pore_pressure_tau_c = st_.wet_series.back().pore_pressure_norm;
    st_.pore_done = true;
  }
  if (!st_.vortices_done && same_time(t, 3.0)) {
    st_.vortices = find_vortices(wet_ctx_, *lmp_, snap.front.front_x);
    st_.vortices_done = true;
  }
  for (double tv : field_times_)
    if (same_time(tv, t)) {
      write_fluid_fields(*lmp_, (out_ / run_layout::fluid_field_name(tv)).string());
      write_fluid_field_series(field_times_, t, out_);
    }
}

/// Stop test: the main mass's KE has stayed below stop.settle_ke_threshold E_0 for stop.settle_hold_tau_c.
bool CollapseLoop::settled(std::size_t k, const Snapshot& snap) {
  const double ke_main = snap.main_mass.translational + snap.main_mass.rotational;
  if (times_[k] >= spec_.stop.settle_after_tau_c && k > 0) {
    const double dt_sample = (times_[k] - times_[k - 1]);
    st_.quiet = ke_main < spec_.stop.settle_ke_threshold * st_.E_0 ? st_.quiet + dt_sample : 0.0;
  }
  return spec_.stop.settle_ke_threshold > 0.0 && st_.quiet >= spec_.stop.settle_hold_tau_c - 1e-9;
}

/// Measure (rank 0): the snapshot of sample k and everything due at its time.
bool CollapseLoop::measure(std::size_t k) {
  const double t = times_[k];
  if (s_.size() != st_.n_discs)
    throw SimulationError("grains left the simulation box at t = " + std::to_string(t) + " tau_c");
  Snapshot snap = measure_snapshot(s_, spec_, t);
  for (double tp : spec_.output.profile_times_tau_c)
    if (same_time(tp, t)) measure_profile_time(tp, snap);
  if (!st_.aoa_done && same_time(t, spec_.measure.aoa_time_tau_c)) {
    st_.aoa = angle_at(spec_, geo_, s_, snap);
    st_.aoa_done = true;
  }
  if (wet_) measure_submerged(k, snap);
  for (double tg : spec_.output.grain_states_tau_c)
    if (same_time(tg, t))
      write_grain_state(s_, snap.main, spec_.measure.contact_gap_tolerance, t, wet_ ? lmp_ : nullptr,
                        out_ / run_layout::kGrainStatesDir);
  const bool stop = settled(k, snap);
  st_.series.push_back(std::move(snap));
  if (options_.progress) {
    std::fprintf(stderr, "\rrunout: t = %6.2f / %.2f tau_c, front %.4f m ", t, spec_.t_end_tau_c,
                 st_.series.back().front.front_x);
    std::fflush(stderr);
  }
  if (!options_.progress_file.empty()) write_progress(options_.progress_file, t, spec_.t_end_tau_c);
  return stop;
}

/// A checkpoint at the first sample at or after each multiple of the interval (t = 0 included: it saves the
/// preparation and the coupled rest), never at the last one (the run is then as good as done).
///
/// A submerged run does this once at t = 0 even without checkpoints: its walls were initialised for the
/// coupled rest already, and the collapse's first setup would convert their Tsuji damping a second time
/// (restitution 0.26 -> 0.83 on the base, side and end walls; test LammpsDefects.*). The rebuilt instance
/// defines them afresh, so the collapse runs with the case's restitution. A dry run's walls are initialised
/// once (at the collapse's first setup) and need nothing.
bool CollapseLoop::checkpoint_due(std::size_t k) const {
  const bool at_checkpoint = checkpoints_ && times_[k] >= st_.next_checkpoint_tau_c - 1e-9;
  return k + 1 < times_.size() && (at_checkpoint || (wet_ && k == 0));
}

/// Checkpoint: writes it, then goes on from the files just written, exactly as a resumed run does: instance
/// rebuilt (resume_instance), measurement state read back, first segment with LAMMPS's setup. A live
/// instance that wrote a restart and ran on with a setup would not match a rebuilt one: beyond the neighbour
/// lists and the atom order a setup changes, this LAMMPS's fix wall/gran converts its Tsuji damping input
/// again at every init (write_restart and every run with setup), so its walls' damping would drift with each
/// checkpoint (docs/CAMPAIGNS.md, "Checkpoints and resume").
void CollapseLoop::checkpoint(std::size_t k) {
  const double interval = spec_.output.checkpoint_interval_tau_c;
  const auto t_ckpt = Clock::now();
  st_.k = k;
  st_.step = lmp_->step();
  st_.next_checkpoint_tau_c = checkpoints_ ? (std::floor(times_[k] / interval + 1e-9) + 1.0) * interval
                                           : std::numeric_limits<double>::infinity();
  st_.collapse_wall_s = collapse_wall_before_ + seconds_since(t_run_);
  st_.total_wall_s = total_wall_before_ + seconds_since(t_start_);
  CheckpointIdentity id = options_.identity;
  id.mpi_ranks = ranks_;
  const double ckpt_wall_before = st_.checkpoint_wall_s;  // the state records the writes before this one
  write_checkpoint(*lmp_, wet_, st_, times_[k], id, out_, ++checkpoints_written_);
  lmp_ = nullptr;
  session_.reset();  // one instance (and one lattice) in memory at a time
  const std::optional<CheckpointInfo> written = find_checkpoint(out_);
  if (!written) throw SimulationError("the checkpoint just written to " + out_.string() + " is not complete");
  st_ = read_checkpoint_state(*written);
  session_ = resume_instance(spec_, options_.comm, *written,
                             log_path(options_.out_dir, run_layout::kLammpsLog), plan_);
  lmp_ = session_.get();
  first_ = true;
  st_.checkpoint_wall_s = ckpt_wall_before + seconds_since(t_ckpt);
}

TimeLoopOutcome CollapseLoop::run() {
  const CheckpointInfo* resume = options_.resume;
  lmp_ = session_.get();
  if (options_.dump && rank_ == 0) std::filesystem::create_directories(out_ / run_layout::kDumpDir);
  if (resume && (st_.k + 1 >= times_.size() || std::abs(times_[st_.k] - resume->t_tau_c) > 1e-9))
    throw SimulationError("the checkpoint's sample " + std::to_string(st_.k) + " is not at t = " +
                          std::to_string(resume->t_tau_c) + " tau_c in this case's output times");
  TimeLoopOutcome outcome;
  collapse_wall_before_ = st_.collapse_wall_s;
  total_wall_before_ = st_.total_wall_s;
  checkpoints_written_ = resume ? resume->manifest.value("checkpoints_written", 0) : 0;
  t_run_ = Clock::now();
  if (resume)  // the frames up to the checkpoint's time were written by the run it continues
    while (next_dump_ < dump_times_.size() && dump_times_[next_dump_] < times_[st_.k] + 1e-9) ++next_dump_;
  for (std::size_t k = resume ? st_.k + 1 : 0; k < times_.size(); ++k) {
    sample(k);
    const auto t_meas = Clock::now();
    s_ = lmp_->gather();
    if (wet_ && ranks_ > 1) {
      gather_for_wet_measurements(*lmp_, base_normal_);  // collective: rank 0 measures alone
      wet_ctx_.base_normal = &base_normal_;
    }
    if (next_dump_ < dump_times_.size() && same_time(dump_times_[next_dump_], times_[k]))
      dump_frame(times_[k], s_);
    const bool stop = rank_ == 0 && measure(k);
    st_.measure_s += seconds_since(t_meas);
    if (bcast_flag(stop, options_.comm)) {
      outcome.stop_reason = "settled";
      break;
    }
    if (checkpoint_due(k)) checkpoint(k);
  }
  if (options_.progress && rank_ == 0) std::fprintf(stderr, "\n");
  // The series once more at the end: a resumed run lists the fields of the run it continues too.
  if (rank_ == 0 && !field_times_.empty() && !st_.series.empty())
    write_fluid_field_series(field_times_, st_.series.back().t_tau_c, out_);
  outcome.run_wall_s = collapse_wall_before_ + seconds_since(t_run_);
  outcome.total_wall_before = total_wall_before_;
  outcome.dem_steps = lmp_->step() - st_.step0;
  outcome.checkpoints_written = checkpoints_written_;
  outcome.last_state = std::move(s_);
  return outcome;
}

}  // namespace

std::vector<double> output_times(const CaseSpec& spec) {
  const bool wet = spec.fluid == Fluid::water;
  std::vector<double> times;
  for (double t = 0.0; t <= spec.t_end_tau_c + 1e-12; t += spec.output.sample_interval_tau_c)
    times.push_back(t);
  for (double t : spec.output.profile_times_tau_c)
    if (t <= spec.t_end_tau_c) times.push_back(t);
  if (spec.measure.aoa_time_tau_c <= spec.t_end_tau_c) times.push_back(spec.measure.aoa_time_tau_c);
  for (double t : spec.output.grain_states_tau_c)
    if (t <= spec.t_end_tau_c) times.push_back(t);
  if (wet) {
    for (double t : spec.water.vti_times_tau_c)
      if (t <= spec.t_end_tau_c) times.push_back(t);
    for (double t : {1.0, 3.0})  // pore pressure at tau_c, vortices at 3 tau_c
      if (t <= spec.t_end_tau_c) times.push_back(t);
  }
  if (times.back() < spec.t_end_tau_c) times.push_back(spec.t_end_tau_c);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(), same_time), times.end());
  return times;
}

Profile surface(const GrainState& s, const std::vector<bool>& main, double dx, double t_tau_c,
                bool final_state) {
  double x_max = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (main[i]) x_max = std::max(x_max, s.x[i] + s.r[i]);
  const auto n = static_cast<std::size_t>(std::ceil(x_max / dx)) + 1;
  Profile p{t_tau_c, final_state, {}, measure::surface_profile(s.discs(), main, 0.0, dx, n)};
  p.x.resize(n);
  for (std::size_t k = 0; k < n; ++k) p.x[k] = (k + 0.5) * dx;
  return p;
}

measure::AngleOfAttack angle_at(const CaseSpec& spec, const CaseGeometry& geo, const GrainState& state,
                                const Snapshot& snap) {
  const double profile_dx = spec.output.profile_dx_diameters * geo.mean_diameter;
  const Profile p = surface(state, snap.main, profile_dx, snap.t_tau_c, false);
  return measure::angle_of_attack(p.x, p.h, snap.front.front_x,
                                  spec.measure.aoa_skip_diameters * geo.mean_diameter,
                                  spec.measure.aoa_window_diameters * geo.mean_diameter);
}

TimeLoopOutcome run_time_loop(const TimeLoopSetup& setup, CollapseState& st,
                              std::unique_ptr<LammpsSession>& session, bool& needs_setup) {
  CollapseLoop loop(setup, st, session, needs_setup);
  return loop.run();
}

}  // namespace runout
