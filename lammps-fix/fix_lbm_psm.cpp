#include "lammps-fix/fix_lbm_psm.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"
#include "neighbor.h"
#include "update.h"

namespace runout {

using namespace LAMMPS_NS;

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
/// CPU seconds of this process (its threads together): the work done, unlike the wall time not counting
/// the time the scheduler gave to other processes (fix runout/psm_cuts's cost measurement).
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

FixLbmPsm::FixLbmPsm(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  std::vector<std::string> words;
  for (int i = 3; i < narg; ++i) words.emplace_back(arg[i]);
  try {
    params_ = parse_lbm_psm_args(words);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  if (!atom->sphere_flag) fail("needs atom_style sphere (radius, rmass, omega, torque)");
  nevery = 1;
  decomposed_ = comm->nprocs > 1;
  comm_reverse = 3;  // fx, fy, torque of a ghost atom's load
  comm_forward = 3;
}

FixLbmPsm::~FixLbmPsm() = default;

int FixLbmPsm::setmask() {
  // Several ranks: after a neighbour-list build (atoms may have migrated), see to their loads.
  return FixConst::POST_FORCE | FixConst::END_OF_STEP | (decomposed_ ? FixConst::POST_NEIGHBOR : 0);
}

void FixLbmPsm::post_neighbor() {
  if (!decomposed_ || lammps_cuts() == load_cuts_) return;
  // The cuts moved since the loads were stored (balance, fix balance): an atom may have gone to a rank that
  // held it neither as owned nor as ghost at the fluid step. Every rank gets every tag's load from the rank
  // that owned it then (the others add zeros: exact).
  const auto t0 = Clock::now();
  std::vector<double> mine(3 * by_tag_.size(), 0.0), all(mine.size(), 0.0);
  for (long tag : owned_tags_) {
    const auto t = static_cast<std::size_t>(tag);
    if (t >= by_tag_.size()) continue;  // no load stored for it
    mine[3 * t] = by_tag_[t].fx;
    mine[3 * t + 1] = by_tag_[t].fy;
    mine[3 * t + 2] = by_tag_[t].torque;
  }
  MPI_Allreduce(mine.data(), all.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, world);
  for (std::size_t t = 0; t < by_tag_.size(); ++t) by_tag_[t] = {all[3 * t], all[3 * t + 1], all[3 * t + 2]};
  load_cuts_ = lammps_cuts();
  timers_.comm_s += since(t0);
}

void FixLbmPsm::fail(const std::string& message, bool this_rank_only) {
  const std::string text = "fix lbm/psm: " + message;
  // The screen is off in runout's instances: say it on stderr too, then end the run the LAMMPS way.
  if (comm->me == 0 || this_rank_only) std::fprintf(stderr, "runout: %s\n", text.c_str());
  if (this_rank_only && comm->nprocs > 1) error->one(FLERR, text);
  error->all(FLERR, text);
}

void FixLbmPsm::decompose(lbm::SolverConfig& config) {
  const int* grid = comm->procgrid;
  if (grid[1] != 1 || grid[2] != 1)
    fail("on several MPI ranks the lattice follows a Px x 1 x 1 processor grid only; this run's grid is " +
         std::to_string(grid[0]) + " x " + std::to_string(grid[1]) + " x " + std::to_string(grid[2]) +
         " (use `processors * 1 1`; docs/fix_lbm_psm.md)");
  if (params_.xbound == FluidBound::periodic)
    fail("xbound periodic runs on one MPI rank only (this run has " + std::to_string(comm->nprocs) + ")");
  const int px = grid[0];
  const std::vector<int> cuts = lammps_cuts();
  for (int k = 0; k < px; ++k)
    if (cuts[k + 1] <= cuts[k])
      fail("the subdomain of x slab " + std::to_string(k) + " holds no lattice column (cuts at columns " +
           std::to_string(cuts[k]) + " and " + std::to_string(cuts[k + 1]) + " of " +
           std::to_string(params_.nx) + "): use fewer ranks or a finer lattice");
  cuts_ = cuts;
  const int me = comm->myloc[0];
  const bool ghost_left = me > 0, ghost_right = me < px - 1;
  block_.first = cuts[me];
  block_.owned = cuts[me + 1] - cuts[me];
  block_.col0 = block_.first - (ghost_left ? 1 : 0);
  block_.left = ghost_left ? comm->procneigh[0][0] : -1;
  block_.right = ghost_right ? comm->procneigh[0][1] : -1;
  config.nx = block_.owned + (ghost_left ? 1 : 0) + (ghost_right ? 1 : 0);
  config.ghost_column = {ghost_left, ghost_right};
}

std::vector<int> FixLbmPsm::lammps_cuts() const {
  // The cut of slab k: LAMMPS's subdomain boundary boxlo + xsplit[k] * prd, to the nearest lattice face (the
  // lattice may reach beyond the box: the outer slabs take what lies outside).
  const int px = comm->procgrid[0];
  std::vector<int> cuts(static_cast<std::size_t>(px) + 1);
  for (int k = 0; k <= px; ++k) {
    const double x = domain->boxlo[0] + comm->xsplit[k] * domain->prd[0];
    const long c = std::lround((x - params_.x0) / params_.dx);
    cuts[k] = k == 0 ? 0 : k == px ? params_.nx : static_cast<int>(std::clamp(c, 0L, long{params_.nx}));
  }
  return cuts;
}

void FixLbmPsm::follow_cuts() {
  if (!decomposed_ || !solver_ || lammps_cuts() == cuts_) return;
  // LAMMPS moved its subdomains (balance, fix balance, change_box): the whole lattice to every rank, then
  // each takes its new block. Rare (at most at every rebalancing), so the simplest exchange.
  const auto t0 = Clock::now();
  const lbm::Solver& old = *solver_;
  const int ny = old.ny(), per_column = 9 * ny, nprocs = comm->nprocs;
  std::vector<double> mine(static_cast<std::size_t>(block_.owned) * per_column);
  old.copy_columns_out(block_.first - block_.col0, block_.owned, mine.data());
  const int block[2] = {block_.first, block_.owned};
  std::vector<int> blocks(2 * static_cast<std::size_t>(nprocs));
  MPI_Allgather(block, 2, MPI_INT, blocks.data(), 2, MPI_INT, world);
  std::vector<int> counts(nprocs), displs(nprocs);
  for (int r = 0; r < nprocs; ++r) {
    counts[r] = blocks[2 * r + 1] * per_column;
    displs[r] = blocks[2 * r] * per_column;
  }
  std::vector<double> all(static_cast<std::size_t>(params_.nx) * per_column);
  MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), counts.data(),
                 displs.data(), MPI_DOUBLE, world);
  const long step = old.step_count();
  lbm::SolverConfig config = setup_.config;
  decompose(config);
  auto fresh = std::make_unique<lbm::Solver>(config);
  fresh->copy_columns_in(0, config.nx, &all[static_cast<std::size_t>(block_.col0) * per_column]);
  fresh->set_step_count(step);
  enable_coupling(*fresh);
  if (params_.coupling == FluidCoupling::ibb) {
    // The new block's solid nodes of the last fluid step (its next step's previous geometry, for the
    // covered and uncovered nodes), from every rank's discs of that step: the block may hold columns that
    // no disc of this rank's last mapping reached.
    const std::vector<MappedDisc> all_discs = gathered_discs(false, true);
    lbm::IbbField& field = fresh->ibb();
    field.clear();
    const double lo = block_.col0, hi = block_.col0 + config.nx;
    int k = 0;
    for (const MappedDisc& d : all_discs) {
      if (d.cx + d.r < lo || d.cx - d.r > hi) continue;
      field.add_disc(k++, d.cx - block_.col0, d.cy, d.r, d.vx, d.vy, d.omega, d.tag);
    }
    fresh->map_ibb();
  }
  solver_ = std::move(fresh);
  timers_.halo_s += since(t0);
}

