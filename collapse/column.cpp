#include "collapse/column.hpp"

#include <mpi.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "case/column_file.hpp"
#include "case/contact_law.hpp"
#include "case/deposition.hpp"
#include "case/grain_sizes.hpp"
#include "collapse/run_support.hpp"
#include "comm.h"
#include "common/errors.hpp"
#include "common/math_constants.hpp"
#include "common/run_layout.hpp"
#include "domain.h"
#include "lammps.h"
#include "lbmcore/disc_coverage.hpp"
#include "modify.h"

namespace runout {
namespace {

using detail::bcast_flag;
using detail::Clock;
using detail::log_path;
using detail::seconds_since;
using detail::write_file;
using nlohmann::json;

/// Runs under gravity until KE / E_pot stays below `threshold` for `hold` seconds, at most `max_time`.
RelaxResult relax(LammpsSession& lmp, double dt, double chunk_time, double threshold, double hold,
                  double max_time, double g, MPI_Comm comm, bool& first) {
  RelaxResult r;
  const long long chunk = std::max(1LL, static_cast<long long>(std::llround(chunk_time / dt)));
  double quiet = 0.0;
  while (r.time_s < max_time) {
    run_steps(lmp, chunk, first);
    r.steps += chunk;
    r.time_s += chunk * dt;
    const GrainState s = lmp.gather();
    bool done = false;
    if (lmp.rank() == 0) {
      const Energies e = energies(s, nullptr, g);
      r.final_ke_ratio = (e.translational + e.rotational) / e.potential;
      quiet = r.final_ke_ratio < threshold ? quiet + chunk * dt : 0.0;
      done = quiet >= hold;
    }
    if (bcast_flag(done, comm)) {
      r.converged = true;
      break;
    }
  }
  return r;
}

/// Box, walls and commands shared by the preparation phases.
struct Scene {
  std::vector<std::string> box;
  std::string gravity, guard;
  double L_box;
};

/// Top of the deposit before trimming: H_i plus the overfill.
double overfill_top(const CaseSpec& spec, const CaseGeometry& geo) {
  return geo.H_i + spec.deposition.overfill_diameters * 2.0 * geo.r_max;
}

Scene make_scene(const CaseSpec& spec, const CaseGeometry& geo, const DemParameters& dem) {
  Scene sc;
  sc.L_box = spec.domain.length_factor * geo.L_i;
  const double y_top = spec.domain.height_factor * overfill_top(spec, geo);
  const double pad = 2.0 * geo.r_max;
  sc.box = box_commands(-pad, sc.L_box + pad, -pad, y_top, dem.skin, dem.dt, dem.rotation);
  // Grain speeds beyond 10x the free-fall speed from the top of the box are not physical: instability.
  const double g = spec.dem.gravity;
  sc.guard = "fix guard all runout/guard every 100 vmax " + num(10.0 * std::sqrt(2.0 * g * y_top));
  sc.gravity = "fix gravity all gravity " + num(g) + " vector 0 -1 0";
  return sc;
}

constexpr const char* kEndWallFix = "end";

/// Base, left wall, end wall and, for a deposited column, the gate at L_i (a column from a file has none).
std::vector<std::string> wall_commands(const CaseSpec& spec, const CaseGeometry& geo,
                                       const DemParameters& dem, const Scene& sc, double friction_deg) {
  std::vector<std::string> walls = {
      wall_fix_command(kBaseFix, spec.walls, dem.tsuji_walls, friction_deg, "yplane 0 NULL"),
      wall_fix_command(kLeftWallFix, spec.walls, dem.tsuji_walls, friction_deg, "xplane 0 NULL"),
      wall_fix_command(kEndWallFix, spec.walls, dem.tsuji_walls, friction_deg,
                       "xplane NULL " + num(sc.L_box))};
  if (has_gate(spec))
    walls.push_back(
        wall_fix_command(kGateFix, spec.walls, dem.tsuji_walls, friction_deg, "xplane NULL " + num(geo.L_i)));
  return walls;
}

/// Several ranks: LAMMPS's `balance` command inits the whole system, and this LAMMPS's fix wall/gran converts
/// its Tsuji input again at every init (test WallCollision.ThisLammpsConvertsTheTsujiWallDampingAgainAt...):
/// wall fixes defined before `balances` balance commands and the run that uses them get the input that
/// 1 + balances conversions turn into what one conversion of the case's input gives
/// (tsuji_input_for_one_more_init; test WallCollision.TheInputForOneMoreInit...). The walls cannot follow
/// the balance where they take their contact histories from a restart: they take them by atom when
/// defined, and the balance's migration would mismatch them (measured). Without this, 2-rank runs had
/// walls of restitution ~0.83 (two inits) or ~0.9 (three) instead of the case's 0.26.
DemParameters walls_before_balances(const CaseSpec& spec, DemParameters dem, int balances) {
  if (spec.contact.model == ContactModel::paper_code) return dem;  // no Tsuji input
  for (int k = 0; k < balances; ++k) dem.tsuji_walls = tsuji_input_for_one_more_init(dem.tsuji_walls);
  return dem;
}

/// The balance commands balance_ranks or balance_submerged issue: one on several ranks, none on one.
int balance_commands(const LammpsSession& lmp) { return lmp.ranks() > 1 ? 1 : 0; }

/// The end wall of a submerged run: grains and fluid share the tank's.
std::string tank_end_wall_command(const CaseSpec& spec, const DemParameters& dem, const FluidPlan& plan) {
  return wall_fix_command(kEndWallFix, spec.walls, dem.tsuji_walls, spec.walls.friction_deg,
                          "xplane NULL " + num(plan.tank_length));
}

/// True when `command` defines the fix `id` ("fix <id> ...").
bool defines_fix(const std::string& command, const char* id) {
  return command.rfind("fix " + std::string(id) + " ", 0) == 0;
}

/// With several ranks, LAMMPS's even split of the long box would leave the column on one rank: cut the box
/// by grain count instead (shifting the cuts along x; comm_style tiled is not supported by the granular
/// pair in this LAMMPS), now and every 1000 steps as the mass spreads. Must follow
/// the pair style (LAMMPS requires fix balance after the pair's neigh_history fix).
void balance_ranks(LammpsSession& lmp) {
  if (lmp.ranks() == 1) return;
  lmp.commands({"balance 1.05 shift x 20 1.02", "fix balance all balance 1000 1.05 shift x 20 1.02"});
}

/// The grain/column cost ratio of the static cuts (balance_submerged), and the one fix runout/psm_cuts
/// starts from. 3, not the first 1.5 (DEM + mapping 6.2 ms for 1,281 grains against fluid 7.2 ms for 2,236
/// columns per fluid step, 1 rank; docs/PERFORMANCE.md, issue 17): the 1-rank breakdown puts the PSM
/// collision of the covered cells in the fluid's time, so 1.5 counted a grain's mapping and DEM only. Fitted
/// to the 2-rank breakdown of the paper column (quiet machine, 2026-12-22; docs/PERFORMANCE.md): fluid time
/// per fluid step = a x columns + b x grains over the two ranks (768 columns and ~880 grains; 1,470 and ~400)
/// gives a = 1.55 us per column and b = 1.21 us per grain of PSM excess; with mapping 1.50 and DEM 1.97 us
/// per grain (1 rank), a grain costs 4.68 us = 3.0 columns. Measured side by side (bench coupled, 1 tau_c,
/// quiet): 2-rank speed-up 1.67 with 3.0, 1.65 with 2.25, 1.60 with 1.5.
constexpr double kGrainInColumns = 3.0;

/// The one `balance` command of a submerged run on several ranks: x cuts at these fractions of the box.
void balance_at(LammpsSession& lmp, const std::vector<double>& fractions) {
  std::string cuts;
  for (double f : fractions) cuts += " " + num(f);
  if (lmp.lammps()->modify->find_fix("balance") >= 0) lmp.command("unfix balance");
  lmp.command("balance 1.0 x" + cuts);
}

/// Several ranks, submerged: the grain-count cuts of balance_ranks leave the water-only end of the tank to
/// the last rank, while the fluid is most of a coupled step. Static x cuts that give every rank the same
/// cost instead, counting a lattice column as 1 and a grain as kGrainInColumns columns (above), and no
/// dynamic grain balancing; fix lbm/psm follows the cuts, and fix runout/psm_cuts re-sets them during the
/// run. Before the coupling fix: the collapse runs in the instance rebuilt from the t = 0 checkpoint
/// (resume_instance), so its cuts are those of the final box.
void balance_submerged(LammpsSession& lmp, const FluidPlan& plan) {
  const int ranks = lmp.ranks();
  if (ranks == 1) return;
  const GrainState g = lmp.gather();  // rank 0's
  std::vector<double> fractions(static_cast<std::size_t>(ranks) - 1, 0.0);
  auto* lammps = lmp.lammps();
  if (lammps->comm->me == 0) {
    const double x0 = plan.fix_params.x0, dx = plan.fix_params.dx;
    std::vector<double> cost(static_cast<std::size_t>(plan.nx), 1.0);
    for (std::size_t i = 0; i < g.size(); ++i) {
      const long c = std::lround(std::floor((g.x[i] - x0) / dx));
      cost[static_cast<std::size_t>(std::clamp(c, 0L, long{plan.nx - 1}))] += kGrainInColumns;
    }
    double total = 0.0;
    for (double c : cost) total += c;
    double sum = 0.0;
    int k = 1;
    for (int c = 0; c < plan.nx && k < ranks; ++c) {
      sum += cost[static_cast<std::size_t>(c)];
      while (k < ranks && sum >= total * k / ranks) {
        const double x = x0 + (c + 1) * dx;
        fractions[static_cast<std::size_t>(k - 1)] = (x - lammps->domain->boxlo[0]) / lammps->domain->prd[0];
        ++k;
      }
    }
  }
  MPI_Bcast(fractions.data(), ranks - 1, MPI_DOUBLE, 0, lammps->world);
  balance_at(lmp, fractions);
}

/// Several ranks, submerged: the cuts re-set during the run by cost as the column spreads (fix
/// runout/psm_cuts: no `balance` command, so no re-init and no further conversion of the walls' Tsuji
/// damping), every kCutsIntervalTauC, when the predicted max/mean rank cost exceeds kCutsThreshold. Defined
/// right after the coupling fix (its ID "fluid"), after the pair style. Documented constants: 0.1 tau_c is
/// 358 fluid steps of the paper column, against a re-set that moves the whole lattice once (fix lbm/psm's
/// follow_cuts, ~ a few fluid steps); 1.05 is LAMMPS's own example threshold for fix balance. The grain's
/// cost in columns stays kGrainInColumns (`measure no`): the fix measures it (CPU time, logged; 1.56 on the
/// paper column, docs/PERFORMANCE.md) but a ratio taken from timers made two 2-rank runs of the same case
/// differ at round-off under load (CheckpointResume.SubmergedRunOnTwoRanks... failed with it), and runs must
/// be reproducible and resume bit-identically. Nothing on one rank.
constexpr double kCutsIntervalTauC = 0.1;
constexpr double kCutsThreshold = 1.05;

/// `ratio`: the grain cost in columns to start from (a resumed run's: the one its checkpoint recorded).
std::vector<std::string> psm_cuts_commands(const LammpsSession& lmp, const CaseGeometry& geo,
                                           const FluidPlan& plan, double ratio = kGrainInColumns) {
  if (lmp.ranks() == 1) return {};
  const long long every = std::max(1LL, std::llround(kCutsIntervalTauC * geo.tau_c / plan.dt_dem));
  // timer full: the CPU times the fix measures by (no effect on the dynamics).
  return {"timer full", "fix " + std::string(kPsmCutsFix) + " all runout/psm_cuts every " +
                            std::to_string(every) + " fluid fluid ratio " + num(ratio) + " threshold " +
                            num(kCutsThreshold) + " measure no"};
}

constexpr const char* kRestartFile = run_layout::kColumnRestartFile;
constexpr const char* kRecordFile = run_layout::kColumnRecordFile;

nlohmann::json record_to_json(const ColumnRecord& r) {
  return {{"format", "runout prepared column 1"},
          {"restart_file", kRestartFile},
          {"deposited", r.deposited},
          {"compaction_steps", r.compaction_steps},
          {"relaxation",
           {{"time_s", r.relaxation.time_s},
            {"steps", r.relaxation.steps},
            {"converged", r.relaxation.converged},
            {"final_ke_ratio", r.relaxation.final_ke_ratio}}},
          {"preparation_wall_s", r.preparation_wall_s},
          {"lammps_version", r.lammps_version},
          {"mpi_ranks", r.mpi_ranks}};
}

ColumnRecord read_record(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw SimulationError("cannot read " + path.string());
  try {
    const json j = json::parse(in);
    ColumnRecord r;
    r.deposited = j.at("deposited").get<std::size_t>();
    r.compaction_steps = j.at("compaction_steps").get<long long>();
    const json& rx = j.at("relaxation");
    r.relaxation.time_s = rx.at("time_s").get<double>();
    r.relaxation.steps = rx.at("steps").get<long long>();
    r.relaxation.converged = rx.at("converged").get<bool>();
    r.relaxation.final_ke_ratio = rx.at("final_ke_ratio").get<double>();
    r.preparation_wall_s = j.at("preparation_wall_s").get<double>();
    r.lammps_version = j.at("lammps_version").get<std::string>();
    r.mpi_ranks = j.at("mpi_ranks").get<int>();
    return r;
  } catch (const json::exception& e) {
    throw SimulationError("malformed prepared-column record " + path.string() + ": " + e.what());
  }
}

/// An entry is complete when both files are there and the record parses (entries appear by rename, so a
/// present entry was complete when published; this guards against one edited or truncated by hand).
bool entry_complete(const std::filesystem::path& entry) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(entry / kRestartFile, ec) ||
      !std::filesystem::is_regular_file(entry / kRecordFile, ec))
    return false;
  try {
    (void)read_record(entry / kRecordFile);
  } catch (const SimulationError&) {
    return false;
  }
  return true;
}

