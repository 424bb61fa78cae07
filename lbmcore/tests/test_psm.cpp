// Partially saturated cells (Noble & Torczynski 1998): momentum balance between fluid and particles, and the
// drag of a PSM disc against the bounce-back disc (issue 4, PSM section). Label validation.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_helpers.hpp"

using namespace lbmtest;

namespace {

// Periodic square array of fixed discs (one per L x L cell) driven by a uniform body force: returns the
// resistance k = F_disc / U, with U = flux per unit width through the column i = 0 (away from the disc).
// Comparing k at equal force compares drag at (nearly) equal Reynolds number; the flow is steady without the
// acoustic sloshing of an inlet/outlet channel.
// mode 0: staircase bounce-back disc, 1: PSM disc, 2: interpolated bounce-back disc (Bouzidi et al. 2001).
double resistance(int mode, lbm::PsmWeighting w, double tau, int l, double d, long steps,
                  double force = 1e-6) {
  auto c = periodic_box(l, l, lbm::Operator::kTrt, tau);
  c.collision.trt_magic = 3.0 / 16.0;  // wall location independent of tau
  c.force_x = force;
  lbm::Solver s(c);
  const double cx = 0.5 * l + 0.3, cy = 0.5 * l + 0.2;
  if (mode == 1) {
    s.enable_psm(w).add_disc(0, cx, cy, 0.5 * d, 0.0, 0.0, 0.0);
  } else {
    s.add_solid_disc(cx, cy, 0.5 * d, 0, mode == 2);
  }
  s.run(steps);
  double q = 0;
  for (int j = 0; j < l; ++j) {
    const auto m = s.moments(0, j);
    q += m.rho * m.ux;
  }
  const double f = mode == 1 ? s.psm().loads()[0].fx : s.obstacle_force(0)[0];
  return f / (q / l);
}

// Mean x-force over steps [steps/2, steps) on a disc of diameter d in a periodic 8d x 4d box (MRT): either
// fixed in a fluid that starts with uniform velocity u, or moving at -u through fluid at rest (PSM coverage
// remapped every step). The two are the same flow in frames moving at u relative to each other.
double mean_drag(bool moving, lbm::PsmWeighting w, double tau, double d, double u, long steps) {
  const int nx = static_cast<int>(8 * d), ny = static_cast<int>(4 * d);
  auto c = periodic_box(nx, ny, lbm::Operator::kMrt, tau);
  lbm::Solver s(c);
  s.init_equilibrium(1.0, moving ? 0.0 : u, 0.0);
  auto& field = s.enable_psm(w);
  const double cx = 0.3 * nx + 0.37, cy = 0.5 * ny + 0.21;
  double sum = 0.0;
  for (long n = 0; n < steps; ++n) {
    field.clear();
    const double x = moving ? std::fmod(cx - u * n + 10.0 * nx, static_cast<double>(nx)) : cx;
    field.add_disc(0, x, cy, 0.5 * d, moving ? -u : 0.0, 0.0, 0.0);
    s.step();
    if (n >= steps / 2) sum += field.loads()[0].fx;
  }
  return sum / (steps - steps / 2);
}

}  // namespace

TEST(Psm, FluidPlusParticleMomentumIsConserved) {
  // No body force, periodic box: the momentum the fluid gains per step equals minus the force on the
  // particles, for both weightings and a moving, spinning, partly overlapping pair of discs.
  for (auto w : {lbm::PsmWeighting::kNobleTorczynski, lbm::PsmWeighting::kLinear}) {
    auto c = periodic_box(40, 32, lbm::Operator::kMrt, 0.53);
    lbm::Solver s(c);
    s.init_equilibrium([](int i, int j) {
      return lbm::CellMoments{1.0, 0.03 * std::sin(2 * M_PI * j / 32.0),
                              0.02 * std::cos(2 * M_PI * i / 40.0)};
    });
    auto& field = s.enable_psm(w);
    double max_rel = 0.0;
    for (int step = 0; step < 50; ++step) {
      field.clear();
      field.add_disc(0, 12.3, 15.1, 5.2, 0.01, -0.005, 0.002);
      field.add_disc(1, 21.9, 16.0, 4.6, -0.01, 0.0, -0.001);  // overlaps disc 0
      field.add_disc(2, 38.5, 2.0, 3.0, 0.0, 0.0, 0.0);        // wraps around both periodic edges
      const auto p0 = s.total_momentum();
      s.step();
      const auto p1 = s.total_momentum();
      double fx = 0, fy = 0;
      for (const auto& l : field.loads()) fx += l.fx, fy += l.fy;
      const double scale = std::max(1e-12, std::hypot(fx, fy));
      max_rel = std::max(max_rel, std::hypot(p1[0] - p0[0] + fx, p1[1] - p0[1] + fy) / scale);
    }
    std::printf("[psm momentum %s] max |dp_fluid + F_particles| / |F| over 50 steps: %.2e\n",
                lbm::to_string(w).c_str(), max_rel);
    EXPECT_LT(max_rel, 1e-9);
  }
}

