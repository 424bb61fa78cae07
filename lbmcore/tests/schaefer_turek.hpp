// Schaefer & Turek 1996, benchmark 2D-1 (steady, Re = 20): channel 2.2 x 0.41, cylinder D = 0.1 at (0.2,
// 0.2), parabolic inflow with mean velocity 0.2, nu = 1e-3. Reference (validation.md): C_D = 5.57953523384,
// C_L = 0.010618948146, dp = 0.11752016697.
#pragma once

#include <cmath>
#include <cstdio>
#include <ctime>

#include "lbmcore/solver.hpp"

namespace lbmtest {

namespace lbm = runout::lbm;

struct TurekResult {
  double cd, cl, dp;
  long steps;
  double seconds;
};

/// n cells per diameter (4.1 n must be an integer: n = 10, 20, 30, ...), lattice inflow peak velocity umax.
/// Inlet node column at x = 0 (Zou-He), outlet node column at x = 2.2 (Zou-He pressure), half-way walls at
/// y = 0 and 0.41, cylinder by interpolated bounce-back (Bouzidi et al. 2001) or staircase.
inline TurekResult schaefer_turek_2d1(int n, lbm::Operator op, bool interpolated, long max_steps,
                                      double umax = 0.075, double tol = 1e-6) {
  const int ny = static_cast<int>(std::lround(4.1 * n));
  const int nx = 22 * n + 1;
  const double umean = umax * 2.0 / 3.0;
  const double nu = umean * n / 20.0;  // Re = umean D / nu = 20
  lbm::SolverConfig c;
  c.nx = nx;
  c.ny = ny;
  c.collision.op = op;
  c.collision.tau = 0.5 + 3.0 * nu;
  c.collision.trt_magic = 3.0 / 16.0;
  c.boundary[0].type = lbm::BoundaryType::kVelocity;
  c.boundary[1].type = lbm::BoundaryType::kPressure;
  c.boundary[2].type = lbm::BoundaryType::kWall;
  c.boundary[3].type = lbm::BoundaryType::kWall;
  c.check_interval = 1000;
  c.boundary[0].profile_ux.resize(ny);
  const auto profile = [&](int j) {
    const double y = j + 0.5;
    return 4.0 * umax * y * (ny - y) / (double(ny) * ny);
  };
  for (int j = 0; j < ny; ++j) c.boundary[0].profile_ux[j] = profile(j);
  lbm::Solver s(c);
  s.init_equilibrium([&](int, int j) { return lbm::CellMoments{1.0, profile(j), 0.0}; });
  const double xc = 0.5 + 2.0 * n, yc = 2.0 * n, r = 0.5 * n;
  s.add_solid_disc(xc, yc, r, 0, interpolated);
  const double scale = 2.0 / (umean * umean * n);
  double cd_prev = 0.0;
  long steps = 0;
  const auto t0 = std::clock();
  while (steps < max_steps) {
    s.run(500);
    steps += 500;
    const double cd = s.obstacle_force(0)[0] * scale;
    if (std::fabs(cd - cd_prev) < tol * cd) break;
    cd_prev = cd;
  }
  const auto f = s.obstacle_force(0);
  // Pressure at the front and back stagnation points (x = 0.15, 0.25; y = 0.2): linear extrapolation along x
  // from the two nearest fluid nodes, averaged over the two node rows either side of y = 0.2.
  const auto p_at = [&](double x, int dir) {
    double sum = 0.0;
    for (const int j : {static_cast<int>(yc) - 1, static_cast<int>(yc)}) {
      int i = static_cast<int>(std::floor(x - 0.5));
      if (dir > 0) ++i;
      while (s.is_solid(i, j)) i += dir;
      const double x1 = i + 0.5, x2 = i + dir + 0.5;
      const double p1 = (s.moments(i, j).rho - 1.0) / 3.0, p2 = (s.moments(i + dir, j).rho - 1.0) / 3.0;
      sum += p1 + (p1 - p2) * (x - x1) / (x1 - x2);
    }
    return 0.5 * sum;
  };
  const double dp_lat = p_at(xc - r, -1) - p_at(xc + r, +1);
  TurekResult res;
  res.cd = f[0] * scale;
  res.cl = f[1] * scale;
  res.dp = dp_lat * (0.2 / umean) * (0.2 / umean);  // physical: rho = 1, U_mean = 0.2
  res.steps = steps;
  res.seconds = double(std::clock() - t0) / CLOCKS_PER_SEC;
  return res;
}

}  // namespace lbmtest
