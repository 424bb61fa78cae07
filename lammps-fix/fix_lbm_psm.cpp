#include "lammps-fix/fix_lbm_psm.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"
#include "update.h"

namespace runout {

using namespace LAMMPS_NS;

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

FixLbmPsm::FixLbmPsm(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  std::vector<std::string> words;
  for (int i = 3; i < narg; ++i) words.emplace_back(arg[i]);
  try {
    params_ = parse_lbm_psm_args(words);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  if (comm->nprocs > 1)
    fail("runs on one MPI rank only (this run has " + std::to_string(comm->nprocs) +
         "): the lattice is not decomposed yet (docs/fix_lbm_psm.md)");
  if (!atom->sphere_flag) fail("needs atom_style sphere (radius, rmass, omega, torque)");
  nevery = 1;
}

FixLbmPsm::~FixLbmPsm() = default;

int FixLbmPsm::setmask() { return FixConst::POST_FORCE | FixConst::END_OF_STEP; }

void FixLbmPsm::fail(const std::string& message) {
  const std::string text = "fix lbm/psm: " + message;
  // The screen is off in runout's instances: say it on stderr too, then end the run the LAMMPS way.
  if (comm->me == 0) std::fprintf(stderr, "runout: %s\n", text.c_str());
  error->all(FLERR, text);
}

void FixLbmPsm::prepare() {
  if (comm->nprocs > 1) fail("runs on one MPI rank only (this run has " + std::to_string(comm->nprocs) + ")");
  const double dt = update->dt;
  if (solver_) {
    if (dt != dt_dem_)
      fail("the DEM time step changed from " + std::to_string(dt_dem_) + " to " + std::to_string(dt) +
           " s after the fluid was set up: define the fix after the timestep command");
    return;
  }
  try {
    setup_ = make_lbm_psm_setup(params_, dt);
    solver_ = std::make_unique<lbm::Solver>(setup_.config);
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

void FixLbmPsm::init() { prepare(); }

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

void FixLbmPsm::end_of_step() { fluid_step(); }

void FixLbmPsm::fluid_step() {
  lbm::Solver& s = solver();
  const lbm::Units& u = setup_.units;
  const bool ibb = params_.coupling == FluidCoupling::ibb;
  lbm::PsmField* psm = ibb ? nullptr : &s.psm();
  lbm::IbbField* field = ibb ? &s.ibb() : nullptr;
  // 1. Mapping: discs of the group at this instant (full-step velocities), hydrodynamic radius. (ibb: the
  //    solid nodes and cut links are built inside the fluid step, so its timer holds them.)
  auto t0 = Clock::now();
  if (ibb) {
    field->clear();
  } else {
    psm->clear();
  }
  tag_of_particle_.clear();
  mapped_.clear();
  const double to_lattice_v = u.dt() / u.dx();
  const double nx = params_.nx, ny = params_.ny;
  const bool px = params_.xbound == FluidBound::periodic, py = params_.ybound == FluidBound::periodic;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    double cx = lattice_x(atom->x[i][0]), cy = lattice_y(atom->x[i][1]);
    const double r = params_.hradius * atom->radius[i] / params_.dx;
    if (!std::isfinite(cx) || !std::isfinite(cy))
      fail("grain " + std::to_string(static_cast<long>(atom->tag[i])) +
           " has a non-finite position at step " + std::to_string(static_cast<long long>(update->ntimestep)));
    if (px) cx -= nx * std::floor(cx / nx);
    if (py) cy -= ny * std::floor(cy / ny);
    if (cx + r < 0.0 || cx - r > nx || cy + r < 0.0 || cy - r > ny) continue;  // outside the fluid
    const int k = static_cast<int>(tag_of_particle_.size());
    tag_of_particle_.push_back(static_cast<long>(atom->tag[i]));
    const MappedDisc d{static_cast<long>(atom->tag[i]),
                       cx,
                       cy,
                       r,
                       atom->v[i][0] * to_lattice_v,
                       atom->v[i][1] * to_lattice_v,
                       atom->omega[i][2] * u.dt()};
    mapped_.push_back(d);
    if (ibb) {
      field->add_disc(k, d.cx, d.cy, d.r, d.vx, d.vy, d.omega);
    } else {
      psm->add_disc(k, d.cx, d.cy, d.r, d.vx, d.vy, d.omega);
    }
  }
  if (psm)
    psm->finalize();  // merge and order the covered cells here, so that the mapping timer holds all of it
  timers_.mapping_s += since(t0);

  // 2. The fluid step; a scan every `check` steps for the largest lattice speed (lbmcore's own check
  //    stops the run at vlimit).
  t0 = Clock::now();
  try {
    s.step();
  } catch (const lbm::InstabilityError& e) {
    std::ostringstream msg;
    msg.precision(6);
    msg << "the fluid went unstable at fluid step " << e.step() << " (DEM step " << update->ntimestep
        << "): cell (" << e.i() << ", " << e.j() << ") at x = " << params_.x0 + (e.i() + 0.5) * params_.dx
        << " m, y = " << params_.y0 + (e.j() + 0.5) * params_.dx << " m, value " << e.value() << " ("
        << e.what() << "); " << u.describe()
        << ". Lower the lattice velocity (smaller dx or tau, or a finer DEM step with substeps) or add les "
           "yes";
    fail(msg.str());
  }
  if (s.step_count() % params_.check == 0) {
    // lbmcore's own check scanned the lattice in this step (same interval): take its maximum.
    const double umax = s.scanned_step() == s.step_count() ? s.scanned_max_velocity() : s.max_velocity();
    max_lattice_velocity_ = std::max(max_lattice_velocity_, umax);
  }
  timers_.fluid_s += since(t0);
  ++timers_.fluid_steps;

  // 3. Loads by tag (physical units) for the next sub-steps.
  t0 = Clock::now();
  const auto& loads = ibb ? field->loads() : psm->loads();
  const auto max_tag = static_cast<std::size_t>(atom->map_tag_max);
  if (by_tag_.size() < max_tag + 1) by_tag_.resize(max_tag + 1);
  std::fill(by_tag_.begin(), by_tag_.end(), Load{});
  stored_sum_ = {0.0, 0.0};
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

FixLbmPsm::State FixLbmPsm::state() const {
  return {by_tag_, remaining_substeps_, stored_sum_, applied_sum_, timers_, max_lattice_velocity_, mapped_};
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
  solver_ = std::make_unique<lbm::Solver>(std::move(solver));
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
  for (std::size_t k = 0; k < state.mapped.size(); ++k) {
    const MappedDisc& d = state.mapped[k];
    tag_of_particle_.push_back(d.tag);
    if (ibb) {
      solver_->ibb().add_disc(static_cast<int>(k), d.cx, d.cy, d.r, d.vx, d.vy, d.omega);
    } else {
      solver_->psm().add_disc(static_cast<int>(k), d.cx, d.cy, d.r, d.vx, d.vy, d.omega);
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
  const auto p = solver().total_momentum();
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
  return p;
}

}  // namespace runout