void FixLbmPsm::raise_ghost_cutoff() {
  double rmax = 0.0;
  for (int i = 0; i < atom->nlocal; ++i)
    if (atom->mask[i] & groupbit) rmax = std::max(rmax, atom->radius[i]);
  double all = 0.0;
  MPI_Allreduce(&rmax, &all, 1, MPI_DOUBLE, MPI_MAX, world);
  // A disc overlaps this block + its ghost column when its centre is within r_h + 1.5 cells of the
  // subdomain (the cuts round to the nearest face); atoms move up to half the skin between neighbour lists.
  const double needed = params_.hradius * all + 2.0 * params_.dx + neighbor->skin;
  comm->cutghostuser = std::max(comm->cutghostuser, needed);
}

void FixLbmPsm::prepare() {
  const double dt = update->dt;
  if (solver_) {
    if (dt != dt_dem_)
      fail("the DEM time step changed from " + std::to_string(dt_dem_) + " to " + std::to_string(dt) +
           " s after the fluid was set up: define the fix after the timestep command");
    follow_cuts();  // balance between runs
    return;
  }
  try {
    setup_ = make_lbm_psm_setup(params_, dt);
  } catch (const std::exception& e) {  // std::invalid_argument, lbm::ParameterError
    fail(e.what());
  }
  lbm::SolverConfig config = setup_.config;  // setup_.config stays the whole lattice's
  if (decomposed_) decompose(config);
  try {
    solver_ = std::make_unique<lbm::Solver>(config);
    solver_->init_equilibrium(1.0, 0.0, 0.0);
    enable_coupling(*solver_);
  } catch (const std::exception& e) {  // std::invalid_argument, lbm::ParameterError, std::bad_alloc
    fail(e.what());
  }
  dt_dem_ = dt;
  nevery = setup_.substeps;
}

