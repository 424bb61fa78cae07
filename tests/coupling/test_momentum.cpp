// No gravity, periodic box: the total momentum of fluid and grains (with the impulse the coupling still
// owes the grains, see FixLbmPsm::pending_impulse) is conserved to < 1e-10 relative per fluid step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coupled_scene.hpp"
#include "lbmcore/solver.hpp"

namespace runout {
namespace {

using testing::total_momentum;

TEST(CoupledMomentum, FluidPlusGrainsConservedPerStepInAPeriodicBox) {
  testing::SceneSpec s;
  s.width = 64e-4;
  s.height = 48e-4;
  s.periodic = true;
  s.dx = 1e-4;
  s.tau = 0.6;
  s.substeps = 7;
  // Three discs (hydrodynamic radius 4 cells) far enough apart not to share cells during the run.
  s.discs = {{16e-4, 12e-4, 5e-4}, {44e-4, 20e-4, 6e-4}, {26e-4, 36e-4, 4.5e-4}};
  testing::CoupledScene scene(s);
  scene.lmp().command("velocity all set 0.02 -0.01 0");  // 0.02 m/s: lattice velocity ~0.07
  scene.lmp().command("set atom 2 omega 0 0 30");
  scene.run(0);
  const auto p0 = total_momentum(scene);
  const double scale = std::hypot(p0[0], p0[1]);
  ASSERT_GT(scale, 0.0);
  double worst = 0.0, grain_change = 0.0;
  const GrainState g0 = scene.lmp().gather();
  auto prev = p0;
  for (int k = 0; k < 150; ++k) {
    scene.run(s.substeps);  // one fluid step
    const auto p = total_momentum(scene);
    worst = std::max(worst, std::hypot(p[0] - prev[0], p[1] - prev[1]) / scale);
    prev = p;
  }
  const GrainState g1 = scene.lmp().gather();
  for (std::size_t i = 0; i < g1.size(); ++i) grain_change += g1.m[i] * std::abs(g1.vx[i] - g0.vx[i]);
  // The exchange is real: the grains lost a sizeable part of their momentum to the fluid.
  EXPECT_GT(grain_change / scale, 0.05);
  EXPECT_LT(worst, 1e-10);
  RecordProperty("worst_relative_change_per_step", std::to_string(worst));
  std::printf("momentum: worst relative change per fluid step %.3g; grains gave %.3g of it to the fluid\n",
              worst, grain_change / scale);
}

}  // namespace
}  // namespace runout
