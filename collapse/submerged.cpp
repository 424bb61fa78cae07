#include "collapse/submerged.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "atom.h"
#include "common/errors.hpp"
#include "common/math_constants.hpp"
#include "lammps-fix/fix_lbm_psm.h"
#include "lammps.h"
#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"
#include "lbmcore/vtk_writer.hpp"
#include "library.h"
#include "modify.h"

namespace runout {

FixLbmPsm& fluid_fix(LammpsSession& lmp) {
  auto* modify = lmp.lammps()->modify;
  const int k = modify->find_fix(kFluidFix);
  auto* fix = k >= 0 ? dynamic_cast<FixLbmPsm*>(modify->fix[k]) : nullptr;
  if (!fix) throw SimulationError("no fix lbm/psm with ID fluid in this instance");
  return *fix;
}

namespace {

/// Excess pressure [Pa] of cell (i, j) over the reference.
double cell_pressure(const lbm::Solver& s, const lbm::Units& u, int i, int j) {
  return u.pressure_to_physical(s.moments(i, j).rho);
}

/// Reference pressure: the mean along the closed lid (top row), the stand-in for the free surface where the
/// real pressure is atmospheric. Excess pore pressure = p - p_ref (the fluid carries no gravity).
double lid_pressure(const lbm::Solver& s, const lbm::Units& u) {
  double sum = 0.0;
  for (int i = 0; i < s.nx(); ++i) sum += cell_pressure(s, u, i, s.ny() - 1);
  return sum / s.nx();
}

}  // namespace

double flow_front(const GrainState& s, const std::vector<bool>& main, double front_x, double gap) {
  return measure::flow_front(s.discs(), main, front_x, gap);
}

WetSample measure_wet(const WetContext& ctx, LammpsSession& lmp, const GrainState& s,
                      const std::vector<bool>& main, double front_x) {
  const CaseSpec& spec = *ctx.spec;
  const CaseGeometry& geo = *ctx.geo;
  FixLbmPsm& fix = fluid_fix(lmp);
  const lbm::Solver& solver = fix.lattice();
  const lbm::Units& u = fix.units();
  const double rho_w = spec.water.density, g = spec.dem.gravity;
  WetSample w;

  // Pore pressure on the failure plane from the gate foot (L_i, 0), rising into the column at the plane
  // angle, up to the column height: 64 points, nearest cell.
  const double p_ref = lid_pressure(solver, u);
  const double angle = spec.water.failure_plane_deg * kPi / 180.0;
  const double length = geo.H_i / std::sin(angle);
  constexpr int kPoints = 64;
  double sum = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double d = (k + 0.5) / kPoints * length;
    const double x = geo.L_i - d * std::cos(angle), y = d * std::sin(angle);
    const int i = std::clamp(static_cast<int>(std::floor(fix.lattice_x(x))), 0, solver.nx() - 1);
    const int j = std::clamp(static_cast<int>(std::floor(fix.lattice_y(y))), 0, solver.ny() - 1);
    sum += cell_pressure(solver, u, i, j) - p_ref;
  }
  w.pore_pressure_norm = sum / kPoints / (rho_w * g * geo.H_i);

  // Front window: grains of the flow whose right edge lies within the window behind the flow front; the
  // Froude number by the case's construction (measure.froude_*, docs/METRICS.md).
  const auto discs = s.discs();
  const double front = measure::flow_front(discs, main, front_x, geo.mean_diameter);
  w.flow_front = front;
  const std::vector<bool> in_flow = measure::flow_grains(discs, main, front);
  const measure::FroudeConstruction& fc = spec.measure.froude;
  const measure::FroudeSample fr =
      measure::front_froude(discs, s.vx, in_flow, front, fc.window_diameters * geo.mean_diameter,
                            0.25 * geo.mean_diameter, fc, spec.grains.density, rho_w, g);
  w.front_velocity = fr.velocity;
  w.front_thickness = fr.thickness;
  w.front_mixture_density = fr.mixture_density;
  w.froude = fr.froude;
  const double x0 = front - ctx.front_window;  // the effective stress keeps the 15 d window

  // Effective stress at the base near the front: the grains' normal force on the base (fix base, column 2 of
  // its per-atom contact array) in the front window, per metre of base.
  double normal = 0.0;
  if (ctx.base_normal) {  // several ranks: every grain's, gathered in the snapshot's (tag) order
    const std::vector<double>& b = *ctx.base_normal;
    for (std::size_t k = 0; k < s.size() && k < b.size(); ++k)
      if (s.x[k] + s.r[k] >= x0 && s.x[k] <= front) normal += b[k];
  } else {
    auto** base = static_cast<double**>(lammps_extract_fix(lmp.lammps(), "base", 1, 2, 0, 0));
    auto* atom = lmp.lammps()->atom;
    if (base)
      for (int i = 0; i < atom->nlocal; ++i)
        if (atom->x[i][0] + atom->radius[i] >= x0 && atom->x[i][0] <= front) normal += base[i][2];
  }
  w.effective_stress_base_front = normal / ctx.front_window;
  w.max_lattice_velocity = solver.max_velocity();
  return w;
}