/// A string decided on rank 0, on every rank.
std::string bcast_string(std::string s, MPI_Comm comm) {
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, comm);
  s.resize(static_cast<std::size_t>(n));
  MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, 0, comm);
  return s;
}

/// A new unique directory parent/<prefix>XXXXXX made by rank 0 (mkdtemp), its path on every rank.
std::string make_temp_dir(const std::filesystem::path& parent, const std::string& prefix, MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::string path;
  if (rank == 0) {
    std::string tmpl = (parent / (prefix + "XXXXXX")).string();
    if (mkdtemp(tmpl.data()) == nullptr)
      throw SimulationError("cannot create a temporary directory " + tmpl + ": " + std::strerror(errno));
    path = tmpl;
  }
  return bcast_string(path, comm);
}

void remove_dir(const std::string& dir, MPI_Comm comm) {
  MPI_Barrier(comm);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::error_code ec;
  if (rank == 0) std::filesystem::remove_all(dir, ec);
}

/// The grains placed in the box with the case's contact law and walls, gravity and the guard (both
/// preparation paths, deposited and from a file, start the prepared column's LAMMPS instance this way);
/// `balances_after`: the balance commands between the walls and the run (walls_before_balances).
void place_grains(LammpsSession& lmp, const CaseSpec& spec, const CaseGeometry& geo, const DemParameters& dem,
                  const Scene& sc, const std::vector<measure::Disc>& discs, int balances_after) {
  lmp.commands(sc.box);
  lmp.create_discs(discs, spec.grains.density);
  lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  lmp.commands(wall_commands(spec, geo, walls_before_balances(spec, dem, balances_after), sc,
                             spec.walls.friction_deg));
  lmp.commands({sc.gravity, sc.guard, "thermo 1000000"});
}