void FixLbmPsm::enable_coupling(lbm::Solver& s) const {
  if (params_.coupling == FluidCoupling::ibb) {
    s.enable_ibb();
  } else {
    s.enable_psm(params_.weighting);
  }
}

lbm::Solver& FixLbmPsm::solver() {
  if (!solver_) fail("the fluid is not set up yet (before the first run)");
  return *solver_;
}

const lbm::Solver& FixLbmPsm::solver() const {
  if (!solver_) throw std::logic_error("fix lbm/psm: the fluid is not set up yet");
  return *solver_;
}

void FixLbmPsm::init() {
  prepare();
  if (decomposed_) raise_ghost_cutoff();
}

void FixLbmPsm::setup(int vflag) { post_force(vflag); }

void FixLbmPsm::post_force(int /*vflag*/) {
  const auto t0 = Clock::now();
  double** f = atom->f;
  double** torque = atom->torque;
  const int* mask = atom->mask;
  const auto* tag = atom->tag;
  const double* radius = atom->radius;
  const double buoyancy = params_.rho * kPi * params_.buoyancy_g;  // times r^2: per metre of depth
  applied_sum_ = {0.0, 0.0};
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const auto t = static_cast<std::size_t>(tag[i]);
    if (t < by_tag_.size()) {
      const Load& l = by_tag_[t];
      f[i][0] += l.fx;
      f[i][1] += l.fy;
      torque[i][2] += l.torque;
      applied_sum_[0] += l.fx;
      applied_sum_[1] += l.fy;
    }
    f[i][1] += buoyancy * radius[i] * radius[i];
  }
  if (remaining_substeps_ > 0) --remaining_substeps_;
  timers_.exchange_s += since(t0);
}

void FixLbmPsm::end_of_step() {
  const double cpu0 = process_cpu_s();
  fluid_step();
  timers_.step_cpu_s += process_cpu_s() - cpu0;
}

