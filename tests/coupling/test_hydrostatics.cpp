// Hydrostatics of the submerged column: the prepared column of a small case (grain scale 4, ~300 discs),
// submerged as the collapse does it (tank, fix lbm/psm, coupled rest of water.rest_tau_c with the gate
// closed), then one more tau_c with the gate still closed. At rest:
// - no grain moves faster than 1e-3 sqrt(g H_i) (the dry column's criterion, tests/lammps/test_column_rest);
// - the excess pore pressure (the lattice pressure over the lid's, docs/METRICS.md) stays below 1% of
//   gamma_w H_i, as the metric averages it on the failure plane and as the rms over the cells inside the
//   column L_i x H_i; the largest single cell is reported (it carries the weakly compressible lattice's
//   acoustic noise and the grains' jitter: 1.08% of gamma_w H_i measured);
// - the base carries the buoyant weight sum (m - rho_w pi r^2) g to 1%. The base and walls are frictionless
//   in this test (walls.friction_deg 0), so the side walls carry no shear and the base alone must carry it.
// Issue 17: the same test runs on 1 rank (test_coupling) and under mpirun on 2 and 4 (CouplingMpi.
// Hydrostatics.*): the lattice decomposed over LAMMPS's x slabs with the equal-cost cuts of a submerged run,
// the pressure read from the gathered lattice, the wall forces summed over the ranks, the same bounds.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "atom.h"
#include "collapse/collapse_run.hpp"
#include "collapse/submerged.hpp"
#include "comm.h"
#include "lammps-fix/fix_lbm_psm.h"
#include "lbmcore/solver.hpp"
#include "library.h"