/// Saves the prepared column into `dir`: the LAMMPS restart (positions, velocities, radii, masses, the
/// pair's contact histories and the wall fixes' histories) and, from rank 0, its record.
void save_column(LammpsSession& lmp, const std::string& dir, ColumnRecord& rec, Clock::time_point t0,
                 int rank, MPI_Comm comm) {
  const std::filesystem::path d(dir);
  lmp.command("write_restart " + lmp.quoted_path(d / kRestartFile));
  rec.preparation_wall_s = seconds_since(t0);
  rec.lammps_version = lmp.version();
  if (rank == 0) write_file(d / kRecordFile, record_to_json(rec).dump(2) + "\n");
  MPI_Barrier(comm);
}

}  // namespace

Energies energies(const GrainState& s, const std::vector<bool>* mask, double g) {
  Energies e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    e.translational += 0.5 * s.m[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    e.rotational += 0.25 * s.m[i] * s.r[i] * s.r[i] * s.omega[i] * s.omega[i];
    e.potential += s.m[i] * g * s.y[i];
  }
  return e;
}

const char* to_string(ColumnCache c) {
  switch (c) {
    case ColumnCache::hit:
      return "hit";
    case ColumnCache::miss:
      return "miss";
    case ColumnCache::off:
      break;
  }
  return "off";
}

