// The prepared column (deposition, compaction, trim, relaxation) as the collapse starts from it:
// packing and dimensions as requested, and with the gate closed it stays at rest while the base and the
// walls carry exactly its weight (validation.md: base normal force + wall shear = total weight).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "atom.h"
#include "case/dem_setup.hpp"
#include "case/measure.hpp"
#include "collapse/collapse_run.hpp"
#include "lammps.h"
#include "library.h"

namespace runout {
namespace {

CaseSpec small_column(double scale, std::uint32_t seed) {
  return resolve_case({{"volume_cm3", 10000},
                       {"aspect_ratio", 0.2},
                       {"fluid", "none"},
                       {"seed", seed},
                       {"t_end_tau_c", 1},
                       {"grains", {{"scale", scale}}}});
}

/// Sum over grains of column `col` of a wall fix's per-atom contact array (1 = fx, 2 = fy).
double wall_force(LammpsSession& lmp, const char* fix, int col) {
  auto** array = static_cast<double**>(lammps_extract_fix(lmp.lammps(), fix, 1, 2, 0, 0));
  double local = 0.0, total = 0.0;
  for (int i = 0; i < lmp.lammps()->atom->nlocal; ++i) local += array[i][col];
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

class PreparedColumnTest : public ::testing::Test {
 protected:
  // Grain scale 2: ~1,300 discs, ~15 grain layers: enough layers for a bulk, fast enough for CI.
  static void SetUpTestSuite() {
    spec_ = small_column(2.0, 4);
    column_ = std::make_unique<PreparedColumn>(prepare_column(spec_, MPI_COMM_WORLD, ""));
  }
  static void TearDownTestSuite() { column_.reset(); }  // LAMMPS goes before MPI_Finalize
  static inline CaseSpec spec_{};
  static inline std::unique_ptr<PreparedColumn> column_;
};

// The bulk packing counts each disc's area inside the window [3 d_max, L_i - 3 d_max] x [3 d_max, H_i - 3
// d_max]: a square lattice of touching discs (spacing 2r) fills any window whose sides are whole spacings
// with exactly pi/4, wherever its edges cut the discs. A disc centred just inside an edge counts half its
// area (counting whole discs by their centre counted all of it). A column under 6 d_max tall has no window:
// NaN.
TEST(ColumnStats, BulkPackingClipsDiscsToTheWindow) {
  const double r = 1e-3;
  CaseGeometry g{};
  g.r_max = r;                  // window margin m = 6 r
  g.L_i = 12 * r + 10 * 2 * r;  // window 10 x 4 spacings
  g.H_i = 12 * r + 4 * 2 * r;
  GrainState s;
  for (int i = 0; i * 2 * r <= g.L_i + 2 * r; ++i)
    for (int j = 0; j * 2 * r <= g.H_i + 2 * r; ++j) {
      s.tag.push_back(static_cast<int>(s.tag.size()) + 1);
      s.x.push_back(0.37 * r + i * 2 * r);  // rows and columns cut by every window edge
      s.y.push_back(0.81 * r + j * 2 * r);
      s.r.push_back(r);
    }
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(column_stats(s, g).packing_bulk, pi / 4, 1e-12);
  GrainState one;
  one.tag = {1};
  one.x = {6 * r + 1e-12 * r};  // on the window's left edge, mid-height
  one.y = {10 * r};
  one.r = {r};
  EXPECT_NEAR(column_stats(one, g).packing_bulk, (pi * r * r / 2) / (20 * r * 8 * r), 1e-9);
  g.H_i = 11.9 * r;  // under 12 r_max: no window
  EXPECT_TRUE(std::isnan(column_stats(s, g).packing_bulk));
}

// Packing within [0.80, 0.86] (the paper: 84%) and the column within 2% of the requested L_i x H_i. The
// packing is the area fraction of the bulk, 3 d_max inside the walls and the top (discs clipped): the trimmed
// top's roughness lowers the bounding-box fraction by ~r / H_i, which at grain scale 2 is 3%.
TEST_F(PreparedColumnTest, PackingAndDimensions) {
  const CaseGeometry g = case_geometry(spec_);
  const ColumnStats stats = column_stats(column_->lmp->gather(), g);
  const double packing = stats.packing_bulk;
  EXPECT_GE(packing, 0.80);
  EXPECT_LE(packing, 0.86);
  RecordProperty("packing_bounding_box", std::to_string(stats.packing_box));
  EXPECT_NEAR(stats.height / g.H_i, 1.0, 0.02);
  EXPECT_NEAR(stats.length / g.L_i, 1.0, 0.02);
  EXPECT_TRUE(column_->relaxation.converged);
  RecordProperty("packing", std::to_string(packing));
}

// Gate closed for one tau_c: no grain moves faster than 1e-3 sqrt(g H_i) (a static pile's creep is far
// below: this catches energy injection and a column that was not in equilibrium), the front stays within
// 1% of a grain diameter, and sum of wall forces = weight to 0.5%.
TEST_F(PreparedColumnTest, StaysAtRestAndWallsCarryTheWeight) {
  const CaseGeometry g = case_geometry(spec_);
  LammpsSession& lmp = *column_->lmp;
  const GrainState before = lmp.gather();
  const DemParameters dem = derive_dem(spec_);
  run_steps(lmp, std::llround(g.tau_c / dem.dt), column_->next_run_needs_setup);
  const GrainState after = lmp.gather();
  double vmax = 0.0, weight = 0.0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    vmax = std::max(vmax, std::hypot(after.vx[i], after.vy[i]));
    weight += after.m[i] * spec_.dem.gravity;
  }
  EXPECT_LT(vmax, 1e-3 * std::sqrt(spec_.dem.gravity * g.H_i));
  const auto all = std::vector<bool>(after.size(), true);
  EXPECT_NEAR(measure::extent(after.discs(), all).front_x, measure::extent(before.discs(), all).front_x,
              0.01 * g.mean_diameter);
  const double base = wall_force(lmp, kBaseFix, 2);
  const double walls = wall_force(lmp, kLeftWallFix, 2) + wall_force(lmp, kGateFix, 2);
  EXPECT_NEAR((base + walls) / weight, 1.0, 0.005)
      << "base " << base << " walls " << walls << " weight " << weight;
  // Janssen-like: frictional side walls carry a few per cent of the weight, not more.
  EXPECT_LT(std::abs(walls) / weight, 0.1);
  RecordProperty("wall_share_of_weight", std::to_string(walls / weight));
}

// Every column reaches the collapse through its restart file. The frictional contacts of a column at rest
// carry tangential spring forces; were the contact histories (pair granular's NEIGH_HISTORY, the wall fixes')
// lost on reading, each grain would start out of balance by a sizeable fraction of its weight. After the
// load the net force on a grain (gravity included) must be a small fraction of its weight: rms below 2%.
/// rms over grains of |net force| / weight after `run 0` (forces of the current state, gravity included).
double rms_net_force_over_weight(LammpsSession& lmp, double g) {
  lmp.command("run 0 post no");
  auto* atom = lmp.lammps()->atom;
  double local[2] = {0.0, 0.0}, total[2] = {0.0, 0.0};
  for (int i = 0; i < atom->nlocal; ++i) {
    const double ratio = std::hypot(atom->f[i][0], atom->f[i][1]) / (atom->rmass[i] * g);
    local[0] += ratio * ratio;
    local[1] += 1.0;
  }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return std::sqrt(total[0] / total[1]);
}

TEST_F(PreparedColumnTest, ContactHistoriesSurviveTheRestartFile) {
  const double g = spec_.dem.gravity;
  const double with_history = rms_net_force_over_weight(*column_->lmp, g);
  column_->next_run_needs_setup = true;
  // The same positions without any history (a fresh instance): the imbalance the check must tell apart.
  const GrainState s = column_->lmp->gather();
  std::vector<measure::Disc> discs = s.discs();
  long n = static_cast<long>(discs.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  discs.resize(static_cast<std::size_t>(n));
  MPI_Bcast(discs.data(), static_cast<int>(3 * n), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  const CaseGeometry geo = case_geometry(spec_);
  const DemParameters dem = derive_dem(spec_);
  LammpsSession fresh(MPI_COMM_WORLD, "");
  fresh.commands(box_commands(-geo.L_i, 3 * geo.L_i, -geo.H_i, 3 * geo.H_i, dem.skin, dem.dt));
  fresh.create_discs(discs, spec_.grains.density);
  fresh.commands(pair_commands(spec_.contact, dem.tsuji_grains, spec_.contact.friction_deg));
  for (const char* wall : {"yplane 0 NULL", "xplane 0 NULL"})
    fresh.command(wall_fix_command(std::string("w") + wall[0] + wall[7], spec_.walls, dem.tsuji_walls,
                                   spec_.walls.friction_deg, wall));
  fresh.command(wall_fix_command("gate", spec_.walls, dem.tsuji_walls, spec_.walls.friction_deg,
                                 "xplane NULL " + num(geo.L_i)));
  fresh.command("fix gravity all gravity " + num(g) + " vector 0 -1 0");
  const double without_history = rms_net_force_over_weight(fresh, g);
  EXPECT_LT(with_history, 0.02);
  EXPECT_GT(without_history, 5.0 * with_history);
  RecordProperty("rms_net_force_over_weight", std::to_string(with_history));
  RecordProperty("rms_net_force_over_weight_without_history", std::to_string(without_history));
  std::printf("rms |net force| / weight after the load: %.3g (without histories: %.3g)\n", with_history,
              without_history);
}

}  // namespace
}  // namespace runout
