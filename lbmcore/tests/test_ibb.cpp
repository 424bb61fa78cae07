// Moving discs by interpolated bounce-back (ibb.hpp): Galilean invariance and force jitter of a disc crossing
// nodes, drag of a moving disc in a periodic array against Sangani & Acrivos under refinement, stability at
// the paper's operating point. Label validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "test_helpers.hpp"

using namespace lbmtest;

namespace {

// x-force per step over steps [steps/2, steps) on a disc of diameter d in a periodic 8d x 4d box (MRT):
// either at rest in a fluid that starts with uniform velocity u, or moving at -u through fluid at rest. The
// two are the same flow in frames moving at u relative to each other (Psm.MovingDiscGalileanInvariance).
struct DragSeries {
  std::vector<double> fx;
  double mass_drift = 0.0;  // |M_end / M_0 - 1|
};
DragSeries drag_series(bool moving, double tau, double d, double u, long steps, bool psm = false) {
  const int nx = static_cast<int>(8 * d), ny = static_cast<int>(4 * d);
  lbm::Solver s(periodic_box(nx, ny, lbm::Operator::kMrt, tau));
  s.init_equilibrium(1.0, moving ? 0.0 : u, 0.0);
  lbm::IbbField* ibb = psm ? nullptr : &s.enable_ibb();
  lbm::PsmField* pf = psm ? &s.enable_psm(lbm::PsmWeighting::kNobleTorczynski) : nullptr;
  const double cx = 0.3 * nx + 0.37, cy = 0.5 * ny + 0.21;
  DragSeries out;
  double m0 = 0.0;
  for (long n = 0; n < steps; ++n) {
    const double x = moving ? std::fmod(cx - u * n + 10.0 * nx, static_cast<double>(nx)) : cx;
    if (psm) {
      pf->clear();
      pf->add_disc(0, x, cy, 0.5 * d, moving ? -u : 0.0, 0.0, 0.0);
    } else {
      ibb->clear();
      ibb->add_disc(0, x, cy, 0.5 * d, moving ? -u : 0.0, 0.0, 0.0);
    }
    s.step();
    if (n == 0) m0 = s.total_mass();
    if (n >= steps / 2) out.fx.push_back(psm ? pf->loads()[0].fx : ibb->loads()[0].fx);
  }
  out.mass_drift = std::fabs(s.total_mass() / m0 - 1.0);
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Standard deviation of a - b over the mean of b: the moving disc's force fluctuation about the fixed
// disc's (the flow's own unsteadiness cancels).
double relative_jitter(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
  const double m = mean(d);
  double s = 0.0;
  for (double x : d) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(d.size())) / std::fabs(mean(b));
}

// Sangani & Acrivos (1982, Int. J. Multiphase Flow 8, 193, Eq. 4.5a), Stokes flow through a square array of
// cylinders at solid fraction c: F / (mu U) = 4 pi / (-ln(c)/2 - 0.738 + c - 0.887 c^2 + 2.038 c^3), U the
// superficial velocity relative to the cylinders.
double sangani_acrivos(double c) {
  return 4.0 * M_PI / (-0.5 * std::log(c) - 0.738 + c - 0.887 * c * c + 2.038 * c * c * c);
}

// Disc of diameter d moving at v along x through a periodic l x l box (l = 4 d, solid fraction 4.9 %), TRT
// tau = 1, body force g on the fluid: at steady state the flow relative to the disc is the Stokes flow
// through the square array. Returns F / (mu U) averaged over the last fifth, U = (P_fluid - v N_fluid) / l^2.
double moving_array_resistance(double d, double v, long steps) {
  const int l = static_cast<int>(4 * d);
  auto c = periodic_box(l, l, lbm::Operator::kTrt, 1.0);
  c.collision.trt_magic = 3.0 / 16.0;
  const double mu = 1.0 / 6.0, solid = M_PI * d * d / 4.0 / (l * l);
  c.force_x = 1e-4 * mu * sangani_acrivos(solid) / (l * l * (1.0 - solid));  // U ~ 1e-4: Re ~ 0.01
  lbm::Solver s(c);
  s.init_equilibrium(1.0, v + 1e-4, 0.0);  // near the steady flux: a shorter transient
  auto& field = s.enable_ibb();
  const double cx = 0.5 * l + 0.3, cy = 0.5 * l + 0.2;
  double sum_k = 0.0;
  long n = 0;
  for (long t = 0; t < steps; ++t) {
    field.clear();
    field.add_disc(0, std::fmod(cx + v * t + 100.0 * l, static_cast<double>(l)), cy, 0.5 * d, v, 0.0, 0.0);
    s.step();
    if (t >= steps - steps / 5) {
      long fluid = 0;
      for (int j = 0; j < l; ++j)
        for (int i = 0; i < l; ++i) fluid += s.is_covered(i, j) ? 0 : 1;
      const double u = (s.total_momentum()[0] - v * fluid) / (static_cast<double>(l) * l);
      sum_k += field.loads()[0].fx / (mu * u);
      ++n;
    }
  }
  return sum_k / n;
}

}  // namespace