ColumnStats column_stats(const GrainState& s, const CaseGeometry& geo) {
  ColumnStats c;
  // The bulk window [m, L_i - m] x [m, H_i - m], m = 3 d_max, holds each disc's area inside it exactly.
  // (Whole discs counted by their centre overstate the fraction by ~d / window: a quick-scale column, whose
  // window is a few diameters tall, read 1.24.) No window (a column under 6 d_max tall or long): NaN, no
  // value.
  const double m = 6.0 * geo.r_max;
  const double x0 = m, x1 = geo.L_i - m, y0 = m, y1 = geo.H_i - m;
  const bool window = x1 > x0 && y1 > y0;
  double area = 0.0, area_bulk = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    area += kPi * s.r[i] * s.r[i];
    if (window) area_bulk += lbm::circle_rectangle_area(s.x[i], s.y[i], s.r[i], x0, y0, x1, y1);
    c.height = std::max(c.height, s.y[i] + s.r[i]);
    c.length = std::max(c.length, s.x[i] + s.r[i]);
  }
  c.packing_box = area / (geo.L_i * geo.H_i);
  c.packing_bulk = window ? area_bulk / ((x1 - x0) * (y1 - y0)) : std::numeric_limits<double>::quiet_NaN();
  return c;
}

void run_steps(LammpsSession& lmp, long long steps, bool& needs_setup) {
  if (steps <= 0) return;
  lmp.command("run " + std::to_string(steps) + (needs_setup ? " post no" : " pre no post no"));
  needs_setup = false;
}