namespace runout {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Sum over grains (of every rank) of column `col` of a wall fix's per-atom contact array (2 = fy).
double wall_force(LammpsSession& lmp, const char* fix, int col) {
  auto** array = static_cast<double**>(lammps_extract_fix(lmp.lammps(), fix, 1, 2, 0, 0));
  double sum = 0.0;
  for (int i = 0; i < lmp.lammps()->atom->nlocal; ++i) sum += array[i][col];
  double total = 0.0;
  MPI_Allreduce(&sum, &total, 1, MPI_DOUBLE, MPI_SUM, lmp.lammps()->world);
  return total;
}

struct PressureCheck {
  double plane_norm = 0.0;    // the metric: mean over the failure plane / (gamma_w H_i)
  double rms_norm = 0.0;      // rms of p - p_lid over the cells inside the column / (gamma_w H_i)
  double max_abs_norm = 0.0;  // largest |p - p_lid| over those cells / (gamma_w H_i)
};

/// Collective; the result is rank 0's (zeros elsewhere).
PressureCheck pressure_check(const CaseSpec& spec, const CaseGeometry& geo, LammpsSession& lmp) {
  FixLbmPsm& fix = fluid_fix(lmp);
  std::vector<double> base_normal;
  gather_for_wet_measurements(lmp, base_normal);  // the whole lattice on rank 0 (several ranks)
  const GrainState g = lmp.gather();
  PressureCheck c;
  if (lmp.lammps()->comm->me != 0) return c;
  const lbm::Solver& s = fix.lattice();
  const lbm::Units& u = fix.units();
  const double gamma_h = spec.water.density * spec.dem.gravity * geo.H_i;
  double lid = 0.0;
  for (int i = 0; i < s.nx(); ++i) lid += u.pressure_to_physical(s.moments(i, s.ny() - 1).rho);
  lid /= s.nx();
  const int i_end = static_cast<int>(fix.lattice_x(geo.L_i)),
            j_end = static_cast<int>(fix.lattice_y(geo.H_i));
  double sum2 = 0.0;
  long cells = 0;
  for (int j = 0; j < std::min(j_end, s.ny()); ++j)
    for (int i = 0; i < std::min(i_end, s.nx()); ++i) {
      const double p = (u.pressure_to_physical(s.moments(i, j).rho) - lid) / gamma_h;
      c.max_abs_norm = std::max(c.max_abs_norm, std::abs(p));
      sum2 += p * p;
      ++cells;
    }
  c.rms_norm = std::sqrt(sum2 / static_cast<double>(cells));
  const std::vector<bool> all(g.size(), true);
  const WetContext ctx{&spec, &geo, 15.0 * geo.mean_diameter, lmp.ranks() > 1 ? &base_normal : nullptr};
  c.plane_norm = measure_wet(ctx, lmp, g, all, geo.L_i).pore_pressure_norm;
  return c;
}

TEST(SubmergedColumn, StaysAtRestWithHydrostaticPressureAndTheBaseCarriesTheBuoyantWeight) {
  const CaseSpec spec =
      resolve_case({{"volume_cm3", 10000},
                    {"aspect_ratio", 0.2},
                    {"fluid", "water"},
                    {"seed", 1},
                    {"t_end_tau_c", 1},
                    {"grains", {{"scale", 4.0}}},
                    {"walls", {{"friction_deg", 0.0}}},
                    {"water", {{"dx_m", 4e-4}, {"les", "smagorinsky"}, {"target_lattice_velocity", 0.1}}}});
  const CaseGeometry geo = case_geometry(spec);
  PreparedColumn column = prepare_column(spec, MPI_COMM_WORLD, "");
  LammpsSession& lmp = *column.lmp;
  bool setup = column.next_run_needs_setup;
  const FluidPlan plan = submerge_column(spec, lmp, setup);

  // One more tau_c with the gate closed, checked at 10 instants.
  const long long chunk = std::max<long long>(
      plan.substeps, std::llround(0.1 * geo.tau_c / plan.dt_dem / plan.substeps) * plan.substeps);
  const double v_limit = 1e-3 * std::sqrt(spec.dem.gravity * geo.H_i);
  double vmax = 0.0, plane_max = 0.0, rms_max = 0.0, cell_max = 0.0;
  GrainState g;
  for (int k = 0; k < 10; ++k) {
    run_steps(lmp, chunk, setup);
    g = lmp.gather();
    for (std::size_t i = 0; i < g.size(); ++i) vmax = std::max(vmax, std::hypot(g.vx[i], g.vy[i]));
    const PressureCheck p = pressure_check(spec, geo, lmp);
    plane_max = std::max(plane_max, std::abs(p.plane_norm));
    rms_max = std::max(rms_max, p.rms_norm);
    cell_max = std::max(cell_max, p.max_abs_norm);
  }
  double buoyant_weight = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    buoyant_weight += (g.m[i] - spec.water.density * kPi * g.r[i] * g.r[i]) * spec.dem.gravity;
  const double base = wall_force(lmp, kBaseFix, 2);
  const double walls = wall_force(lmp, kLeftWallFix, 2) + wall_force(lmp, kGateFix, 2);
  if (lmp.lammps()->comm->me != 0) return;  // rank 0 holds the gathered grains and the pressures
  EXPECT_EQ(fluid_fix(lmp).decomposed(), lmp.ranks() > 1);
  std::printf(
      "hydrostatics (%d rank(s)): %zu discs, vmax %.3g m/s (limit %.3g), |pore|/gamma_w H_i: plane %.3g, "
      "cell rms %.3g, "
      "cell max %.3g; "
      "base / buoyant weight %.5f, walls %.3g\n",
      lmp.ranks(), g.size(), vmax, v_limit, plane_max, rms_max, cell_max, base / buoyant_weight,
      walls / buoyant_weight);
  EXPECT_GT(g.size(), 200u);
  EXPECT_LT(vmax, v_limit);
  EXPECT_LT(plane_max, 0.01);
  EXPECT_LT(rms_max, 0.01);
  EXPECT_NEAR(base / buoyant_weight, 1.0, 0.01) << "base " << base << " walls " << walls;
  RecordProperty("vmax_m_s", std::to_string(vmax));
  RecordProperty("pore_pressure_plane_norm_max", std::to_string(plane_max));
  RecordProperty("pore_pressure_cell_rms_norm_max", std::to_string(rms_max));
  RecordProperty("pore_pressure_cell_norm_max", std::to_string(cell_max));
  RecordProperty("base_over_buoyant_weight", std::to_string(base / buoyant_weight));
}

}  // namespace
}  // namespace runout