namespace {

/// The lattice's velocity field (lattice units, row-major j * nx + i) and solid fraction (PSM's, or 1 on the
/// nodes of the moving interpolated bounce-back discs).
struct LatticeFields {
  int nx = 0, ny = 0;
  std::vector<double> rho, ux, uy, solid;
};
LatticeFields lattice_fields(const lbm::Solver& solver) {
  LatticeFields f;
  f.nx = solver.nx();
  f.ny = solver.ny();
  solver.fields(f.rho, f.ux, f.uy);
  if (solver.psm_enabled()) {
    f.solid = solver.psm().solid_fraction();
  } else {
    f.solid.assign(static_cast<std::size_t>(f.nx) * f.ny, 0.0);
    for (int j = 0; j < f.ny; ++j)
      for (int i = 0; i < f.nx; ++i)
        if (solver.is_covered(i, j)) f.solid[static_cast<std::size_t>(j) * f.nx + i] = 1.0;
  }
  return f;
}

}  // namespace

Vortices find_vortices(const WetContext& ctx, LammpsSession& lmp, double front_x) {
  const CaseSpec& spec = *ctx.spec;
  const CaseGeometry& geo = *ctx.geo;
  FixLbmPsm& fix = fluid_fix(lmp);
  const lbm::Units& u = fix.units();
  const LatticeFields fields = lattice_fields(fix.lattice());
  const int nx = fields.nx, ny = fields.ny;
  const std::vector<double>&ux = fields.ux, &uy = fields.uy, &solid = fields.solid;
  // Q = (|Omega|^2 - |S|^2) / 2 from central differences, physical units [1/s^2].
  const double inv_dt = 1.0 / u.dt();
  const double g_red = driving_gravity(spec);
  const double rate = std::sqrt(g_red * geo.H_i) / geo.H_i;  // the collapse's rate scale [1/s]
  const double q_min = rate * rate;
  const double min_area_cells = kPi * geo.mean_diameter * geo.mean_diameter / (u.dx() * u.dx());
  auto at = [&](const std::vector<double>& f, int i, int j) {
    return f[static_cast<std::size_t>(j) * nx + i];
  };
  std::vector<char> vortex(static_cast<std::size_t>(nx) * ny, 0);
  for (int j = 1; j < ny - 1; ++j)
    for (int i = 1; i < nx - 1; ++i) {
      if (solid[static_cast<std::size_t>(j) * nx + i] > 0.0)
        continue;  // cells covered by grains are not fluid
      const double dudx = 0.5 * (at(ux, i + 1, j) - at(ux, i - 1, j)) * inv_dt;
      const double dudy = 0.5 * (at(ux, i, j + 1) - at(ux, i, j - 1)) * inv_dt;
      const double dvdx = 0.5 * (at(uy, i + 1, j) - at(uy, i - 1, j)) * inv_dt;
      const double dvdy = 0.5 * (at(uy, i, j + 1) - at(uy, i, j - 1)) * inv_dt;
      // |Omega|^2 = omega^2 / 2, |S|^2 = S_xx^2 + S_yy^2 + 2 S_xy^2.
      const double omega = dvdx - dudy, s_xy = 0.5 * (dudy + dvdx);
      const double q = 0.5 * (0.5 * omega * omega - (dudx * dudx + dvdy * dvdy + 2.0 * s_xy * s_xy));
      if (q > q_min) vortex[static_cast<std::size_t>(j) * nx + i] = 1;
    }
  // Connected regions (4-neighbours), flood fill.
  Vortices out;
  std::vector<int> stack;
  const double speed_scale = u.dx() / u.dt();
  for (std::size_t start = 0; start < vortex.size(); ++start) {
    if (vortex[start] != 1) continue;
    vortex[start] = 2;
    stack.assign(1, static_cast<int>(start));
    double cx = 0.0, peak = 0.0;
    long cells = 0;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int i = c % nx, j = c / nx;
      cx += i + 0.5;
      ++cells;
      peak = std::max(peak, std::hypot(ux[c], uy[c]));
      const int nb[4] = {c - 1, c + 1, c - nx, c + nx};
      const bool ok[4] = {i > 0, i<nx - 1, j> 0, j < ny - 1};
      for (int k = 0; k < 4; ++k)
        if (ok[k] && vortex[nb[k]] == 1) {
          vortex[nb[k]] = 2;
          stack.push_back(nb[k]);
        }
    }
    const double x_centroid = fix.params().x0 + cx / cells * u.dx();
    if (cells >= min_area_cells && std::abs(x_centroid - front_x) <= geo.H_i) {
      ++out.count;
      out.peak_speed = std::max(out.peak_speed, peak * speed_scale);
    }
  }
  return out;
}

