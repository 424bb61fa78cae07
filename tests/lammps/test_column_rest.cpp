// The prepared column (deposition, compaction, trim, relaxation) as the collapse starts from it:
// packing and dimensions as requested, and with the gate closed it stays at rest while the base and the
// walls carry exactly its weight (validation.md: base normal force + wall shear = total weight).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <memory>

#include "atom.h"
#include "collapse/collapse_run.hpp"
#include "collapse/measure.hpp"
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

// Packing within [0.80, 0.86] (the paper: 84%) and the column within 2% of the requested L_i x H_i. The
// packing is the area fraction of the bulk, 3 d_max away from the walls and the top (by centre): the trimmed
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

}  // namespace
}  // namespace runout
