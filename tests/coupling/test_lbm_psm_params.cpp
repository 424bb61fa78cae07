// fix lbm/psm's keyword table: defaults (and that the docs quote them), the one-of tau/substeps rule, errors
// naming keyword and value, the rendering back to words (params -> words -> params exact for every field),
// the sub-cycling ratio derived from the two time steps, and refusals outside lbmcore's stability limits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "lammps-fix/lbm_psm_params.hpp"

namespace runout {
namespace {

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

std::string error_of(const std::string& args, double dt_dem = 0.0) {
  try {
    const LbmPsmParams p = parse_lbm_psm_args(words(args));
    if (dt_dem > 0.0) make_lbm_psm_setup(p, dt_dem);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LbmPsmParams, DefaultsAreThePapers) {
  const LbmPsmParams p = parse_lbm_psm_args(words("dx 1e-4 size 100 50 tau 0.504"));
  EXPECT_EQ(p.op, lbm::Operator::kMrt);
  EXPECT_DOUBLE_EQ(p.rho, 1000.0);
  EXPECT_DOUBLE_EQ(p.nu, 1e-6);
  EXPECT_DOUBLE_EQ(p.hradius, 0.8);
  EXPECT_EQ(p.weighting, lbm::PsmWeighting::kNobleTorczynski);
  EXPECT_EQ(p.coupling, FluidCoupling::psm);
  EXPECT_EQ(p.xbound, FluidBound::wall);
  EXPECT_DOUBLE_EQ(p.max_lattice_velocity, 0.35);
  EXPECT_EQ(p.check, 100);
  EXPECT_EQ(lbm_psm_defaults().tau, 0.0) << "tau and substeps have no default: one of them is required";
  EXPECT_EQ(lbm_psm_defaults().substeps, 0);
}

// Bit-exact equality of every field. The structured binding lists every member: a field added to
// LbmPsmParams without a line here does not compile, so the round trip below covers every field.
void expect_same(const LbmPsmParams& a, const LbmPsmParams& b) {
  const auto& [dx, nx, ny, x0, y0, rho, nu, tau, substeps, op, les, smagorinsky, hradius, umax, xbound,
               ybound, buoyancy_g, check, weighting, precision, max_lattice_velocity, coupling] = a;
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  EXPECT_TRUE(same(dx, b.dx)) << dx << " " << b.dx;
  EXPECT_EQ(nx, b.nx);
  EXPECT_EQ(ny, b.ny);
  EXPECT_TRUE(same(x0, b.x0)) << x0 << " " << b.x0;
  EXPECT_TRUE(same(y0, b.y0)) << y0 << " " << b.y0;
  EXPECT_TRUE(same(rho, b.rho)) << rho << " " << b.rho;
  EXPECT_TRUE(same(nu, b.nu)) << nu << " " << b.nu;
  EXPECT_TRUE(same(tau, b.tau)) << tau << " " << b.tau;
  EXPECT_EQ(substeps, b.substeps);
  EXPECT_EQ(op, b.op);
  EXPECT_EQ(les, b.les);
  EXPECT_TRUE(same(smagorinsky, b.smagorinsky)) << smagorinsky << " " << b.smagorinsky;
  EXPECT_TRUE(same(hradius, b.hradius)) << hradius << " " << b.hradius;
  EXPECT_TRUE(same(umax, b.umax)) << umax << " " << b.umax;
  EXPECT_EQ(xbound, b.xbound);
  EXPECT_EQ(ybound, b.ybound);
  EXPECT_TRUE(same(buoyancy_g, b.buoyancy_g)) << buoyancy_g << " " << b.buoyancy_g;
  EXPECT_EQ(check, b.check);
  EXPECT_EQ(weighting, b.weighting);
  EXPECT_EQ(precision, b.precision);
  EXPECT_TRUE(same(max_lattice_velocity, b.max_lattice_velocity))
      << max_lattice_velocity << " " << b.max_lattice_velocity;
  EXPECT_EQ(coupling, b.coupling);
}

std::string joined(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += (s.empty() ? "" : " ") + x;
  return s;
}

// Every field away from its default (and numbers with no short decimal form), rendered and parsed back.
TEST(LbmPsmParams, ToArgsRoundTripsEveryField) {
  LbmPsmParams p = lbm_psm_defaults();
  p.dx = 0.1 / 3.0;
  p.nx = 1118;
  p.ny = 224;
  p.x0 = -1.0 / 7.0;
  p.y0 = 2e-310;  // subnormal
  p.rho = 998.2071;
  p.nu = 1.0034e-6;
  p.substeps = 17;
  p.op = lbm::Operator::kTrt;
  p.les = true;
  p.smagorinsky = 0.17;
  p.hradius = 0.85;
  p.umax = 0.5226500999012581;
  p.xbound = FluidBound::periodic;
  p.ybound = FluidBound::periodic;
  p.buoyancy_g = 9.81;
  p.check = 50;
  p.weighting = lbm::PsmWeighting::kLinear;
  p.precision = lbm::Precision::kFloat32;
  p.max_lattice_velocity = 0.3;
  p.coupling = FluidCoupling::ibb;
  expect_same(parse_lbm_psm_args(to_args(p)), p);
  EXPECT_EQ(joined(to_args(p)),
            "dx 0.033333333333333333 size 1118 224 origin -0.14285714285714285 1.9999999999999939e-310 rho "
            "998.20709999999997 nu 1.0034e-06 substeps 17 collision trt les yes smagorinsky "
            "0.17000000000000001 hradius 0.84999999999999998 umax 0.5226500999012581 xbound periodic ybound "
            "periodic buoyancy 9.8100000000000005 weighting linear coupling ibb check 50 vlimit "
            "0.29999999999999999 precision f32");
  // The other operators and tau instead of substeps.
  p.substeps = 0;
  p.tau = 0.504;
  for (lbm::Operator op : {lbm::Operator::kBgk, lbm::Operator::kMrt}) {
    p.op = op;
    expect_same(parse_lbm_psm_args(to_args(p)), p);
  }
  // And the fix's defaults, which to_args leaves out where it may.
  LbmPsmParams d = lbm_psm_defaults();
  d.dx = 1e-4;
  d.nx = d.ny = 10;
  d.tau = 0.6;
  expect_same(parse_lbm_psm_args(to_args(d)), d);
  EXPECT_EQ(
      joined(to_args(d)),
      "dx 0.0001 size 10 10 rho 1000 nu 9.9999999999999995e-07 tau 0.59999999999999998 collision mrt les no "
      "smagorinsky 0.10000000000000001 hradius 0.80000000000000004 umax 0 buoyancy 0 weighting nt check 100 "
      "precision f64");
}

// 17 significant digits read back to the same double (IEEE 754 binary64 needs at most 17): checked on a
// 50,000 doubles of random bits (every exponent) as the lattice spacing.
TEST(LbmPsmParams, NumbersReadBackToTheSameDouble) {
  std::mt19937_64 bits(20261221);
  LbmPsmParams p = lbm_psm_defaults();
  p.nx = p.ny = 10;
  p.substeps = 1;
  int tried = 0;
  for (int k = 0; k < 50000; ++k) {
    const std::uint64_t b = bits() & ~(std::uint64_t{1} << 63);  // positive: dx > 0
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v) || v == 0.0) continue;
    p.dx = v;
    const double back = parse_lbm_psm_args(to_args(p)).dx;
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << joined(to_args(p));
    ++tried;
  }
  EXPECT_GT(tried, 49000);
}

TEST(LbmPsmParams, ErrorsNameTheKeywordAndTheValue) {
  EXPECT_NE(error_of("dx 1e-4 size 100 50 tau abc").find("keyword tau: needs a number > 0.5, got 'abc'"),
            std::string::npos);
  EXPECT_NE(error_of("dx -1 size 10 10 tau 0.6").find("keyword dx"), std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.6 hradius 1.2").find("'1.2'"), std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.6 collision lbgk").find("'lbgk'"), std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.6 colour red").find("unknown keyword 'colour'"),
            std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau").find("keyword tau: needs 1 value"), std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10").find("exactly one of the keywords tau and substeps"),
            std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.6 substeps 3").find("exactly one"), std::string::npos);
  EXPECT_NE(error_of("size 10 10 tau 0.6").find("dx is required"), std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.6 coupling imb")
                .find("keyword coupling: needs psm or ibb, got 'imb'"),
            std::string::npos);
}

