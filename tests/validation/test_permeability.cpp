// The permeability measurement (fluid/permeability.hpp, `runout fluid permeability`):
// PermeabilityPhysics.* (label validation): a periodic square array of discs against Sangani & Acrivos 1982 /
// Drummond & Tahir 1984, and a cut window of a square array between buffers against the periodic array;
// PermeabilityCli.* (label quick): refusals (exit 2 naming the option and the value) and the JSON output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fluid/permeability.hpp"
#include "tests/support/run_cli.hpp"

namespace {

namespace fs = std::filesystem;
namespace fluid = runout::fluid;
namespace lbm = runout::lbm;

/// Drummond & Tahir 1984 (Int. J. Multiphase Flow 10, 515), Eq. for flow normal to a square array of
/// cylinders of radius a at solid fraction c; the same series as Sangani & Acrivos 1982 (Int. J. Multiphase
/// Flow 8, 193), F / (mu U) = 4 pi / (-ln c / 2 - 0.738 + c - 0.887 c^2 + 2.038 c^3), k = (pi a^2 / c) mu U /
/// F. Truncated at O(c^4): at c = 0.1 the neglected terms are ~1e-4 of the bracket.
double square_array_k(double a, double c) {
  return a * a / (8.0 * c) * (-std::log(c) - 1.476 + 2.0 * c - 1.774 * c * c + 4.076 * c * c * c);
}

fluid::PermeabilityOptions periodic_options(fluid::PermeabilityCoupling coupling, double tau) {
  fluid::PermeabilityOptions o;
  o.coupling = coupling;
  o.radius_ratio = 1.0;
  o.collision.op = lbm::Operator::kMrt;
  o.collision.tau = tau;
  o.body_force = 1e-7;
  o.periodic_window = true;
  o.free_slip_y = false;
  o.steady_tolerance = 1e-7;
  o.steady_interval = 200;
  return o;
}

constexpr double kCell = 40.0;                                       // unit cell of the array, cells
constexpr double kFraction = 0.1;                                    // solid fraction
const double kRadius = std::sqrt(kFraction * kCell * kCell / M_PI);  // 7.14 cells

// One disc in a 40 x 40 periodic cell at c = 0.1, tau 0.8 (where both couplings are accurate: the
// tau-dependence of bounce-back walls is small there). Interpolated bounce-back is second order: 1 %.
TEST(PermeabilityPhysics, SquareArrayIbbMatchesSanganiAcrivos) {
  const auto r = fluid::measure_permeability({{20.0, 20.0, kRadius}}, 40, 40,
                                             periodic_options(fluid::PermeabilityCoupling::kIbb, 0.8));
  const double expected = square_array_k(kRadius, kFraction);
  ASSERT_TRUE(r.steady);
  EXPECT_NEAR(r.k / expected, 1.0, 0.01) << "k = " << r.k << " cells^2, expected " << expected;
  EXPECT_LT(r.reynolds, 0.05);
}

// PSM (Noble-Torczynski) on the same array: the partially covered cells smear the wall over a cell, 3 %.
TEST(PermeabilityPhysics, SquareArrayPsmMatchesSanganiAcrivos) {
  const auto r = fluid::measure_permeability({{20.0, 20.0, kRadius}}, 40, 40,
                                             periodic_options(fluid::PermeabilityCoupling::kPsm, 0.8));
  const double expected = square_array_k(kRadius, kFraction);
  ASSERT_TRUE(r.steady);
  EXPECT_NEAR(r.k / expected, 1.0, 0.03) << "k = " << r.k << " cells^2, expected " << expected;
}

// The window set-up for a non-periodic cut: a square array (unit cell 20, c = 0.3, a = 6.2) cut into a
// window 8 x 4 unit cells long and high, between buffers of 2 a, free slip at its bottom and top, against the
// periodic unit cell. The y edges pass through disc centres (symmetry lines of the array: a mirror there is
// exact), so what is tested is the x faces and the interior gradient 2 a inside them. Two cuts in x: through
// disc centres (x0 = 0) and at an arbitrary offset (x0 = 7). Measured: 0.2-0.8 % (ibb and psm; 16 unit cells
// 0.01-0.4 %; 4 unit cells 2-4 %, the interior then holds under 3 periods); k_whole, faces included, is
// 4-6 % low at 8 unit cells.
TEST(PermeabilityPhysics, CutWindowBetweenBuffersMatchesThePeriodicArray) {
  const double cell = 20.0, c = 0.3, a = std::sqrt(c * cell * cell / M_PI);
  for (const auto coupling : {fluid::PermeabilityCoupling::kIbb, fluid::PermeabilityCoupling::kPsm}) {
    fluid::PermeabilityOptions po = periodic_options(coupling, 0.8);
    const auto periodic = fluid::measure_permeability({{10.0, 10.0, a}}, 20, 20, po);
    for (const double x0 : {0.0, 7.0}) {
      const double y0 = 10.0;
      std::vector<fluid::GrainDisc> grains;
      for (int m = -2; m < 12; ++m)
        for (int n = -2; n < 8; ++n) grains.push_back({10.0 + m * cell, 10.0 + n * cell, a});
      const fluid::WindowGrains wg = fluid::window_grains(grains, x0, y0, 160.0, 80.0, 1.0);
      EXPECT_EQ(wg.nx, 160);
      EXPECT_EQ(wg.discs.size(), 8u * 5u);
      EXPECT_NEAR(wg.solid_fraction, c, 0.002);
      fluid::PermeabilityOptions wo = po;
      wo.periodic_window = false;
      wo.free_slip_y = true;
      wo.buffer = static_cast<int>(std::ceil(2.0 * a));
      wo.interior_margin = 2.0 * a;
      const auto window = fluid::measure_permeability(wg.discs, wg.nx, wg.ny, wo);
      ASSERT_TRUE(window.steady);
      EXPECT_NEAR(window.k / periodic.k, 1.0, 0.015)
          << fluid::to_string(coupling) << " x0 " << x0 << ": window k = " << window.k << ", periodic "
          << periodic.k;
      EXPECT_LT(window.k_whole, window.k);
    }
  }
}
class PermeabilityCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("runout_permeability_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    column_ = (dir_ / "column.csv").string();
    std::ofstream f(column_);
    f << "x,y,r\n";
    // A 4 x 4 square array of 1 mm discs on a 2.5 mm pitch, 0.1 mm lattice: 10 cells per radius.
    for (int m = 0; m < 4; ++m)
      for (int n = 0; n < 4; ++n) f << 1.25e-3 + m * 2.5e-3 << "," << 1.25e-3 + n * 2.5e-3 << ",1e-3\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  runout::testing::CliResult run(const std::string& args) {
    return runout::testing::run_cli(RUNOUT_EXE, "fluid permeability --column " + column_ + " " + args);
  }
  fs::path dir_;
  std::string column_;
};

