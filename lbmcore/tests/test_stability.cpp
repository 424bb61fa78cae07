// The paper's operating point (tau = 0.504, lattice velocity 0.13) stays stable for the operators the
// paper-scale runs use (MRT, MRT + Smagorinsky), on the doubly periodic double shear layer of the stability
// map (docs/VALIDATION.md). Label validation; ~10 s on one core.
#include <gtest/gtest.h>

#include "lbmcore/errors.hpp"
#include "test_helpers.hpp"

using namespace lbmtest;

namespace {

// 128^2 doubly periodic double shear layer: u_x = U tanh((y - 1/4)/d) below y = 1/2 and U tanh((3/4 - y)/d)
// above (d = 1/30 of the box), perturbed by u_y = 0.05 U sin(2 pi (x + 1/4)); run for 10 convective times
// L / U. "Stable" = no NaN and |u| below max(0.5, 3 U) at every check (every 100 steps).
void run_shear_layer(lbm::Operator op, bool les, double tau, double u) {
  const int n = 128;
  auto c = periodic_box(n, n, op, tau);
  c.collision.les = les;
  c.collision.smagorinsky = 0.1;
  c.check_interval = 100;
  c.max_lattice_velocity = std::max(0.5, 3 * u);
  lbm::Solver s(c);
  const double d = 1.0 / 30.0;
  s.init_equilibrium([&](int i, int j) {
    const double x = (i + 0.5) / n, y = (j + 0.5) / n;
    const double ux = y <= 0.5 ? u * std::tanh((y - 0.25) / d) : u * std::tanh((0.75 - y) / d);
    return lbm::CellMoments{1.0, ux, 0.05 * u * std::sin(2 * M_PI * (x + 0.25))};
  });
  const long steps = static_cast<long>(10.0 * n / u);
  EXPECT_NO_THROW(s.run(steps)) << lbm::to_string(op) << (les ? "+les" : "") << " tau " << tau << " u " << u;
  std::printf("[stability %s%s tau=%.3f u=%.2f] %ld steps, max |u| = %.3f, mass drift %.1e\n",
              lbm::to_string(op).c_str(), les ? "+les" : "", tau, u, s.step_count(), s.max_velocity(),
              s.total_mass() / (n * n) - 1.0);
}

}  // namespace

TEST(Stability, PaperOperatingPointMrt) { run_shear_layer(lbm::Operator::kMrt, false, 0.504, 0.13); }
TEST(Stability, PaperOperatingPointMrtLes) { run_shear_layer(lbm::Operator::kMrt, true, 0.504, 0.13); }

TEST(Stability, UnstableRunIsStoppedWithDiagnosis) {
  // The same flow far outside the map (TRT, tau = 0.5005, u = 0.3) must end with an InstabilityError, not
  // NaNs.
  const int n = 64;
  auto c = periodic_box(n, n, lbm::Operator::kTrt, 0.5005);
  c.check_interval = 50;
  c.max_lattice_velocity = 0.5;
  lbm::Solver s(c);
  s.init_equilibrium([&](int i, int j) {
    const double y = (j + 0.5) / n;
    return lbm::CellMoments{1.0, y <= 0.5 ? 0.3 : -0.3, 0.01 * std::sin(2 * M_PI * (i + 0.5) / n)};
  });
  try {
    s.run(20000);
    FAIL() << "expected InstabilityError";
  } catch (const lbm::InstabilityError& e) {
    std::printf("[stability trt tau=0.5005 u=0.3] stopped: %s\n", e.what());
    EXPECT_GT(e.step(), 0);
    EXPECT_GE(e.i(), 0);
    EXPECT_LT(e.i(), n);
  }
}