void FixLbmPsm::fluid_step() {
  follow_cuts();  // fix balance during the run
  lbm::Solver& s = solver();
  const lbm::Units& u = setup_.units;
  const bool ibb = params_.coupling == FluidCoupling::ibb;
  lbm::PsmField* psm = ibb ? nullptr : &s.psm();
  lbm::IbbField* field = ibb ? &s.ibb() : nullptr;
  // 1. Mapping: discs of the group at this instant (full-step velocities), hydrodynamic radius. (ibb: the
  //    solid nodes and cut links are built inside the fluid step, so its timer holds them.) Several ranks:
  //    the ghosts' velocities are the half-step ones of the step's forward communication (sent after the
  //    first half kick), so the owners' full-step velocities are sent once more.
  auto t0 = Clock::now();
  if (decomposed_) {
    comm->forward_comm();
    timers_.comm_s += since(t0);
    t0 = Clock::now();
  }
  double cpu0 = process_cpu_s();
  if (ibb) {
    field->clear();
  } else {
    psm->clear();
  }
  tag_of_particle_.clear();
  local_of_mapped_.clear();
  mapped_.clear();
  const double to_lattice_v = u.dt() / u.dx();
  const double nx = params_.nx, ny = params_.ny;
  const bool px = params_.xbound == FluidBound::periodic, py = params_.ybound == FluidBound::periodic;
  // Several ranks: owned and ghost atoms, less the periodic images in y (their owner's disc is mapped with
  // the lattice's own periodic wrap), on the block's columns [col0, col0 + local nx).
  const int nall = atom->nlocal + (decomposed_ ? atom->nghost : 0);
  const double block_lo = block_.col0, block_hi = block_.col0 + s.nx();
  for (int i = 0; i < nall; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    if (i >= atom->nlocal && (atom->x[i][1] < domain->boxlo[1] || atom->x[i][1] >= domain->boxhi[1]))
      continue;
    double cx = lattice_x(atom->x[i][0]), cy = lattice_y(atom->x[i][1]);
    const double r = params_.hradius * atom->radius[i] / params_.dx;
    if (!std::isfinite(cx) || !std::isfinite(cy))
      fail("grain " + std::to_string(static_cast<long>(atom->tag[i])) +
           " has a non-finite position at step " + std::to_string(static_cast<long long>(update->ntimestep)));
    if (px) cx -= nx * std::floor(cx / nx);
    if (py) cy -= ny * std::floor(cy / ny);
    if (cx + r < 0.0 || cx - r > nx || cy + r < 0.0 || cy - r > ny) continue;  // outside the fluid
    if (decomposed_ && (cx + r < block_lo || cx - r > block_hi)) continue;     // outside this block
    const int k = static_cast<int>(tag_of_particle_.size());
    tag_of_particle_.push_back(static_cast<long>(atom->tag[i]));
    local_of_mapped_.push_back(i);
    const MappedDisc d{static_cast<long>(atom->tag[i]),
                       cx,
                       cy,
                       r,
                       atom->v[i][0] * to_lattice_v,
                       atom->v[i][1] * to_lattice_v,
                       atom->omega[i][2] * u.dt()};
    mapped_.push_back(d);
    if (ibb) {
      field->add_disc(k, d.cx - block_.col0, d.cy, d.r, d.vx, d.vy, d.omega, ibb_key(d.tag));
    } else {
      psm->add_disc(k, d.cx - block_.col0, d.cy, d.r, d.vx, d.vy, d.omega);
    }
  }
  if (psm)
    psm->finalize();  // merge and order the covered cells here, so that the mapping timer holds all of it
  timers_.mapping_s += since(t0);
  timers_.mapping_cpu_s += process_cpu_s() - cpu0;

  // 2. The fluid step; a scan every `check` steps for the largest lattice speed (lbmcore's own check
  //    stops the run at vlimit).
  if (decomposed_ && ibb) {
    // Moving discs across a cut: the refill of an uncovered edge node averages its ghost neighbour's
    // density (all 9 populations, kWhole), and the neighbour's edge nodes read the refilled node (kEdge
    // after the refill).
    exchange_halo(static_cast<int>(lbm::Solver::HaloPart::kWhole));
    t0 = Clock::now();
    s.prepare_ibb_step();
    timers_.fluid_s += since(t0);
    exchange_halo(static_cast<int>(lbm::Solver::HaloPart::kEdge));
  } else if (decomposed_ && s.halo_edge_due()) {
    exchange_halo(static_cast<int>(lbm::Solver::HaloPart::kEdge));
  }
  t0 = Clock::now();
  cpu0 = process_cpu_s();
  try {
    s.step();
  } catch (const lbm::InstabilityError& e) {
    std::ostringstream msg;
    msg.precision(6);
    const int gi = e.i() + block_.col0;  // the whole lattice's column
    msg << "the fluid went unstable at fluid step " << e.step() << " (DEM step " << update->ntimestep
        << "): cell (" << gi << ", " << e.j() << ") at x = " << params_.x0 + (gi + 0.5) * params_.dx
        << " m, y = " << params_.y0 + (e.j() + 0.5) * params_.dx << " m, value " << e.value() << " ("
        << e.what() << "); " << u.describe()
        << ". Lower the lattice velocity (smaller dx or tau, or a finer DEM step with substeps) or add les "
           "yes";
    fail(msg.str(), true);
  }
  timers_.fluid_s += since(t0);
  timers_.fluid_cpu_s += process_cpu_s() - cpu0;
  if (decomposed_ && s.halo_return_due()) exchange_halo(static_cast<int>(lbm::Solver::HaloPart::kPushed));
  t0 = Clock::now();
  if (s.step_count() % params_.check == 0) {
    // lbmcore's own check scanned the lattice in this step (same interval): take its maximum.
    double umax = s.scanned_step() == s.step_count() ? s.scanned_max_velocity() : s.max_velocity();
    if (decomposed_) {
      const double mine = umax;
      MPI_Allreduce(&mine, &umax, 1, MPI_DOUBLE, MPI_MAX, world);
      timers_.comm_s += since(t0);
    }
    max_lattice_velocity_ = std::max(max_lattice_velocity_, umax);
  }
  if (!decomposed_) timers_.fluid_s += since(t0);
  ++timers_.fluid_steps;

  // 3. Loads by tag (physical units) for the next sub-steps.
  t0 = Clock::now();
  const auto& loads = ibb ? field->loads() : psm->loads();
  const auto max_tag = static_cast<std::size_t>(atom->map_tag_max);
  if (by_tag_.size() < max_tag + 1) by_tag_.resize(max_tag + 1);
  std::fill(by_tag_.begin(), by_tag_.end(), Load{});
  stored_sum_ = {0.0, 0.0};
  if (decomposed_) {
    // This rank's share of each mapped disc's load at its local atom; the ghosts' shares summed to their
    // owners (reverse comm), the sums back to every ghost copy (forward comm).
    const int nall_now = atom->nlocal + atom->nghost;
    hydro_.assign(3 * static_cast<std::size_t>(nall_now), 0.0);
    for (std::size_t k = 0; k < local_of_mapped_.size() && k < loads.size(); ++k) {
      double* h = &hydro_[3 * static_cast<std::size_t>(local_of_mapped_[k])];
      h[0] += u.force_to_physical(loads[k].fx);
      h[1] += u.force_to_physical(loads[k].fy);
      h[2] += u.torque_to_physical(loads[k].torque);
    }
    timers_.exchange_s += since(t0);
    t0 = Clock::now();
    comm->reverse_comm_fix(this, 3);
    comm->forward_comm_fix(this, 3);
    timers_.comm_s += since(t0);
    t0 = Clock::now();
    owned_tags_.clear();
    load_cuts_ = cuts_;
    for (int i = 0; i < nall_now; ++i) {
      if (!(atom->mask[i] & groupbit)) continue;
      if (i < atom->nlocal) owned_tags_.push_back(static_cast<long>(atom->tag[i]));
      const double* h = &hydro_[3 * static_cast<std::size_t>(i)];
      Load& l = by_tag_[static_cast<std::size_t>(atom->tag[i])];
      l = {h[0], h[1], h[2]};
      if (!std::isfinite(l.fx) || !std::isfinite(l.fy) || !std::isfinite(l.torque))
        fail("non-finite hydrodynamic force on grain " + std::to_string(static_cast<long>(atom->tag[i])) +
                 " at DEM step " + std::to_string(static_cast<long long>(update->ntimestep)) + "; " +
                 u.describe(),
             true);
      if (i < atom->nlocal) {
        stored_sum_[0] += l.fx;
        stored_sum_[1] += l.fy;
      }
    }
    remaining_substeps_ = setup_.substeps;
    timers_.exchange_s += since(t0);
    return;
  }
  for (std::size_t k = 0; k < tag_of_particle_.size() && k < loads.size(); ++k) {
    Load& l = by_tag_[static_cast<std::size_t>(tag_of_particle_[k])];
    l.fx = u.force_to_physical(loads[k].fx);
    l.fy = u.force_to_physical(loads[k].fy);
    l.torque = u.torque_to_physical(loads[k].torque);
    if (!std::isfinite(l.fx) || !std::isfinite(l.fy) || !std::isfinite(l.torque))
      fail("non-finite hydrodynamic force on grain " + std::to_string(tag_of_particle_[k]) + " at DEM step " +
           std::to_string(static_cast<long long>(update->ntimestep)) + "; " + u.describe());
    stored_sum_[0] += l.fx;
    stored_sum_[1] += l.fy;
  }
  remaining_substeps_ = setup_.substeps;
  timers_.exchange_s += since(t0);
}

