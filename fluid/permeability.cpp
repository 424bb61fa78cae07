#include "fluid/permeability.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "lbmcore/disc_coverage.hpp"
#include "lbmcore/solver.hpp"

namespace runout::fluid {

std::string to_string(PermeabilityCoupling c) { return c == PermeabilityCoupling::kIbb ? "ibb" : "psm"; }

namespace {

/// The covered discs in domain coordinates (window shifted by the buffer), radius times the ratio.
struct DomainDisc {
  double x, y, r;
};

/// Superficial velocity (mean over all cells of the fluid velocity along x) and the fluid weight: per cell
/// 1 (fluid), 1 - B (PSM cell; velocity weighted alike) or 0 (covered ibb node). `weight` is the per-cell
/// fluid weight (PSM), empty for ibb.
double superficial_velocity(const lbm::Solver& s, const std::vector<double>& weight) {
  double sum = 0.0;
  for (int j = 0; j < s.ny(); ++j) {
    for (int i = 0; i < s.nx(); ++i) {
      if (s.is_covered(i, j)) continue;
      const double w = weight.empty() ? 1.0 : weight[static_cast<std::size_t>(j) * s.nx() + i];
      if (w <= 0.0) continue;
      sum += w * s.moments(i, j).ux;
    }
  }
  return sum / (static_cast<double>(s.nx()) * s.ny());
}

/// Slope dp/dx of the fluid-averaged pressure p = rho / 3 of the node columns [i0, i1) (least squares over
/// the columns; a column's average weighted like the superficial velocity).
double interior_pressure_gradient(const lbm::Solver& s, const std::vector<double>& weight, int i0, int i1) {
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int n = 0;
  for (int i = i0; i < i1; ++i) {
    double wsum = 0.0, psum = 0.0;
    for (int j = 0; j < s.ny(); ++j) {
      if (s.is_covered(i, j)) continue;
      const double w = weight.empty() ? 1.0 : weight[static_cast<std::size_t>(j) * s.nx() + i];
      if (w <= 0.0) continue;
      wsum += w;
      psum += w * s.moments(i, j).rho / 3.0;
    }
    if (wsum <= 0.0) continue;
    const double x = i + 0.5, p = psum / wsum;
    sx += x, sy += p, sxx += x * x, sxy += x * p, ++n;
  }
  if (n < 2) return 0.0;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void add_discs(lbm::IbbField& field, const std::vector<DomainDisc>& discs) {
  field.clear();
  for (std::size_t k = 0; k < discs.size(); ++k)
    field.add_disc(static_cast<int>(k), discs[k].x, discs[k].y, discs[k].r, 0.0, 0.0, 0.0);
}

}  // namespace

PermeabilityResult measure_permeability(const std::vector<LatticeDisc>& discs, int nx, int ny,
                                        const PermeabilityOptions& o) {
  if (nx < 4 || ny < 4) throw std::invalid_argument("permeability: the window must be at least 4 x 4 cells");
  if (discs.empty()) throw std::invalid_argument("permeability: the window holds no grains");
  if (!(o.radius_ratio > 0.0 && o.radius_ratio <= 1.0))
    throw std::invalid_argument("permeability: radius ratio must be in (0, 1]");
  if (o.periodic_window && o.buffer != 0)
    throw std::invalid_argument("permeability: a periodic window has no buffers");
  if (o.buffer < 0) throw std::invalid_argument("permeability: negative buffer");
  const int buffer = o.buffer;
  lbm::SolverConfig cfg;
  cfg.nx = nx + 2 * buffer;
  cfg.ny = ny;
  cfg.collision = o.collision;
  cfg.force_x = o.body_force;
  cfg.check_interval = 1000;
  cfg.min_tau_minus_half = 1e-4;
  for (const lbm::Side side : {lbm::Side::kBottom, lbm::Side::kTop})
    cfg.boundary[static_cast<int>(side)].type =
        o.free_slip_y ? lbm::BoundaryType::kFreeSlip : lbm::BoundaryType::kPeriodic;
  lbm::Solver s(cfg);
  s.init_equilibrium(1.0, 0.0, 0.0);

  std::vector<DomainDisc> covered;
  double radius_sum = 0.0;
  for (const LatticeDisc& d : discs) {
    covered.push_back({d.x + buffer, d.y, d.r * o.radius_ratio});
    radius_sum += d.r * o.radius_ratio;
  }
  const double mean_radius = radius_sum / static_cast<double>(discs.size());

  // Fluid weight per cell (PSM) from the coverage, which stays as set: the discs are fixed.
  std::vector<double> weight;
  const double tau = o.collision.tau;
  if (o.coupling == PermeabilityCoupling::kPsm) {
    lbm::PsmField& field = s.enable_psm(lbm::PsmWeighting::kNobleTorczynski);
    for (std::size_t k = 0; k < covered.size(); ++k)
      field.add_disc(static_cast<int>(k), covered[k].x, covered[k].y, covered[k].r, 0.0, 0.0, 0.0);
    field.finalize();
    weight.assign(static_cast<std::size_t>(cfg.nx) * cfg.ny, 1.0);
    for (const auto& c : field.cells())
      weight[static_cast<std::size_t>(c.j) * cfg.nx + c.i] =
          1.0 - lbm::psm_weight(field.weighting(), c.eps, tau);
  } else {
    add_discs(s.enable_ibb(), covered);
    s.map_ibb();
  }
  double fluid_weight = 0.0;
  for (int j = 0; j < cfg.ny; ++j)
    for (int i = 0; i < cfg.nx; ++i) {
      if (s.is_covered(i, j)) continue;
      fluid_weight += weight.empty() ? 1.0 : weight[static_cast<std::size_t>(j) * cfg.nx + i];
    }
  const double buffer_fluid = 2.0 * buffer * ny;
  if (!(fluid_weight > buffer_fluid))
    throw std::invalid_argument("permeability: the window has no fluid at this radius ratio");

  PermeabilityResult r;
  r.domain_nx = cfg.nx;
  r.domain_ny = cfg.ny;
  r.nu = (tau - 0.5) / 3.0;
  r.fluid_weight = fluid_weight;
  r.hydrodynamic_solid_fraction = 1.0 - (fluid_weight - buffer_fluid) / (static_cast<double>(nx) * ny);
  // g_eq = g F_total / (F_total - 2 buffer ny) (permeability.hpp).
  r.equivalent_force = o.body_force * fluid_weight / (fluid_weight - buffer_fluid);

  const auto t0 = std::chrono::steady_clock::now();
  double previous = 0.0;
  bool first = true;
  while (r.steps < o.max_steps) {
    for (long k = 0; k < o.steady_interval; ++k) {
      if (o.coupling == PermeabilityCoupling::kIbb) add_discs(s.ibb(), covered);
      s.step();
    }
    r.steps += o.steady_interval;
    const double u = superficial_velocity(s, weight);
    if (!first) {
      r.last_change = std::abs(u - previous) / std::max(std::abs(u), 1e-300);
      if (r.last_change < o.steady_tolerance) {
        r.steady = true;
        previous = u;
        break;
      }
    }
    first = false;
    previous = u;
  }
  s.check_stability();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.superficial_velocity = previous;
  r.k_whole = r.nu * r.superficial_velocity / r.equivalent_force;
  if (o.periodic_window) {
    r.interior_force = o.body_force;
  } else {
    const int margin = static_cast<int>(std::ceil(o.interior_margin));
    const int i0 = buffer + margin, i1 = buffer + nx - margin;
    if (i1 - i0 < 4) throw std::invalid_argument("permeability: the interior is under 4 columns");
    r.interior_columns = i1 - i0;
    r.pressure_gradient = interior_pressure_gradient(s, weight, i0, i1);
    r.interior_force = o.body_force - r.pressure_gradient;
  }
  r.k = r.nu * r.superficial_velocity / r.interior_force;
  r.reynolds = r.superficial_velocity * 2.0 * mean_radius / r.nu;
  return r;
}

WindowGrains window_grains(const std::vector<GrainDisc>& grains, double x0, double y0, double w, double h,
                           double dx) {
  WindowGrains out;
  out.nx = static_cast<int>(std::lround(w / dx));
  out.ny = static_cast<int>(std::lround(h / dx));
  const double x1 = x0 + out.nx * dx, y1 = y0 + out.ny * dx;
  double area = 0.0, radius_sum = 0.0;
  for (const GrainDisc& g : grains) {
    // Area inside the window of every grain that overlaps it (the window's solid fraction, whatever the
    // selection below).
    if (g.x + g.r > x0 && g.x - g.r < x1 && g.y + g.r > y0 && g.y - g.r < y1)
      area += lbm::circle_rectangle_area(g.x, g.y, g.r, x0, y0, x1, y1);
    if (g.x < x0 || g.x >= x1 || g.y + g.r <= y0 || g.y - g.r >= y1) continue;
    out.discs.push_back({(g.x - x0) / dx, (g.y - y0) / dx, g.r / dx});
    radius_sum += g.r / dx;
  }
  out.solid_fraction = area / ((x1 - x0) * (y1 - y0));
  if (!out.discs.empty()) out.mean_radius = radius_sum / static_cast<double>(out.discs.size());
  return out;
}

}  // namespace runout::fluid