TEST(LbmPsmParams, SubcyclingRatioFromTheTwoTimeSteps) {
  // The paper's operating point, tau 0.504, dx 0.1 mm, nu 1e-6 (docs/CASE.md, water.tau and water.dx_m):
  // dt_fluid = 0.004 * 1e-8 / 3e-6 = 1.333e-5 s.
  int n = 0;
  const double dt = dem_step_for_fluid(0.504, 1e-4, 1e-6, 1.2e-6, &n);
  EXPECT_EQ(n, 12);
  EXPECT_NEAR(dt * n, 0.004e-8 / 3e-6, 1e-18);
  const LbmPsmSetup s = make_lbm_psm_setup(parse_lbm_psm_args(words("dx 1e-4 size 10 10 tau 0.504")), dt);
  EXPECT_EQ(s.substeps, 12);
  EXPECT_NEAR(s.units.tau(), 0.504, 1e-12);
  // A DEM step that does not divide the fluid step is refused with the step to use.
  const std::string e = error_of("dx 1e-4 size 10 10 tau 0.504", 1.2e-6);
  EXPECT_NE(e.find("not a whole number of DEM steps"), std::string::npos) << e;
  EXPECT_NE(e.find("12 substeps"), std::string::npos) << e;
  // The override: substeps fixes the fluid step, tau follows.
  const LbmPsmSetup o = make_lbm_psm_setup(parse_lbm_psm_args(words("dx 1e-4 size 10 10 substeps 10")), 2e-6);
  EXPECT_EQ(o.substeps, 10);
  EXPECT_NEAR(o.units.dt(), 2e-5, 1e-18);
  EXPECT_NEAR(o.units.tau(), 0.5 + 3.0 * 1e-6 * 2e-5 / 1e-8, 1e-12);  // 0.506
}