/// A column from a file (column.from_file): its grains placed at rest, with the case's contact law and
/// walls (no gate), saved as a prepared column is. Nothing is deposited, compacted or relaxed: the collapse
/// starts from the file's state, as the authors' did from theirs.
ColumnRecord file_column_files(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir,
                               const std::string& dir) {
  const auto t0 = Clock::now();
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const Scene sc = make_scene(spec, geo, dem);
  const ColumnFile file = read_column_file(spec.column.path);
  if (file.sha256 != spec.column.sha256)
    throw InputError("column.sha256", spec.column.sha256,
                     "the file " + spec.column.path + " has changed since the case was resolved (now " +
                         file.sha256 + ")");
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  ColumnRecord rec;
  MPI_Comm_size(comm, &rec.mpi_ranks);
  rec.deposited = file.discs.size();
  rec.relaxation.converged = true;  // nothing to relax: the file's state is the initial state
  LammpsSession lmp(comm, log_path(log_dir, run_layout::kRelaxationLog));
  place_grains(lmp, spec, geo, dem, sc, file.discs, 0);
  lmp.command("velocity all set 0 0 0");
  save_column(lmp, dir, rec, t0, rank, comm);
  return rec;
}

ColumnRecord prepare_column_files(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir,
                                  const std::string& dir) {
  if (spec.column.from_file) return file_column_files(spec, comm, log_dir, dir);
  const auto t0 = Clock::now();
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const Scene sc = make_scene(spec, geo, dem);
  const double g = spec.dem.gravity;
  const double chunk_time = 0.05 * geo.tau_c;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  ColumnRecord rec;
  MPI_Comm_size(comm, &rec.mpi_ranks);

  // 1. Ballistic deposition (geometry, identical on every rank) with overfill, then frictionless
  //    compaction under gravity: frictionless discs reach the random close packing of a polydisperse
  //    2D packing (~0.84, the paper's value), which a frictional deposit (~0.80) does not.
  std::vector<measure::Disc> kept;
  {
    // Deposited (and trimmed) at the overfill top: the trim to H_i comes after the compaction.
    Rng rng(spec.seed);
    const auto deposit = deposit_column({geo.L_i, overfill_top(spec, geo), geo.r_max}, rng,
                                        [&](Rng& r) { return sample_radius(spec, r); });
    rec.deposited = deposit.discs.size();
    LammpsSession lmp(comm, log_path(log_dir, run_layout::kDepositionLog));
    lmp.commands(sc.box);
    lmp.create_discs(deposit.discs, spec.grains.density);
    lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, 0.0));
    lmp.commands(wall_commands(spec, geo, walls_before_balances(spec, dem, balance_commands(lmp)), sc, 0.0));
    lmp.commands({sc.gravity, sc.guard, "thermo 1000000"});
    balance_ranks(lmp);  // after the pair style: fix balance must follow its neigh_history fix
    if (spec.deposition.compaction_damping_per_tau_c > 0.0) {
      const double m_mean = disc_mass(spec.grains.density, geo.mean_radius);
      lmp.command("fix settle all viscous " +
                  num(m_mean * spec.deposition.compaction_damping_per_tau_c / geo.tau_c));
    }
    bool needs_setup = true;
    rec.compaction_steps = std::llround(spec.deposition.compaction_time_tau_c * geo.tau_c / dem.dt);
    run_steps(lmp, rec.compaction_steps, needs_setup);
    const GrainState s = lmp.gather();
    // Trim to the column height (only rank 0 holds the state: broadcast the kept discs).
    std::vector<double> flat;
    if (rank == 0)
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.y[i] + s.r[i] <= geo.H_i) flat.insert(flat.end(), {s.x[i], s.y[i], s.r[i]});
    long n = static_cast<long>(flat.size());
    MPI_Bcast(&n, 1, MPI_LONG, 0, comm);
    flat.resize(static_cast<std::size_t>(n));
    MPI_Bcast(flat.data(), static_cast<int>(n), MPI_DOUBLE, 0, comm);
    for (long i = 0; i < n; i += 3) kept.push_back({flat[i], flat[i + 1], flat[i + 2]});
  }
  if (kept.empty()) throw SimulationError("deposition produced no grains inside the column");

  // 2. The trimmed column with friction, gate closed, relaxed to equilibrium under gravity.
  LammpsSession lmp(comm, log_path(log_dir, run_layout::kRelaxationLog));
  place_grains(lmp, spec, geo, dem, sc, kept, balance_commands(lmp));
  balance_ranks(lmp);  // after the pair style: fix balance must follow its neigh_history fix
  bool needs_setup = true;
  rec.relaxation = relax(lmp, dem.dt, chunk_time, spec.deposition.relax_ke_threshold,
                         spec.deposition.relax_hold_tau_c * geo.tau_c,
                         spec.deposition.relax_max_tau_c * geo.tau_c, g, comm, needs_setup);
  lmp.command("velocity all set 0 0 0");  // the collapse starts from rest
  // 3. Saved; the wall fixes' histories are restored when fixes of the same ID and style are defined again.
  save_column(lmp, dir, rec, t0, rank, comm);
  return rec;
}