int FixLbmPsm::pack_reverse_comm(int n, int first, double* buf) {
  int m = 0;
  for (int i = first; i < first + n; ++i)
    for (int d = 0; d < 3; ++d) buf[m++] = hydro_[3 * static_cast<std::size_t>(i) + d];
  return m;
}

void FixLbmPsm::unpack_reverse_comm(int n, int* list, double* buf) {
  int m = 0;
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) hydro_[3 * static_cast<std::size_t>(list[k]) + d] += buf[m++];
}

int FixLbmPsm::pack_forward_comm(int n, int* list, double* buf, int /*pbc_flag*/, int* /*pbc*/) {
  int m = 0;
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) buf[m++] = hydro_[3 * static_cast<std::size_t>(list[k]) + d];
  return m;
}

void FixLbmPsm::unpack_forward_comm(int n, int first, double* buf) {
  int m = 0;
  for (int i = first; i < first + n; ++i)
    for (int d = 0; d < 3; ++d) hydro_[3 * static_cast<std::size_t>(i) + d] = buf[m++];
}

void FixLbmPsm::exchange_halo(int part_index) {
  const auto t0 = Clock::now();
  lbm::Solver& s = *solver_;
  const auto part = static_cast<lbm::Solver::HaloPart>(part_index);
  const auto n = static_cast<std::size_t>(s.halo_size(part));
  const int neighbour[2] = {block_.left, block_.right};
  const lbm::Side side[2] = {lbm::Side::kLeft, lbm::Side::kRight};
  MPI_Request req[4];
  int nreq = 0;
  for (int k = 0; k < 2; ++k) {
    if (neighbour[k] < 0) continue;
    halo_out_[k].resize(n);
    halo_in_[k].resize(n);
    s.pack_halo(side[k], part, halo_out_[k].data());
    // Tag: the direction of travel, so that the two messages between a pair never match each other.
    MPI_Irecv(halo_in_[k].data(), static_cast<int>(n), MPI_DOUBLE, neighbour[k], 1 - k, world, &req[nreq++]);
    MPI_Isend(halo_out_[k].data(), static_cast<int>(n), MPI_DOUBLE, neighbour[k], k, world, &req[nreq++]);
  }
  MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE);
  for (int k = 0; k < 2; ++k)
    if (neighbour[k] >= 0) s.unpack_halo(side[k], part, halo_in_[k].data());
  timers_.halo_s += since(t0);
}