TEST(IbbValidation, MovingDiscGalileanInvarianceAndJitter) {
  // The set-up of Psm.MovingDiscGalileanInvariance: d = 16, U = 0.05, 2000 steps (the moving disc crosses
  // 100 nodes), mean and jitter over the second half. Measured 2026-12-22: tau = 0.6 (Re 24): mean -0.22 %,
  // jitter 0.0138 (PSM NT in the same harness: -0.12 %, 0.0505); tau = 0.504 (Re 600, the wake goes
  // unsteady, so the two frames' flows part): -3.74 %, jitter 0.134 (PSM NT: -1.70 %, 0.135, the same: at
  // this Re the jitter measures the flow, not the node crossings). Bands: tau 0.6 mean 1 %, jitter 0.025; tau
  // 0.504 mean 5 %, jitter 0.2; mass drift over the run below 1e-3 (measured <= 4.8e-4).
  struct Band {
    double tau, mean, jitter;
  };
  for (const Band& b : {Band{0.6, 0.01, 0.025}, Band{0.504, 0.05, 0.2}}) {
    const DragSeries fixed = drag_series(false, b.tau, 16, 0.05, 2000);
    const DragSeries moving = drag_series(true, b.tau, 16, 0.05, 2000);
    const double ratio = mean(moving.fx) / mean(fixed.fx);
    const double jitter = relative_jitter(moving.fx, fixed.fx);
    std::printf(
        "[ibb galilean tau=%.3f] mean drag fixed %.5e, moving %.5e (%+.2f%%); jitter std(F_moving - F_fixed) "
        "/ "
        "F_fixed = %.4f; mass drift fixed %.2e, moving %.2e\n",
        b.tau, mean(fixed.fx), mean(moving.fx), 100 * (ratio - 1), jitter, fixed.mass_drift,
        moving.mass_drift);
    EXPECT_NEAR(ratio, 1.0, b.mean) << "tau " << b.tau;
    EXPECT_LT(jitter, b.jitter) << "tau " << b.tau;
    EXPECT_LT(moving.mass_drift, 1e-3) << "tau " << b.tau;
  }
}

TEST(IbbValidation, ArrayDragConvergesToSanganiAcrivos) {
  // Stokes flow (Re ~ 0.01) through the square array with the disc moving at 0.01 along x (it crosses 45,
  // resp. 240 nodes), 16 relaxation times of the mean flow. The body force acts on the fluid only, so the
  // disc carries g N_fluid = (1 - c) of the pressure-driven array's force G l^2: compared as
  // F / ((1 - c) mu U). Measured 2026-12-22: d = 8 -1.05 %, d = 16 -0.24 % (12 relaxation times give the
  // same to 1e-4). Asserted: d = 16 within 0.5 %, and the error shrinks at least 2x from d = 8 to 16 (a
  // second-order wall: 4x).
  const double solid = M_PI / 64.0;
  const double ref = sangani_acrivos(solid);
  double err[2];
  int k = 0;
  for (const double d : {8.0, 16.0}) {
    const double l = 4 * d;
    // The mean flow relaxes as exp(-t / T), T = rho l^2 (1 - c) / (mu K).
    const double relax = l * l * (1 - solid) / (ref / 6.0);
    const double r = moving_array_resistance(d, 0.01, static_cast<long>(16 * relax)) / (1.0 - solid);
    err[k++] = r / ref - 1.0;
    std::printf("[ibb array d=%g] F/((1 - c) mu U) %.4f, Sangani & Acrivos %.4f (%+.2f%%)\n", d, r, ref,
                100 * err[k - 1]);
  }
  EXPECT_LT(std::fabs(err[1]), 0.005);
  EXPECT_LT(std::fabs(err[1]), 0.5 * std::fabs(err[0]));
}

TEST(IbbValidation, StableAtPaperOperatingPointWithMrt) {
  // tau = 0.504, MRT, a disc of 8 cells per diameter (the paper's ~4 cells per hydrodynamic radius) moving
  // diagonally and spinning through a periodic 64 x 32 box for 20,000 steps (it crosses ~720 nodes): no
  // InstabilityError, and the fluid's mass drifts by less than 5e-3 (measured 2026-12-22: 2.0e-3; the moving
  // wall term and the refill do not conserve mass exactly).
  lbm::Solver s(periodic_box(64, 32, lbm::Operator::kMrt, 0.504));
  auto& field = s.enable_ibb();
  double m0 = 0.0, worst = 0.0;
  for (long n = 0; n < 20000; ++n) {
    field.clear();
    field.add_disc(0, std::fmod(20.3 + 0.03 * n, 64.0), std::fmod(16.2 + 0.02 * n, 32.0), 4.0, 0.03, 0.02,
                   0.003);
    ASSERT_NO_THROW(s.step()) << "step " << n;
    if (n == 0) m0 = s.total_mass();
    worst = std::max(worst, std::fabs(s.total_mass() / m0 - 1.0));
  }
  std::printf("[ibb stability tau=0.504 MRT] 20000 steps, max |M/M0 - 1| = %.3e, max |u| = %.4f\n", worst,
              s.max_velocity());
  EXPECT_LT(worst, 5e-3);
}