CoarseFluid coarse_fluid_velocity(LammpsSession& lmp, std::size_t max_blocks) {
  FixLbmPsm& fix = fluid_fix(lmp);
  const lbm::Units& u = fix.units();
  const LatticeFields fields = lattice_fields(fix.lattice());
  const int nx = fields.nx, ny = fields.ny;
  const std::vector<double>&ux = fields.ux, &uy = fields.uy, &solid = fields.solid;
  CoarseFluid out;
  const double cells = static_cast<double>(nx) * ny;
  out.block = std::max(1, static_cast<int>(std::ceil(std::sqrt(cells / static_cast<double>(max_blocks)))));
  while (static_cast<std::size_t>((nx + out.block - 1) / out.block) * ((ny + out.block - 1) / out.block) >
         max_blocks)
    ++out.block;  // the square root's rounding can leave one row of blocks too many
  out.spacing = out.block * u.dx();
  const double speed_scale = u.dx() / u.dt();  // lattice velocity -> m/s
  const double x0 = fix.params().x0, y0 = fix.params().y0;
  for (int bj = 0; bj * out.block < ny; ++bj)
    for (int bi = 0; bi * out.block < nx; ++bi) {
      double fluid = 0.0, sx = 0.0, sy = 0.0, n = 0.0;
      for (int j = bj * out.block; j < std::min(ny, (bj + 1) * out.block); ++j)
        for (int i = bi * out.block; i < std::min(nx, (bi + 1) * out.block); ++i) {
          const std::size_t c = static_cast<std::size_t>(j) * nx + i;
          const double w = 1.0 - std::clamp(solid[c], 0.0, 1.0);
          fluid += w;
          sx += w * ux[c];
          sy += w * uy[c];
          n += 1.0;
        }
      // The block's nominal centre, on a uniform grid (streamlines need one); the last block of a row or
      // column may hold fewer cells than b x b.
      out.x.push_back(x0 + (bi + 0.5) * out.spacing);
      out.y.push_back(y0 + (bj + 0.5) * out.spacing);
      out.ux.push_back(fluid > 0.0 ? sx / fluid * speed_scale : 0.0);
      out.uy.push_back(fluid > 0.0 ? sy / fluid * speed_scale : 0.0);
      out.fluid_fraction.push_back(fluid / n);
    }
  return out;
}

void write_fluid_fields(LammpsSession& lmp, const std::string& path) {
  FixLbmPsm& fix = fluid_fix(lmp);
  const std::string tmp = path + ".tmp";
  try {
    lbm::write_vti(tmp, fix.lattice(), &fix.units());
  } catch (const lbm::IoError& e) {
    throw SimulationError(e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw SimulationError("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

std::vector<double> gather_base_normal(LammpsSession& lmp) {
  auto** base = static_cast<double**>(lammps_extract_fix(lmp.lammps(), "base", 1, 2, 0, 0));
  auto* atom = lmp.lammps()->atom;
  std::vector<double> mine;
  for (int i = 0; i < atom->nlocal; ++i) {
    mine.push_back(static_cast<double>(atom->tag[i]));
    mine.push_back(base ? base[i][2] : 0.0);
  }
  MPI_Comm comm = lmp.lammps()->world;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(ranks), displs(ranks);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  int total = 0;
  for (int r = 0; r < ranks; ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<double> all(rank == 0 ? static_cast<std::size_t>(total) : 0);
  MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, comm);
  if (rank != 0) return {};
  std::vector<std::pair<double, double>> by_tag;
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) by_tag.emplace_back(all[k], all[k + 1]);
  std::sort(by_tag.begin(), by_tag.end());
  std::vector<double> out;
  out.reserve(by_tag.size());
  for (const auto& p : by_tag) out.push_back(p.second);
  return out;
}

void gather_for_wet_measurements(LammpsSession& lmp, std::vector<double>& base_normal) {
  if (lmp.ranks() == 1) return;
  fluid_fix(lmp).gather_lattice();
  base_normal = gather_base_normal(lmp);
}

}  // namespace runout
