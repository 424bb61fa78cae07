// Interpolated bounce-back (water.coupling "ibb") under a disc resting on the base (issue 16): the smallest
// coupled scene of the collapse's instability. One disc of the quick study's size (R = 2.216 mm, 5.54 cells
// at dx = 0.4 mm; hydrodynamic radius 0.85 R, so a one-node layer of fluid 0.83 cells deep between the base
// and the disc), full weight (no buoyancy), the authors' contact law on the base, the quick case's fluid step
// (tau = 0.50113, MRT + Smagorinsky, 14 DEM steps per fluid step), two-way coupling, in still water.
//
// With the half-way bounce-back fallback for the layer's links (the rule until issue 16) the wall-normal
// momentum of the layer's nodes is a neutral mode that the free disc feeds back (lbmcore ibb.hpp, "Narrow
// gaps"): measured, the largest lattice speed grew by 0.2% per fluid step to 0.18 within 4000 fluid steps and
// the mode lifted the disc 49 um off the base (hydrodynamic force 0.83 of its weight). With the narrow-gap
// rule: 0.003, a limit cycle at the fluid step's Nyquist frequency that remains (docs/FIDELITY.md). Asserted:
// the largest lattice speed over 4000 fluid steps below 0.01; over the last 200 fluid steps (an even number:
// the limit cycle averages out) the base carries the weight to 1% and the mean hydrodynamic force on the disc
// in still water is below 1% of the weight.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "coupled_scene.hpp"
#include "library.h"

namespace runout {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(IbbWallGap, DiscRestingOnTheBaseLeavesTheWaterStill) {
  testing::SceneSpec s;
  s.dx = 4e-4;
  const double r = 2.216e-3, g = 9.81;
  s.width = 32 * s.dx;
  s.height = 22 * s.dx;
  s.tau = 0.5 + 3e-6 * 6.03904e-5 / (s.dx * s.dx);  // the quick case's fluid step, 6.039e-5 s
  s.substeps = 14;
  s.discs = {{0.5 * s.width + 0.3 * s.dx, r + 1e-5, r}};  // released 10 um above the base
  s.extra_fix_words = "collision mrt les yes coupling ibb hradius 0.85 check 1";
  testing::CoupledScene scene(s);
  LammpsSession& lmp = scene.lmp();
  // The authors' law as contact.model "paper_code" writes it (case/dem_setup.cpp, kn 1.6e6 N/m, damping 64).
  const std::string law =
      "hooke 1.6e6 64 tangential linear_nohistory 0.0173 0.53 damping velocity limit_damping";
  lmp.command("fix base all wall/gran granular " + law + " yplane 0 NULL contacts");
  lmp.command("fix gravity all gravity " + num(g) + " vector 0 -1 0");
  scene.run(0);
  const long fluid_steps = 4000, averaged = 200;
  scene.run((fluid_steps - averaged) * s.substeps);
  double base = 0.0, hydro = 0.0;
  for (long k = 0; k < averaged; ++k) {
    scene.run(s.substeps);
    auto** contact = static_cast<double**>(lammps_extract_fix(lmp.lammps(), "base", 1, 2, 0, 0));
    base += contact[0][2] / averaged;
    hydro += scene.fix().load_of(1).fy / averaged;
  }
  const GrainState grains = lmp.gather();
  const double weight = grains.m[0] * g;
  const double umax = scene.fix().max_lattice_velocity_seen();
  std::printf(
      "ibb wall gap: %ld fluid steps, largest lattice speed %.4f; last %ld steps: base / weight %.5f, "
      "hydrodynamic / weight %.2e; disc bottom %.3g um into the base\n",
      fluid_steps, umax, averaged, base / weight, hydro / weight, (grains.r[0] - grains.y[0]) * 1e6);
  EXPECT_LT(umax, 0.01);
  EXPECT_NEAR(base / weight, 1.0, 0.01);
  EXPECT_LT(std::abs(hydro) / weight, 0.01);
  RecordProperty("max_lattice_velocity", std::to_string(umax));
  RecordProperty("base_over_weight", std::to_string(base / weight));
}

}  // namespace
}  // namespace runout
