// fix ID group lbm/psm keyword value ...   (docs/fix_lbm_psm.md)
//
// Couples the discs of the group to a D2Q9 lattice Boltzmann fluid (lbmcore) through partially saturated
// cells (Noble & Torczynski 1998). Every `substeps` DEM steps (end_of_step) the discs are mapped onto the
// lattice with the hydrodynamic radius hradius * r, the fluid takes one step, and the force and torque on
// each disc are stored by atom tag; post_force adds them on every DEM step until the next fluid step
// (explicit sub-cycling: the impulse a disc receives over the sub-steps equals the momentum the fluid
// lost in its step). The fluid carries no gravity; with `buoyancy g` every disc gets rho pi r^2 g upward,
// so that with fix gravity g the grains feel g (1 - rho/rho_s) and the fluid pressure is the excess over
// hydrostatic.
//
// One MPI rank: with several the fix stops at init (the lattice is not decomposed; docs/fix_lbm_psm.md says
// how it would follow LAMMPS's domain decomposition).
//
// Not restart-aware through LAMMPS: the program that owns the instance saves the lattice
// (lbm::Solver::save_checkpoint) and state(), and gives both back to a fresh fix with restore() (runout's
// collapse checkpoints, collapse/checkpoint.hpp).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fix.h"
#include "lammps-fix/lbm_psm_params.hpp"

namespace runout {

namespace lbm {
class Solver;
}

class FixLbmPsm : public LAMMPS_NS::Fix {
 public:
  FixLbmPsm(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  ~FixLbmPsm() override;
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;
  void end_of_step() override;

  /// Hydrodynamic load on one disc [N/m, N m/m], physical units, from the last fluid step.
  struct Load {
    double fx = 0.0, fy = 0.0, torque = 0.0;
  };
  /// Wall time spent in each part of the coupled step since the fix was created.
  struct Timers {
    double mapping_s = 0.0;   // PsmField::clear + add_disc + finalize (ibb: clear + add_disc only)
    double fluid_s = 0.0;     // Solver::step (ibb: with its solid nodes, cut links and refill)
    double exchange_s = 0.0;  // loads to tags, and adding them to the atoms every DEM step
    long fluid_steps = 0;
  };

  // For the program that owns the LAMMPS instance (the collapse driver, tests, the benchmark).
  const LbmPsmParams& params() const { return params_; }
  /// The solver, units and sub-cycling ratio; created on the first init (or by prepare()).
  void prepare();
  bool prepared() const { return static_cast<bool>(solver_); }
  lbm::Solver& solver();
  const lbm::Solver& solver() const;
  const lbm::Units& units() const { return setup_.units; }
  int substeps() const { return setup_.substeps; }
  double dt_fluid() const { return setup_.units.dt(); }
  const Timers& timers() const { return timers_; }
  /// Largest lattice speed found by the scans done every `check` fluid steps.
  double max_lattice_velocity_seen() const { return max_lattice_velocity_; }
  /// Load of the disc with this tag (zero if it has none).
  Load load_of(long tag) const;
  /// Total fluid momentum [kg m/s per m] and the impulse still to be given to the discs by the stored loads
  /// before the next fluid step (for momentum balances).
  std::array<double, 2> fluid_momentum() const;
  std::array<double, 2> pending_impulse() const;
  /// Lattice coordinates of a physical point.
  double lattice_x(double x) const { return (x - params_.x0) / params_.dx; }
  double lattice_y(double y) const { return (y - params_.y0) / params_.dx; }

  /// A disc as the last fluid step mapped it (lattice units: centre, hydrodynamic radius, velocity, spin).
  struct MappedDisc {
    long tag = 0;
    double cx = 0.0, cy = 0.0, r = 0.0, vx = 0.0, vy = 0.0, omega = 0.0;
  };
  /// Everything post_force, end_of_step and the owner's readers use besides the lattice, between two DEM
  /// steps: with the lattice it continues a run exactly.
  struct State {
    std::vector<Load> by_tag;  // loads applied on the next sub-steps (index = atom tag)
    long remaining_substeps = 0;
    std::array<double, 2> stored_sum{}, applied_sum{};
    Timers timers;
    double max_lattice_velocity = 0.0;
    std::vector<MappedDisc> mapped;  // the last mapping: replayed into the PSM field (solid fractions)
  };
  State state() const;
  /// Gives a fix that has not run yet the lattice and state of a saved run (the same fix command and DEM
  /// step; the lattice's grid, operator, precision and tau are checked against this fix's). The PSM coverage
  /// of the last fluid step is rebuilt from state.mapped, so that readers of the solid fraction see what the
  /// saved run saw.
  void restore(lbm::Solver&& solver, State state);

 private:
  void fail(const std::string& message);
  void fluid_step();
  /// PSM or moving interpolated bounce-back discs on s, as the keyword coupling says.
  void enable_coupling(lbm::Solver& s) const;

  LbmPsmParams params_;
  LbmPsmSetup setup_;
  double dt_dem_ = 0.0;
  std::unique_ptr<lbm::Solver> solver_;
  std::vector<Load> by_tag_;  // index = atom tag
  std::vector<long> tag_of_particle_;
  std::vector<MappedDisc> mapped_;       // the discs of the last mapping (state() saves them)
  long remaining_substeps_ = 0;          // DEM steps that will still receive the stored loads
  std::array<double, 2> stored_sum_{};   // sum of the stored loads (their total force)
  std::array<double, 2> applied_sum_{};  // total force added by the last post_force
  Timers timers_;
  double max_lattice_velocity_ = 0.0;
};

}  // namespace runout