TEST_F(PermeabilityCli, RefusesBadOptionsNamingThem) {
  const std::string json = (dir_ / "out.json").string();
  struct Case {
    std::string args, field;
  } cases[] = {
      {"--dx-m 1e-4 --window 0,0,1,1 --fractions --coupling lbm --json " + json, "--coupling"},
      {"--dx-m 1e-4 --window 0,0,1 --json " + json, "--window"},
      {"--dx-m 1e-4 --window 0,0,2,1 --fractions --json " + json, "--window"},
      {"--dx-m 1e-4 --window 0,0,1,1 --fractions --radius-ratio 1.2 --json " + json, "--radius-ratio"},
      {"--dx-m 1e-4 --window 0,0,1,1 --fractions --tau 0.5 --json " + json, "--tau"},
      {"--dx-m -1 --window 0,0,1,1 --fractions --json " + json, "--dx-m"},
  };
  for (const Case& c : cases) {
    const auto r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.field), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(json)) << c.args;
  }
  const auto missing =
      runout::testing::run_cli(RUNOUT_EXE, "fluid permeability --column " + (dir_ / "none.csv").string() +
                                               " --dx-m 1e-4 --window 0,0,1,1 --fractions");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("--column"), std::string::npos) << missing.output;
}

TEST_F(PermeabilityCli, WritesOneRunPerCouplingRatioAndTau) {
  const std::string json = (dir_ / "out.json").string();
  const auto r =
      run("--dx-m 1e-4 --window 0.25,0.25,0.5,0.5 --fractions --coupling psm,ibb --radius-ratio 0.8,0.9 "
          "--tau 0.8 "
          "--tolerance 1e-4 --json " +
          json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream f(json);
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["windows"].size(), 1u);
  const auto& w = j["windows"][0];
  EXPECT_EQ(w["nx"], 49);  // half of L_i = 9.75 mm at 0.1 mm
  EXPECT_EQ(w["runs"].size(), 4u);
  for (const auto& run : w["runs"]) {
    EXPECT_TRUE(run["steady"].get<bool>());
    EXPECT_GT(run["k_cells2"].get<double>(), 0.0);
  }
  // A smaller hydrodynamic radius is more permeable, for either coupling.
  EXPECT_GT(w["runs"][0]["k_cells2"].get<double>(), w["runs"][1]["k_cells2"].get<double>());
  EXPECT_GT(w["runs"][2]["k_cells2"].get<double>(), w["runs"][3]["k_cells2"].get<double>());
}

}  // namespace