PreparedColumn load_column(const CaseSpec& spec, MPI_Comm comm, const std::string& dir,
                           const std::string& lammps_log) {
  const auto t0 = Clock::now();
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const Scene sc = make_scene(spec, geo, dem);
  const std::filesystem::path d(dir);
  const ColumnRecord rec = read_record(d / kRecordFile);
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  if (rec.mpi_ranks != ranks)
    throw SimulationError("the column in " + dir + " was prepared on " + std::to_string(rec.mpi_ranks) +
                          " MPI rank(s), this run has " + std::to_string(ranks));
  PreparedColumn col;
  col.lmp = std::make_unique<LammpsSession>(comm, lammps_log);
  LammpsSession& lmp = *col.lmp;
  if (rec.lammps_version != lmp.version())
    throw SimulationError("the column in " + dir + " was written by LAMMPS " + rec.lammps_version +
                          ", this is " + lmp.version());
  lmp.command("read_restart " + lmp.quoted_path(d / kRestartFile));
  lmp.commands(dynamics_commands(dem.skin, dem.dt, dem.rotation));
  // The contact law is given again (the restart holds it too): the case, not the file, defines it.
  lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  // The walls see this balance_ranks and, submerged, submerge_column's balance_submerged before the run.
  const int balances = balance_commands(lmp) * (spec.fluid == Fluid::water ? 2 : 1);
  lmp.commands(
      wall_commands(spec, geo, walls_before_balances(spec, dem, balances), sc, spec.walls.friction_deg));
  lmp.commands({sc.gravity, sc.guard, "thermo 1000000"});
  balance_ranks(lmp);
  col.deposited = rec.deposited;
  col.compaction_steps = rec.compaction_steps;
  col.relaxation = rec.relaxation;
  col.next_run_needs_setup = true;
  col.wall_s = seconds_since(t0);
  return col;
}

PreparedColumn prepare_column(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir) {
  const auto t0 = Clock::now();
  const std::string tmp = make_temp_dir(std::filesystem::temp_directory_path(), "runout-column-", comm);
  PreparedColumn col;
  try {
    prepare_column_files(spec, comm, log_dir, tmp);
    col = load_column(spec, comm, tmp, log_path(log_dir, run_layout::kLammpsLog));
  } catch (...) {
    remove_dir(tmp, comm);
    throw;
  }
  remove_dir(tmp, comm);
  col.wall_s = seconds_since(t0);
  return col;
}