const lbm::Solver& FixLbmPsm::lattice() const {
  if (!decomposed_) return solver();
  if (!whole_) throw std::logic_error("fix lbm/psm: the lattice was not gathered to this rank");
  return *whole_;
}

void FixLbmPsm::gather_lattice() {
  if (!decomposed_) return;
  const lbm::Solver& s = solver();
  const int ny = s.ny(), per_column = 9 * ny;
  const int ghost_left = block_.first - block_.col0;
  std::vector<double> mine(static_cast<std::size_t>(block_.owned) * per_column);
  s.copy_columns_out(ghost_left, block_.owned, mine.data());
  const int nprocs = comm->nprocs;
  const int block[2] = {block_.first, block_.owned};
  std::vector<int> blocks(2 * static_cast<std::size_t>(nprocs));
  MPI_Gather(block, 2, MPI_INT, blocks.data(), 2, MPI_INT, 0, world);
  std::vector<int> counts(nprocs), displs(nprocs);
  for (int r = 0; r < nprocs; ++r) {
    counts[r] = blocks[2 * r + 1] * per_column;
    displs[r] = blocks[2 * r] * per_column;
  }
  std::vector<double> all;
  if (comm->me == 0) all.resize(static_cast<std::size_t>(params_.nx) * per_column);
  MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), counts.data(),
              displs.data(), MPI_DOUBLE, 0, world);
  // The owned discs of the last mapping, for the coverage of the whole lattice, in tag order (the same
  // whatever the rank count).
  const std::vector<MappedDisc> all_discs = gathered_discs(true, false);
  if (comm->me != 0) return;
  if (!whole_) {
    whole_ = std::make_unique<lbm::Solver>(setup_.config);
    enable_coupling(*whole_);
  }
  whole_->copy_columns_in(0, params_.nx, all.data());
  whole_->set_step_count(s.step_count());
  if (params_.coupling == FluidCoupling::ibb) {
    // The covered nodes of the last step (is_covered(), the fields' solid cells), as one rank has them.
    lbm::IbbField& field = whole_->ibb();
    field.clear();
    for (std::size_t k = 0; k < all_discs.size(); ++k) {
      const MappedDisc& d = all_discs[k];
      field.add_disc(static_cast<int>(k), d.cx, d.cy, d.r, d.vx, d.vy, d.omega, d.tag);
    }
    whole_->map_ibb();
    return;
  }
  lbm::PsmField& field = whole_->psm();
  field.clear();
  for (std::size_t k = 0; k < all_discs.size(); ++k) {
    const MappedDisc& d = all_discs[k];
    field.add_disc(static_cast<int>(k), d.cx, d.cy, d.r, d.vx, d.vy, d.omega);
  }
  field.finalize();
}

