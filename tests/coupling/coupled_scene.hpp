// A small coupled scene for the fix lbm/psm tests: a LAMMPS instance (discs, no contacts unless asked),
// gravity optional, and the fix over a lattice that covers the LAMMPS box exactly.
#pragma once

#include <mpi.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "case/dem_setup.hpp"
#include "collapse/lammps_session.hpp"
#include "lammps-fix/fix_lbm_psm.h"
#include "lammps.h"
#include "modify.h"

namespace runout::testing {

struct SceneSpec {
  double width = 0.0, height = 0.0;  // box [0, width] x [0, height] [m]
  bool periodic = false;             // all sides periodic (else closed: fluid walls, LAMMPS fixed boundaries)
  double dx = 1e-4;
  double tau = 0.6;
  int substeps = 10;     // DEM steps per fluid step
  double gravity = 0.0;  // fix gravity on the grains and the fix's buoyancy
  double grain_density = 2650.0;
  std::vector<measure::Disc> discs;
  std::string extra_fix_words;  // appended to the fix command (e.g. "collision trt")
  bool x_slabs = false;         // `processors * 1 1`: on several ranks, the Px x 1 grid the fix needs
};

class CoupledScene {
 public:
  explicit CoupledScene(const SceneSpec& s, MPI_Comm comm = MPI_COMM_WORLD) : spec_(s), lmp_(comm, "") {
    const double dt_fluid = (s.tau - 0.5) * s.dx * s.dx / (3.0 * 1e-6);
    const double dt = dt_fluid / s.substeps;
    const double zhalf = 0.5 * (s.width + s.height);
    lmp_.commands(
        {"units si", "dimension 2", "atom_style sphere",
         std::string("boundary ") + (s.periodic ? "p p p" : "f f p"), "atom_modify map array",
         "comm_modify vel yes", s.x_slabs ? "processors * 1 1" : "processors * * 1",
         "region box block 0 " + num(s.width) + " 0 " + num(s.height) + " " + num(-zhalf) + " " + num(zhalf),
         "create_box 1 box"});
    lmp_.create_discs(s.discs, s.grain_density);
    lmp_.commands({"neighbor " + num(s.dx) + " bin", "neigh_modify delay 0 every 1 check yes",
                   "fix integrate all nve/sphere disc", "fix plane all enforce2d", "timestep " + num(dt),
                   "thermo_modify lost error", "thermo 1000000000"});
    if (s.gravity > 0.0) lmp_.command("fix gravity all gravity " + num(s.gravity) + " vector 0 -1 0");
    const int nx = static_cast<int>(std::lround(s.width / s.dx)),
              ny = static_cast<int>(std::lround(s.height / s.dx));
    lmp_.command("fix fluid all lbm/psm dx " + num(s.dx) + " size " + std::to_string(nx) + " " +
                 std::to_string(ny) + " tau " + num(s.tau) + " buoyancy " + num(s.gravity) +
                 (s.periodic ? " xbound periodic ybound periodic" : "") + " " + s.extra_fix_words);
    fix_ = dynamic_cast<FixLbmPsm*>(lmp_.lammps()->modify->fix[lmp_.lammps()->modify->find_fix("fluid")]);
  }

  LammpsSession& lmp() { return lmp_; }
  FixLbmPsm& fix() { return *fix_; }
  /// Runs n DEM steps (setup on the first call).
  void run(long long n) {
    lmp_.command("run " + std::to_string(n) + (first_ ? " post no" : " pre no post no"));
    first_ = false;
  }

 private:
  SceneSpec spec_;
  LammpsSession lmp_;
  FixLbmPsm* fix_ = nullptr;
  bool first_ = true;
};

/// Momentum of fluid + grains + the impulse the fix still owes the grains (its pending sub-step loads): the
/// quantity the coupling conserves per step.
inline std::array<double, 2> total_momentum(CoupledScene& scene) {
  const GrainState g = scene.lmp().gather();
  std::array<double, 2> p = scene.fix().fluid_momentum();
  const auto owed = scene.fix().pending_impulse();
  for (std::size_t i = 0; i < g.size(); ++i) {
    p[0] += g.m[i] * g.vx[i];
    p[1] += g.m[i] * g.vy[i];
  }
  return {p[0] + owed[0], p[1] + owed[1]};
}

}  // namespace runout::testing