PreparedColumn obtain_column(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir,
                             const ColumnCacheOptions& cache) {
  if (cache.cache_dir.empty()) return prepare_column(spec, comm, log_dir);
  if (cache.key.empty()) throw SimulationError("column cache without a key");
  const auto t0 = Clock::now();
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const std::filesystem::path root(cache.cache_dir);
  const std::string name = ranks == 1 ? cache.key : cache.key + "-np" + std::to_string(ranks);
  const std::filesystem::path entry = root / name;
  const std::string lammps_log = log_path(log_dir, run_layout::kLammpsLog);
  ColumnCache outcome = ColumnCache::hit;
  if (!bcast_flag(rank == 0 && entry_complete(entry), comm)) {
    outcome = ColumnCache::miss;
    if (rank == 0) {
      std::error_code ec;
      std::filesystem::create_directories(root, ec);
      if (ec) throw SimulationError("cannot create the column cache " + root.string() + ": " + ec.message());
    }
    const std::string tmp = make_temp_dir(root, ".tmp-" + name + "-", comm);
    try {
      prepare_column_files(spec, comm, log_dir, tmp);
    } catch (...) {
      remove_dir(tmp, comm);
      throw;
    }
    // Publish: rename is atomic. If another run published the key first, its entry is used and ours is
    // dropped (both were prepared by the same code from the same inputs).
    bool published = false;
    if (rank == 0) {
      std::error_code ec;
      std::filesystem::rename(tmp, entry, ec);
      published = !ec;
    }
    if (!bcast_flag(published, comm)) {
      remove_dir(tmp, comm);
      if (!bcast_flag(rank == 0 && entry_complete(entry), comm))
        throw SimulationError("cannot publish the prepared column to " + entry.string() +
                              " (an incomplete entry of that name is in the way: remove it)");
    }
  }
  PreparedColumn col = load_column(spec, comm, entry.string(), lammps_log);
  col.cache = outcome;
  col.cache_key = cache.key;
  col.cache_entry = entry.string();
  col.wall_s = seconds_since(t0);
  return col;
}

FluidPlan submerge_column(const CaseSpec& spec, LammpsSession& lmp, bool& needs_setup,
                          long long* rest_steps) {
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const FluidPlan plan = plan_fluid(spec, geo, dem);
  const Scene sc = make_scene(spec, geo, dem);
  // Grains and fluid share the end wall of the tank. During the rest the grains stay behind the gate, so a
  // tank longer than the box (the authors' 0.78 m one) may end beyond it until the box is extended below.
  balance_submerged(lmp, plan);
  lmp.commands({std::string("unfix ") + kEndWallFix, tank_end_wall_command(spec, dem, plan),
                "timestep " + num(plan.dt_dem), plan.fix_command});
  lmp.commands(psm_cuts_commands(lmp, geo, plan));
  needs_setup = true;
  const long long steps =
      std::llround(spec.water.rest_tau_c * geo.tau_c / plan.dt_dem / plan.substeps) * plan.substeps;
  run_steps(lmp, steps, needs_setup);
  if (rest_steps) *rest_steps = steps;
  if (steps == 0) {
    // No rest (water.rest_tau_c = 0): a setup must still create the fluid (the fix builds its lattice at
    // init) and assign the restart's per-atom data. Its second init of the wall fixes is harmless: the
    // collapse runs in the instance rebuilt from the t = 0 checkpoint, whose walls are defined afresh.
    lmp.command("run 0 post no");
    needs_setup = false;
  }
  // The box reaches the tank's end wall before the collapse. Not earlier: this LAMMPS refuses change_box
  // while per-atom data read from the column's restart file (wall and pair contact histories) is still
  // unassigned, i.e. until the first run's setup; the documented way out, a "run 0", would init the wall
  // fixes once more, and each init converts their Tsuji damping again (afeebd9, test
  // WallCollision.ThisLammpsConvertsTheTsujiWallDampingAgainAtEveryInit). The rest's own run did that
  // setup. The collapse then runs in an instance rebuilt from the t = 0 checkpoint, box included.
  const double pad = 2.0 * geo.r_max;
  if (plan.tank_length > sc.L_box)
    lmp.command("change_box all x final " + num(-pad) + " " + num(plan.tank_length + pad) + " units box");
  return plan;
}