std::vector<FixLbmPsm::MappedDisc> FixLbmPsm::gathered_discs(bool owned_only, bool to_all) {
  std::vector<double> mine;
  for (std::size_t k = 0; k < mapped_.size(); ++k) {
    if (owned_only && local_of_mapped_[k] >= atom->nlocal) continue;
    const MappedDisc& d = mapped_[k];
    mine.insert(mine.end(), {static_cast<double>(d.tag), d.cx, d.cy, d.r, d.vx, d.vy, d.omega});
  }
  const int nprocs = comm->nprocs, n = static_cast<int>(mine.size());
  std::vector<int> counts(nprocs), displs(nprocs);
  if (to_all)
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  else
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  int total = 0;
  for (int r = 0; r < nprocs; ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<double> all(to_all || comm->me == 0 ? static_cast<std::size_t>(total) : 0);
  if (to_all)
    MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, world);
  else
    MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, world);
  std::vector<MappedDisc> discs;
  for (std::size_t k = 0; k + 6 < all.size(); k += 7)
    discs.push_back(
        {static_cast<long>(all[k]), all[k + 1], all[k + 2], all[k + 3], all[k + 4], all[k + 5], all[k + 6]});
  const auto by_tag = [](const MappedDisc& a, const MappedDisc& b) { return a.tag < b.tag; };
  std::sort(discs.begin(), discs.end(), by_tag);
  discs.erase(std::unique(discs.begin(), discs.end(),
                          [](const MappedDisc& a, const MappedDisc& b) { return a.tag == b.tag; }),
              discs.end());
  return discs;
}

FixLbmPsm::State FixLbmPsm::state() const {
  return {by_tag_, remaining_substeps_, stored_sum_, applied_sum_, timers_, max_lattice_velocity_, mapped_};
}

FixLbmPsm::State FixLbmPsm::global_state() {
  State st = state();
  if (!decomposed_) return st;
  // Loads: each tag's from its owner (the other ranks add zeros: the sum is exact).
  std::vector<double> mine(3 * by_tag_.size(), 0.0), all(mine.size(), 0.0);
  for (int i = 0; i < atom->nlocal; ++i) {
    const auto t = static_cast<std::size_t>(atom->tag[i]);
    if (t >= by_tag_.size()) continue;
    mine[3 * t] = by_tag_[t].fx;
    mine[3 * t + 1] = by_tag_[t].fy;
    mine[3 * t + 2] = by_tag_[t].torque;
  }
  MPI_Reduce(mine.data(), all.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, 0, world);
  for (std::size_t t = 0; t < st.by_tag.size(); ++t)
    st.by_tag[t] = {all[3 * t], all[3 * t + 1], all[3 * t + 2]};
  double sums[4] = {stored_sum_[0], stored_sum_[1], applied_sum_[0], applied_sum_[1]}, total[4] = {};
  MPI_Reduce(sums, total, 4, MPI_DOUBLE, MPI_SUM, 0, world);
  st.stored_sum = {total[0], total[1]};
  st.applied_sum = {total[2], total[3]};
  // The discs their owners mapped, in tag order.
  st.mapped = gathered_discs(true, false);
  return st;
}