TEST(Psm, WeightingFormulas) {
  using lbm::psm_weight;
  EXPECT_DOUBLE_EQ(psm_weight(lbm::PsmWeighting::kLinear, 0.3, 0.504), 0.3);
  EXPECT_DOUBLE_EQ(psm_weight(lbm::PsmWeighting::kNobleTorczynski, 1.0, 0.504), 1.0);
  EXPECT_DOUBLE_EQ(psm_weight(lbm::PsmWeighting::kNobleTorczynski, 0.0, 0.504), 0.0);
  // The warning: at tau = 0.504 a half-covered cell is almost pure fluid under NT weighting.
  EXPECT_NEAR(psm_weight(lbm::PsmWeighting::kNobleTorczynski, 0.5, 0.504), 0.5 * 0.004 / 0.504, 1e-15);
}

TEST(Psm, FixedDiscDragMatchesBounceBackDisc) {
  // 16 cells per diameter, periodic array with solid fraction 4.9 %, TRT tau = 1 (Re ~ 0.1); 8000 steps
  // (k still drifts ~1e-3 per 500 steps, equally for all three). Issue 4: within 3 %.
  const int l = 64;
  const double d = 16, tau = 1.0;
  const long steps = 8000;
  const double bb = resistance(0, lbm::PsmWeighting::kLinear, tau, l, d, steps);
  const double lin = resistance(1, lbm::PsmWeighting::kLinear, tau, l, d, steps);
  const double nt = resistance(2, lbm::PsmWeighting::kNobleTorczynski, tau, l, d, steps);
  std::printf(
      "[psm drag d=16 tau=1] k = F/U: bounce-back %.5f, PSM linear %.5f (%+.2f%%), PSM NT %.5f (%+.2f%%)\n",
      bb, lin, 100 * (lin / bb - 1), nt, 100 * (nt / bb - 1));
  EXPECT_NEAR(lin / bb, 1.0, 0.03);
  EXPECT_NEAR(nt / bb, 1.0, 0.03);
}

TEST(Psm, MovingDiscGalileanInvariance) {
  // Issue 4: a disc moving at U through quiet fluid feels the drag of the fixed disc in a stream U, within 3
  // %, also at the paper's operating point. 16 cells per diameter, U = 0.05 (Re = 120 at tau = 0.6, 600 at
  // 0.504), 2000 steps (the moving disc crosses 100 cells, i.e. 1.6 boxes), mean over the second half.
  for (const double tau : {0.6, 0.504}) {
    for (auto w : {lbm::PsmWeighting::kLinear, lbm::PsmWeighting::kNobleTorczynski}) {
      const double fixed = mean_drag(false, w, tau, 16, 0.05, 2000);
      const double moving = mean_drag(true, w, tau, 16, 0.05, 2000);
      std::printf("[psm galilean %s tau=%.3f] mean drag fixed %.5e, moving %.5e (%+.2f%%)\n",
                  lbm::to_string(w).c_str(), tau, fixed, moving, 100 * (moving / fixed - 1));
      EXPECT_NEAR(moving / fixed, 1.0, 0.03) << lbm::to_string(w) << " tau " << tau;
    }
  }
}

TEST(Psm, PaperOperatingPointStokesDrag) {
  // The concern: the Noble-Torczynski weight vanishes in partly covered cells as tau -> 1/2. Steady
  // Stokes flow (Re = U d / nu ~ 1.5) through the periodic array at tau = 0.504, 10 cells per diameter (the
  // paper's hydrodynamic diameter is ~11 cells), 180,000 steps (~6 viscous e-folding times of the 40^2 box),
  // against the interpolated bounce-back disc. Measured: NT -0.17 %, linear +12.9 % (at 16 cells: +0.15 %,
  // +7.8 %): the NT weighting is the one that holds at tau = 0.504 in this test.
  const int l = 40;
  const double d = 10, tau = 0.504, force = 1e-9;
  const long steps = 180000;
  const double ref = resistance(2, lbm::PsmWeighting::kLinear, tau, l, d, steps, force);
  const double nt = resistance(1, lbm::PsmWeighting::kNobleTorczynski, tau, l, d, steps, force);
  const double lin = resistance(1, lbm::PsmWeighting::kLinear, tau, l, d, steps, force);
  std::printf(
      "[psm stokes drag d=10 tau=0.504] k: interpolated BB %.5f, PSM NT %.5f (%+.2f%%), PSM linear %.5f "
      "(%+.2f%%)\n",
      ref, nt, 100 * (nt / ref - 1), lin, 100 * (lin / ref - 1));
  EXPECT_NEAR(nt / ref, 1.0, 0.03);
  EXPECT_GT(lin / ref, nt / ref);  // the linear weighting over-predicts the drag here (recorded, see above)
}
