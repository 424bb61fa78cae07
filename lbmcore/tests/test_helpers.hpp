// Small scene builders shared by the tests.
#pragma once

#include <cmath>
#include <vector>

#include "lbmcore/solver.hpp"

namespace lbmtest {

namespace lbm = runout::lbm;

inline lbm::SolverConfig periodic_box(int nx, int ny, lbm::Operator op, double tau) {
  lbm::SolverConfig c;
  c.nx = nx;
  c.ny = ny;
  c.collision.op = op;
  c.collision.tau = tau;
  return c;
}

/// Periodic in x, walls (optionally moving) at bottom and top: a channel of width H = ny.
inline lbm::SolverConfig channel(int nx, int ny, lbm::Operator op, double tau) {
  lbm::SolverConfig c = periodic_box(nx, ny, op, tau);
  c.boundary[2].type = lbm::BoundaryType::kWall;
  c.boundary[3].type = lbm::BoundaryType::kWall;
  return c;
}

/// Relative L2 norm of (a - b) over b.
inline double rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    num += (a[k] - b[k]) * (a[k] - b[k]);
    den += b[k] * b[k];
  }
  return std::sqrt(num / den);
}

/// Column profile u_x(j) at column i.
inline std::vector<double> column_ux(const lbm::Solver& s, int i) {
  std::vector<double> u(s.ny());
  for (int j = 0; j < s.ny(); ++j) u[j] = s.moments(i, j).ux;
  return u;
}

/// Runs until the max change of u_x in column i over `chunk` steps is below tol (or max_steps).
inline long run_to_steady(lbm::Solver& s, int i, double tol, long chunk, long max_steps) {
  std::vector<double> prev = column_ux(s, i);
  long steps = 0;
  while (steps < max_steps) {
    s.run(chunk);
    steps += chunk;
    const auto now = column_ux(s, i);
    double d = 0, m = 0;
    for (std::size_t k = 0; k < now.size(); ++k)
      d = std::max(d, std::fabs(now[k] - prev[k])), m = std::max(m, std::fabs(now[k]));
    if (d <= tol * m) break;
    prev = now;
  }
  return steps;
}

}  // namespace lbmtest