/// The collapse's LAMMPS instance as it was when `ckpt` was written: the commands of load_column, the gate
/// removed and, submerged, submerge_column's tank end wall, time step and coupling fix, in the same order, so
/// that the fixes have the IDs, styles and order the writing instance had (their order is the order of their
/// forces in the sum on each atom). The wall fixes and the pair's history fix take their contact histories
/// from the restart (same ID and style); no fix is defined twice (a second definition of an ID would find no
/// history left). Submerged: the coupling gets the saved lattice and state instead of a fresh fluid, and no
/// coupled rest is run again. Checked against the fix list the checkpoint recorded.
std::unique_ptr<LammpsSession> resume_instance(const CaseSpec& spec, MPI_Comm comm,
                                               const CheckpointInfo& ckpt, const std::string& lammps_log,
                                               const FluidPlan* plan) {
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  const Scene sc = make_scene(spec, geo, dem);
  // The log goes on after the interrupted run's (append), so lammps.log tells the whole story.
  auto lmp = std::make_unique<LammpsSession>(comm, "");
  if (!lammps_log.empty()) lmp->command("log " + lmp->quoted_path(lammps_log) + " append");
  if (ckpt.manifest.value("lammps_version", std::string()) != lmp->version())
    throw SimulationError("the checkpoint in " + ckpt.dir.string() + " was written by LAMMPS " +
                          ckpt.manifest.value("lammps_version", std::string("?")) + ", this is " +
                          lmp->version());
  lmp->command("read_restart " + lmp->quoted_path(ckpt.dir / kCheckpointRestart));
  lmp->commands(dynamics_commands(dem.skin, dem.dt, dem.rotation));
  lmp->commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  // The walls see balance_submerged's (or balance_ranks's) balance before the run (the end wall of a
  // submerged run comes after it).
  const DemParameters wall_dem = walls_before_balances(spec, dem, balance_commands(*lmp));
  for (const std::string& c : wall_commands(spec, geo, wall_dem, sc, spec.walls.friction_deg))
    if (!defines_fix(c, kGateFix) && !(plan && defines_fix(c, kEndWallFix))) lmp->command(c);
  lmp->commands({sc.gravity, sc.guard, "thermo 1000000"});
  // Submerged, the same rank count: the cuts the run had when the checkpoint was written (fix
  // runout/psm_cuts moved them since the start) and the cost ratio it used, so that the resumed run
  // continues as the uninterrupted one; another rank count starts from cuts of equal cost now.
  const nlohmann::json& m = ckpt.manifest;
  const bool same_cuts =
      plan && m.contains("x_cuts") && m.at("x_cuts").size() + 1 == std::size_t(lmp->ranks());
  if (same_cuts) {
    balance_at(*lmp, m.at("x_cuts").get<std::vector<double>>());
  } else if (plan) {
    balance_submerged(*lmp, *plan);
  } else {
    balance_ranks(*lmp);
  }
  if (plan) {
    lmp->commands(
        {tank_end_wall_command(spec, dem, *plan), "timestep " + num(plan->dt_dem), plan->fix_command});
    lmp->commands(psm_cuts_commands(*lmp, geo, *plan,
                                    same_cuts ? m.value("cuts_ratio", kGrainInColumns) : kGrainInColumns));
    restore_coupling(*lmp, ckpt);
  }
  // fix runout/psm_cuts exists on several ranks only and holds no state of the run's (its cuts and ratio are
  // in the manifest): a checkpoint of another rank count (--other-ranks) may lack it or have it.
  const auto without_cuts = [](std::vector<std::string> fixes) {
    fixes.erase(std::remove(fixes.begin(), fixes.end(), std::string(kPsmCutsFix) + " runout/psm_cuts"),
                fixes.end());
    return fixes;
  };
  const std::vector<std::string> expected =
      without_cuts(ckpt.manifest.at("fixes").get<std::vector<std::string>>());
  const std::vector<std::string> have = without_cuts(fix_list(*lmp));
  if (have != expected) {
    std::string a, b;
    for (const auto& f : expected) a += (a.empty() ? "" : ", ") + f;
    for (const auto& f : have) b += (b.empty() ? "" : ", ") + f;
    throw SimulationError("the resumed instance's fixes (" + b + ") are not those of the checkpoint (" + a +
                          ")");
  }
  return lmp;
}

}  // namespace runout