TEST(LbmPsmParams, RefusesWhatLbmcoreCannotRunStably) {
  // MRT without LES holds tau - 1/2 >= 0.004; TRT needs 0.01 (lbmcore StabilityLimits, docs/VALIDATION.md).
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.502", 0.002e-8 / 3e-6).find("stability limits"),
            std::string::npos);
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.504 collision trt", 0.004e-8 / 3e-6).find("stability"),
            std::string::npos);
  // 2 m/s at dx 0.1 mm, dt 1.33e-5 s is a lattice velocity of 0.27 > 0.13.
  EXPECT_NE(error_of("dx 1e-4 size 10 10 tau 0.504 umax 2", 0.004e-8 / 3e-6).find("lattice velocity"),
            std::string::npos);
  EXPECT_EQ(error_of("dx 1e-4 size 10 10 tau 0.504 umax 0.5", 0.004e-8 / 3e-6), "");
}

// Every keyword has its row in docs/fix_lbm_psm.md, and the row quotes the table's default.
TEST(LbmPsmParams, EveryKeywordIsDocumented) {
  std::ifstream in(std::string(RUNOUT_SOURCE_DIR) + "/docs/fix_lbm_psm.md");
  ASSERT_TRUE(in) << "docs/fix_lbm_psm.md";
  std::stringstream doc;
  doc << in.rdbuf();
  for (const auto& k : lbm_psm_keywords()) {
    const std::string row_start = std::string("| `") + k.name + "` |";
    const std::size_t at = doc.str().find(row_start);
    ASSERT_NE(at, std::string::npos) << k.name;
    const std::string row = doc.str().substr(at, doc.str().find('\n', at) - at);
    if (k.default_words) {
      EXPECT_NE(row.find(std::string("(default ") + k.default_words), std::string::npos)
          << row << " does not quote the default " << k.default_words;
    }
  }
}

}  // namespace
}  // namespace runout