void FixLbmPsm::restore(lbm::Solver&& solver, State state) {
  if (solver_) fail("restore: the fluid is already set up (restore before the first run)");
  LbmPsmSetup setup;
  try {
    setup = make_lbm_psm_setup(params_, update->dt);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  // The saved lattice must be the one this fix command makes at this DEM step; anything else would
  // continue another run.
  const lbm::SolverConfig& c = solver.config();
  if (c.nx != setup.config.nx || c.ny != setup.config.ny || c.collision.tau != setup.config.collision.tau ||
      c.collision.op != setup.config.collision.op || c.precision != setup.config.precision)
    fail("restore: the saved lattice (" + std::to_string(c.nx) + " x " + std::to_string(c.ny) + ", tau " +
         std::to_string(c.collision.tau) + ") is not the one of this fix (" +
         std::to_string(setup.config.nx) + " x " + std::to_string(setup.config.ny) + ", tau " +
         std::to_string(setup.config.collision.tau) + ")");
  setup_ = std::move(setup);
  if (decomposed_) {
    // This rank's block of the whole saved lattice (ghost columns included).
    lbm::SolverConfig config = setup_.config;
    decompose(config);
    auto block = std::make_unique<lbm::Solver>(config);
    std::vector<double> columns(static_cast<std::size_t>(config.nx) * 9 * config.ny);
    solver.copy_columns_out(block_.col0, config.nx, columns.data());
    block->copy_columns_in(0, config.nx, columns.data());
    block->set_step_count(solver.step_count());
    solver_ = std::move(block);
  } else {
    solver_ = std::make_unique<lbm::Solver>(std::move(solver));
  }
  enable_coupling(*solver_);
  // The coverage of the last fluid step, in its order: the same cells and fractions (ibb: the same solid
  // nodes, the next step's previous geometry) as the saved run held.
  const bool ibb = params_.coupling == FluidCoupling::ibb;
  if (ibb) {
    solver_->ibb().clear();
  } else {
    solver_->psm().clear();
  }
  tag_of_particle_.clear();
  local_of_mapped_.clear();
  if (decomposed_) {
    // The saved discs that overlap this block, with their local atoms (ghost or owned) where there are.
    std::vector<MappedDisc> here;
    const double lo = block_.col0, hi = block_.col0 + solver_->nx();
    for (const MappedDisc& d : state.mapped) {
      if (d.cx + d.r < lo || d.cx - d.r > hi) continue;
      const int i = atom->map(static_cast<tagint>(d.tag));
      if (i < 0) continue;  // not on this rank: its coverage cannot reach the block either
      here.push_back(d);
      local_of_mapped_.push_back(i);
    }
    state.mapped = std::move(here);
  }
  for (std::size_t k = 0; k < state.mapped.size(); ++k) {
    const MappedDisc& d = state.mapped[k];
    tag_of_particle_.push_back(d.tag);
    if (ibb) {
      solver_->ibb().add_disc(static_cast<int>(k), d.cx - block_.col0, d.cy, d.r, d.vx, d.vy, d.omega,
                              ibb_key(d.tag));
    } else {
      solver_->psm().add_disc(static_cast<int>(k), d.cx - block_.col0, d.cy, d.r, d.vx, d.vy, d.omega);
    }
  }
  if (ibb) {
    solver_->map_ibb();
  } else {
    solver_->psm().finalize();
  }
  mapped_ = std::move(state.mapped);
  by_tag_ = std::move(state.by_tag);
  remaining_substeps_ = state.remaining_substeps;
  stored_sum_ = state.stored_sum;
  applied_sum_ = state.applied_sum;
  if (decomposed_ && comm->me != 0) stored_sum_ = applied_sum_ = {0.0, 0.0};  // the global sums: rank 0's
  if (decomposed_) {
    // by_tag_ is every tag's load on every rank already. Without this, the setup's post_neighbor saw cuts
    // other than those of the (never run) last fluid step and spread the loads of the owned tags of that
    // step, none: every load was zeroed for the rest of the interrupted fluid interval (all 2-rank
    // submerged collapses, at their t = 0 rebuild). If the cuts move before the next fluid step, each tag
    // is spread from the rank that owns it now (one owner per tag, as at a fluid step).
    owned_tags_.clear();
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->mask[i] & groupbit) owned_tags_.push_back(static_cast<long>(atom->tag[i]));
    load_cuts_ = cuts_;
  }
  timers_ = state.timers;
  max_lattice_velocity_ = state.max_lattice_velocity;
  dt_dem_ = update->dt;
  nevery = setup_.substeps;
}

FixLbmPsm::Load FixLbmPsm::load_of(long tag) const {
  const auto t = static_cast<std::size_t>(tag);
  return tag >= 0 && t < by_tag_.size() ? by_tag_[t] : Load{};
}

std::array<double, 2> FixLbmPsm::fluid_momentum() const {
  auto p = solver().total_momentum();
  if (decomposed_) {
    const std::array<double, 2> mine = p;
    MPI_Allreduce(mine.data(), p.data(), 2, MPI_DOUBLE, MPI_SUM, world);
  }
  const lbm::Units& u = setup_.units;
  const double scale = u.rho() * u.dx() * u.dx() * u.dx() / u.dt();  // lattice momentum -> kg m/s per m
  return {p[0] * scale, p[1] * scale};
}

std::array<double, 2> FixLbmPsm::pending_impulse() const {
  // Velocity Verlet: the force of a post_force call gives half its impulse in that step's final kick and half
  // in the next step's first kick. Between steps, the last applied loads still owe half a step, and the
  // stored loads owe one full step per remaining post_force call.
  std::array<double, 2> p{};
  for (int d = 0; d < 2; ++d)
    p[d] =
        0.5 * dt_dem_ * applied_sum_[d] + static_cast<double>(remaining_substeps_) * dt_dem_ * stored_sum_[d];
  if (decomposed_) {
    const std::array<double, 2> mine = p;
    MPI_Allreduce(mine.data(), p.data(), 2, MPI_DOUBLE, MPI_SUM, world);
  }
  return p;
}

}  // namespace runout
