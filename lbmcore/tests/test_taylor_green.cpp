// Taylor-Green vortex decay: u = -u0 cos(kx) sin(ky) e^{-2 nu k^2 t}, v = u0 sin(kx) cos(ky) e^{-2 nu k^2 t},
// p = -rho u0^2 / 4 (cos 2kx + cos 2ky) e^{-4 nu k^2 t} (shared/notes/validation.md). Diffusive scaling
// (tau fixed, u0 ~ 1/N, t ~ N^2) so that the error is the spatial discretisation error, expected O(N^-2).
#include <gtest/gtest.h>

#include <cstdio>

#include "test_helpers.hpp"

using namespace lbmtest;
using namespace runout::lbm::d2q9;

namespace {

double taylor_green_error(lbm::Operator op, int n, double tau) {
  const double nu = (tau - 0.5) / 3.0;
  const double k = 2.0 * M_PI / n;
  const double u0 = 0.04 * 16.0 / n;
  lbm::Solver s(periodic_box(n, n, op, tau));
  // Initial state: equilibrium at the analytic rho, u plus the first-order non-equilibrium
  // f^neq = -(tau w_q rho / c_s^2) (c_q c_q - c_s^2 I) : grad u (Chapman-Enskog), so that the stress starts
  // consistent with the flow and no initial-layer error pollutes the convergence order.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      const double ux = -u0 * std::cos(k * x) * std::sin(k * y);
      const double uy = u0 * std::sin(k * x) * std::cos(k * y);
      const double p = -0.25 * u0 * u0 * (std::cos(2 * k * x) + std::cos(2 * k * y));
      const double rho = 1.0 + 3.0 * p;
      const double dxux = u0 * k * std::sin(k * x) * std::sin(k * y);
      const double dyux = -u0 * k * std::cos(k * x) * std::cos(k * y);
      const double dxuy = u0 * k * std::cos(k * x) * std::cos(k * y);
      const double dyuy = -u0 * k * std::sin(k * x) * std::sin(k * y);
      for (int q = 0; q < kQ; ++q) {
        const double cx = kCx[q], cy = kCy[q];
        const double qxx = cx * cx - kCs2, qyy = cy * cy - kCs2, qxy = cx * cy;
        const double neq = -tau * kW[q] * rho / kCs2 * (qxx * dxux + qyy * dyuy + qxy * (dyux + dxuy));
        s.set_population(q, i, j, equilibrium(q, rho, ux, uy) + neq);
      }
    }
  }
  // Run to about half the amplitude.
  const long steps = static_cast<long>(std::log(2.0) / (2.0 * nu * k * k));
  s.run(steps);
  const double decay = std::exp(-2.0 * nu * k * k * steps);
  std::vector<double> rho, ux, uy;
  s.fields(rho, ux, uy);
  double num = 0, den = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      const double ax = -u0 * std::cos(k * x) * std::sin(k * y) * decay;
      const double ay = u0 * std::sin(k * x) * std::cos(k * y) * decay;
      const std::size_t idx = static_cast<std::size_t>(j) * n + i;
      num += (ux[idx] - ax) * (ux[idx] - ax) + (uy[idx] - ay) * (uy[idx] - ay);
      den += ax * ax + ay * ay;
    }
  }
  return std::sqrt(num / den);
}

void check_order(lbm::Operator op, double tau) {
  const int ns[3] = {16, 32, 64};
  double e[3];
  for (int r = 0; r < 3; ++r) e[r] = taylor_green_error(op, ns[r], tau);
  const double order1 = std::log(e[0] / e[1]) / std::log(2.0);
  const double order2 = std::log(e[1] / e[2]) / std::log(2.0);
  const double order = std::log(e[0] / e[2]) / std::log(4.0);  // least-squares slope of 3 equispaced points
  std::printf(
      "[taylor-green %s tau=%.2f] L2 errors %.3e %.3e %.3e (N = 16, 32, 64), orders %.3f %.3f, fit %.3f\n",
      lbm::to_string(op).c_str(), tau, e[0], e[1], e[2], order1, order2, order);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.2);
  EXPECT_LT(e[2], 1e-2);
}

}  // namespace

TEST(TaylorGreen, SecondOrderConvergenceBgk) { check_order(lbm::Operator::kBgk, 0.8); }
TEST(TaylorGreen, SecondOrderConvergenceTrt) { check_order(lbm::Operator::kTrt, 0.8); }
TEST(TaylorGreen, SecondOrderConvergenceMrt) { check_order(lbm::Operator::kMrt, 0.8); }
