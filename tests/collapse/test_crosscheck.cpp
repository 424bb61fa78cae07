// The cross-check of two grain states and the Froude construction (issue 16, points 3 and 7): readers of
// both formats, the two contact definitions of the front, KE / E_0, speed quantiles and the KS distance,
// the front window's hydrodynamic force, the Froude number by construction, on hand-built states with
// answers worked out here; the new case fields (velocity perturbation, grain states, Froude construction)
// read, bounded, recorded, and left out of the run id at their default.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "case/crosscheck.hpp"
#include "case/velocity_perturbation.hpp"
#include "common/errors.hpp"
#include "tests/support/temp_dir.hpp"

namespace runout {
namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr double mm = 1e-3;

/// Seven discs of r = 1 mm (centres in mm): a main mass A B C D (a triangle A B C and D leaning on B and C)
/// and a chain E F G on the base beyond it. Grain contacts: A 2, B 3, C 3, D 2, E 1, F 2, G 1; walls: A base
/// and left wall, B, E, F, G base. Walls counted, A, B, C (3 grain contacts) and F (2 + base) have >= 3: the
/// front is F's edge, 10.98 mm. Main-mass grain contacts only: B and C: B's edge, 3.98 mm. Furthest: G's
/// edge.
crosscheck::State seven_discs() {
  crosscheck::State s;
  const double c[][2] = {{0.99, 0.99}, {2.98, 0.99}, {1.985, 2.7}, {3.97, 2.7},
                         {8.0, 0.99},  {9.98, 0.99}, {11.96, 0.99}};
  for (const auto& p : c) {
    s.x.push_back(p[0] * mm);
    s.y.push_back(p[1] * mm);
    s.r.push_back(1.0 * mm);
    s.vx.push_back(0.0);
    s.vy.push_back(0.0);
    s.omega.push_back(0.0);
    s.fx.push_back(0.0);
    s.fy.push_back(0.0);
  }
  s.vx[6] = 1.0;                                                 // G moves at 1 m/s
  s.omega[0] = 10.0;                                             // A spins
  s.fx[0] = 1.0, s.fx[1] = 2.0, s.fx[2] = 3.0, s.fx[3] = 100.0;  // D lies beyond the main front
  s.fy[1] = -0.5;
  return s;
}

/// Three discs in a row on the base: L_i = 6 mm, H_i = 2 mm, E_0 = 3 m g (1 mm), mean diameter 2 mm.
crosscheck::State initial_row() {
  crosscheck::State s;
  for (double x : {1.0, 3.0, 5.0}) {
    s.x.push_back(x * mm);
    s.y.push_back(1.0 * mm);
    s.r.push_back(1.0 * mm);
    for (auto* v : {&s.vx, &s.vy, &s.omega, &s.fx, &s.fy}) v->push_back(0.0);
  }
  return s;
}

std::string our_csv(const crosscheck::State& s) {
  std::string text = "t_tau_c,grain,x_m,y_m,r_m,vx_m_s,vy_m_s,omega_rad_s,fx_hydro_N_m,fy_hydro_N_m\n";
  char line[512];
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::snprintf(line, sizeof line, "3,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", i + 1, s.x[i],
                  s.y[i], s.r[i], s.vx[i], s.vy[i], s.omega[i], s.fx[i], s.fy[i]);
    text += line;
  }
  return text;
}

/// The authors' 28 columns: i r x1 x2 x3 v1 v2 v3 a1 a2 a3 fhf1 fhf2 fhf3, 13 bookkeeping columns, z.
std::string authors_dat(const crosscheck::State& s) {
  std::string text;
  char line[1024];
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::snprintf(line, sizeof line,
                  "%zu\t%.17g\t%.17g\t%.17g\t0\t%.17g\t%.17g\t%.17g\t0\t-9.81\t0\t%.17g\t%.17g\t0"
                  "\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t2\n",
                  i, s.r[i], s.x[i], s.y[i], s.vx[i], s.vy[i], s.omega[i], s.fx[i], s.fy[i]);
    text += line;
  }
  return text;
}

TEST(Crosscheck, FrontsFurthestEnergyAndFrontForceOnHandBuiltState) {
  const crosscheck::State s = seven_discs();
  const crosscheck::Options o;
  const crosscheck::Initial ini = crosscheck::initial_of(initial_row(), o.density, o.g);
  const double m = o.density * kPi * mm * mm;
  EXPECT_NEAR(ini.L_i, 6.0 * mm, 1e-15);
  EXPECT_NEAR(ini.H_i, 2.0 * mm, 1e-15);
  EXPECT_NEAR(ini.E_0, 3.0 * m * o.g * mm, 1e-15);
  EXPECT_NEAR(ini.mean_diameter, 2.0 * mm, 1e-15);

  const crosscheck::Contacts c = crosscheck::count_contacts(s, 1e-3);
  EXPECT_EQ(c.grains, (std::vector<int>{2, 3, 3, 2, 1, 2, 1}));
  EXPECT_EQ(c.main_grains, (std::vector<int>{2, 3, 3, 2, 0, 0, 0}));
  EXPECT_EQ(c.walls, (std::vector<int>{2, 1, 0, 0, 1, 1, 1}));

  const crosscheck::Summary sum = crosscheck::summarise(s, ini, o);
  EXPECT_NEAR(sum.front_walls, (10.98 - 6.0) / 6.0, 1e-12);
  EXPECT_NEAR(sum.front_main, (3.98 - 6.0) / 6.0, 1e-12);
  EXPECT_NEAR(sum.furthest, (12.96 - 6.0) / 6.0, 1e-12);
  const double ke = 0.5 * m * 1.0 + 0.5 * (0.5 * m * mm * mm) * 100.0;
  EXPECT_NEAR(sum.ke_norm, ke / ini.E_0, 1e-12 * ke / ini.E_0);
  // The window of 15 d = 30 mm behind the main front (3.98 mm) holds A, B, C (edges 1.99, 3.98, 2.985 mm).
  EXPECT_EQ(sum.front_grains, 3u);
  EXPECT_NEAR(sum.front_fx, 2.0, 1e-12);
  EXPECT_NEAR(sum.front_fy, -0.5 / 3.0, 1e-12);
  EXPECT_NEAR(sum.speed_q50, 0.0, 1e-15);
  EXPECT_NEAR(sum.speed_q99, 0.94, 1e-12);  // 6 zeros and a 1: position 0.99 x 6 = 5.94
}

TEST(Crosscheck, BothFileFormatsReadTheSameState) {
  testing::TempDir dir("crosscheck");
  const crosscheck::State s = seven_discs();
  const crosscheck::State ours = crosscheck::read_state(dir.write("ours.csv", our_csv(s)).string());
  const crosscheck::State theirs = crosscheck::read_state(dir.write("theirs.dat", authors_dat(s)).string());
  for (const auto* t : {&ours, &theirs}) {
    ASSERT_EQ(t->size(), s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_DOUBLE_EQ(t->x[i], s.x[i]);
      EXPECT_DOUBLE_EQ(t->y[i], s.y[i]);
      EXPECT_DOUBLE_EQ(t->r[i], s.r[i]);
      EXPECT_DOUBLE_EQ(t->vx[i], s.vx[i]);
      EXPECT_DOUBLE_EQ(t->omega[i], s.omega[i]);
      EXPECT_DOUBLE_EQ(t->fx[i], s.fx[i]);
      EXPECT_DOUBLE_EQ(t->fy[i], s.fy[i]);
    }
  }
}

TEST(Crosscheck, BadStateFilesNameTheLine) {
  testing::TempDir dir("crosscheck");
  const auto field_of = [&](const std::string& name, const std::string& text) {
    try {
      crosscheck::read_state(dir.write(name, text).string());
    } catch (const InputError& e) {
      return std::string(e.field()) + " | " + e.value();
    }
    return std::string("no error");
  };
  EXPECT_NE(field_of("a.csv", "x_m,y_m,r_m,vx_m_s\n1,1,1,0\n").find("a.csv:1"), std::string::npos);
  EXPECT_NE(field_of("b.csv", "x_m,y_m,r_m,vx_m_s,vy_m_s\n1,1,1,0,0\n1,1,abc,0,0\n").find("b.csv:3 | abc"),
            std::string::npos);
  EXPECT_NE(field_of("c.csv", "x_m,y_m,r_m,vx_m_s,vy_m_s\n1,1,-1,0,0\n").find("c.csv:2"), std::string::npos);
  EXPECT_NE(field_of("d.dat", "0 1 2 3\n").find("d.dat:1 | 4 columns"), std::string::npos);
  EXPECT_NE(field_of("e.csv", "").find("state file"), std::string::npos);
}

TEST(Crosscheck, QuantilesAndKolmogorovSmirnovDistance) {
  EXPECT_DOUBLE_EQ(crosscheck::quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(crosscheck::quantile({4, 1, 3, 2}, 0.1), 1.3);
  EXPECT_DOUBLE_EQ(crosscheck::quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(crosscheck::ks_distance({1, 2, 3}, {4, 5, 6}), 1.0);
  EXPECT_DOUBLE_EQ(crosscheck::ks_distance({1, 2, 3, 4}, {3, 4, 5, 6}), 0.5);
  EXPECT_DOUBLE_EQ(crosscheck::ks_distance({1, 2, 2, 3}, {3, 2, 1, 2}), 0.0);
}

/// Ten touching discs of r = 1 mm on the base, centres at 1, 3, ..., 19 mm; the flow front at 20 mm, a window
/// of 9 mm: the grains k = 5..9 (right edges 12..20 mm). Profile samples every 0.5 mm from 11.25 mm lie 0.25
/// and 0.75 mm from a centre, alternately: h = 1 mm + sqrt(1 - 0.0625) or + sqrt(1 - 0.5625) mm.
struct Row {
  std::vector<measure::Disc> discs;
  std::vector<double> vx;
  std::vector<bool> in_flow;
};
Row ten_discs() {
  Row row;
  for (int k = 0; k < 10; ++k) {
    row.discs.push_back({(2.0 * k + 1.0) * mm, 1.0 * mm, 1.0 * mm});
    row.vx.push_back(k == 7 ? 2.0 : 0.1 * k);
  }
  row.in_flow.assign(10, true);
  return row;
}

TEST(FroudeConstruction, EachChoiceOfUAndHAndDensityOnARowOfDiscs) {
  const Row row = ten_discs();
  const double rho_s = 2650.0, rho_w = 1000.0, g = 9.81, window = 9.0 * mm, dxp = 0.5 * mm;
  const double h_near = (1.0 + std::sqrt(1.0 - 0.0625)) * mm, h_far = (1.0 + std::sqrt(1.0 - 0.5625)) * mm;
  const double h_mean = 0.5 * (h_near + h_far);
  const double phi = 5.0 * kPi * mm * mm / (window * h_mean);
  const double rho_d = phi * rho_s + (1.0 - phi) * rho_w;
  const auto fr = [&](measure::FroudeVelocity u, measure::FroudeHeight h, bool reduced) {
    return measure::front_froude(row.discs, row.vx, row.in_flow, 20.0 * mm, window, dxp, {9.0, u, h, reduced},
                                 rho_s, rho_w, g);
  };
  using U = measure::FroudeVelocity;
  using H = measure::FroudeHeight;
  const measure::FroudeSample base = fr(U::mean, H::mean, false);
  EXPECT_EQ(base.grains, 5u);
  EXPECT_NEAR(base.velocity, (0.5 + 0.6 + 2.0 + 0.8 + 0.9) / 5.0, 1e-12);
  EXPECT_NEAR(base.thickness, h_mean, 1e-12);
  EXPECT_NEAR(base.mixture_density, rho_d, 1e-9);
  EXPECT_NEAR(base.froude, base.velocity / std::sqrt(rho_d / rho_w * g * h_mean), 1e-12);
  EXPECT_NEAR(fr(U::front_grain, H::mean, false).velocity, 0.9, 1e-15);
  EXPECT_NEAR(fr(U::max, H::mean, false).velocity, 2.0, 1e-15);
  EXPECT_NEAR(fr(U::mass_weighted, H::mean, false).velocity, base.velocity, 1e-12);  // equal radii
  EXPECT_NEAR(fr(U::mean, H::max, false).thickness, h_near, 1e-12);
  EXPECT_NEAR(fr(U::mean, H::rear, false).thickness, h_near, 1e-12);      // 11.25 mm: 0.25 mm from 11 mm
  EXPECT_NEAR(fr(U::mean, H::rear, false).mixture_density, rho_d, 1e-9);  // phi from the mean H always
  const measure::FroudeSample reduced = fr(U::mean, H::mean, true);
  EXPECT_NEAR(reduced.froude, base.velocity / std::sqrt((rho_d / rho_w - 1.0) * g * h_mean), 1e-12);
}

TEST(FroudeConstruction, MassWeightingAndAnEmptyWindow) {
  const std::vector<measure::Disc> discs = {{1.0 * mm, 1.0 * mm, 1.0 * mm}, {4.0 * mm, 2.0 * mm, 2.0 * mm}};
  const std::vector<double> vx = {1.0, 0.0};
  const std::vector<bool> all(2, true);
  const measure::FroudeConstruction c{10.0, measure::FroudeVelocity::mass_weighted,
                                      measure::FroudeHeight::mean, false};
  EXPECT_NEAR(
      measure::front_froude(discs, vx, all, 6.0 * mm, 10.0 * mm, 0.5 * mm, c, 2650, 1000, 9.81).velocity,
      1.0 / 5.0, 1e-15);
  const measure::FroudeSample none = measure::front_froude(discs, vx, std::vector<bool>(2, false), 6.0 * mm,
                                                           10.0 * mm, 0.5 * mm, c, 2650, 1000, 9.81);
  EXPECT_EQ(none.grains, 0u);
  EXPECT_EQ(none.froude, 0.0);
}

/// The construction every run before point 7 used, as collapse/submerged.cpp computed it (c2dbce6), written
/// out here: the default construction must reproduce it bit for bit, so that default results do not move.
measure::FroudeSample historic_froude(const std::vector<measure::Disc>& d, const std::vector<double>& vx,
                                      const std::vector<bool>& in_flow, double front, double window,
                                      double dxp, double rho_s, double rho_w, double g) {
  measure::FroudeSample w;
  const double x0 = front - window;
  double vx_sum = 0.0, grain_area = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!in_flow[i] || d[i].x + d[i].r < x0) continue;
    vx_sum += vx[i];
    grain_area += kPi * d[i].r * d[i].r;
    ++n;
  }
  if (n > 0) {
    w.velocity = vx_sum / n;
    const auto cells = static_cast<std::size_t>(std::ceil(window / dxp));
    const auto h = measure::surface_profile(d, in_flow, x0, dxp, cells);
    double hsum = 0.0;
    for (double v : h) hsum += v;
    w.thickness = hsum / static_cast<double>(h.size());
    const double phi = w.thickness > 0.0 ? std::min(1.0, grain_area / (window * w.thickness)) : 0.0;
    w.mixture_density = phi * rho_s + (1.0 - phi) * rho_w;
    if (w.thickness > 0.0) w.froude = w.velocity / std::sqrt(w.mixture_density / rho_w * g * w.thickness);
  }
  return w;
}

TEST(FroudeConstruction, TheDefaultIsTheHistoricConstructionBitForBit) {
  // A loose random heap of 400 discs (a linear congruential generator: the same numbers everywhere).
  std::uint64_t state = 12345;
  const auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  std::vector<measure::Disc> discs;
  std::vector<double> vx;
  for (int i = 0; i < 400; ++i) {
    const double x = 0.3 * next(), r = (0.5 + 0.4 * next()) * mm;
    discs.push_back({x, r + 0.05 * (1.0 - x / 0.3) * next(), r});
    vx.push_back(0.5 * next() - 0.1);
  }
  const std::vector<bool> in_flow(discs.size(), true);
  const double d_mean = 1.4 * mm;
  for (double front : {0.2, 0.25, 0.3}) {
    const measure::FroudeSample a =
        measure::front_froude(discs, vx, in_flow, front, 15.0 * d_mean, 0.25 * d_mean,
                              measure::FroudeConstruction{}, 2650.0, 1000.0, 9.81);
    const measure::FroudeSample b =
        historic_froude(discs, vx, in_flow, front, 15.0 * d_mean, 0.25 * d_mean, 2650.0, 1000.0, 9.81);
    EXPECT_GT(a.grains, 0u);
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.thickness, b.thickness);
    EXPECT_EQ(a.mixture_density, b.mixture_density);
    EXPECT_EQ(a.froude, b.froude);
  }
}

TEST(FroudeConstruction, TheGridCoversTheStatedConstructions) {
  const auto grid = crosscheck::froude_grid();
  EXPECT_EQ(grid.size(), 6u * 4u * 3u * 2u);
}

json small_wet() {
  return {{"volume_cm3", 10000},
          {"aspect_ratio", 0.2},
          {"fluid", "water"},
          {"seed", 1},
          {"t_end_tau_c", 3},
          {"grains", {{"scale", 4}}},
          {"water", {{"target_lattice_velocity", 0.1}}}};
}

TEST(CrosscheckFields, AtTheirDefaultTheyAreLeftOutOfTheResolvedCaseAndTheRunId) {
  const json plain = resolve_case_json(small_wet());
  json explicit_defaults = small_wet();
  explicit_defaults["dem"] = {{"velocity_perturbation_m_s", 0.0}};
  explicit_defaults["output"] = {{"grain_states_tau_c", json::array()}};
  explicit_defaults["measure"] = {{"froude_window_diameters", 15.0},
                                  {"froude_velocity", "mean"},
                                  {"froude_height", "mean"},
                                  {"froude_density", "mixture"}};
  const json resolved = resolve_case_json(explicit_defaults);
  EXPECT_EQ(resolved, plain);
  EXPECT_EQ(run_id(resolved), run_id(plain));
  EXPECT_FALSE(plain["dem"].contains("velocity_perturbation_m_s"));
  EXPECT_FALSE(plain["measure"].contains("froude_velocity"));
  const CaseSpec spec = case_from_resolved(plain);
  EXPECT_EQ(spec.dem.velocity_perturbation_m_s, 0.0);
  EXPECT_TRUE(spec.output.grain_states_tau_c.empty());
  EXPECT_EQ(spec.measure.froude.window_diameters, 15.0);
  EXPECT_EQ(spec.measure.froude.velocity, measure::FroudeVelocity::mean);
  EXPECT_EQ(spec.measure.froude.height, measure::FroudeHeight::mean);
  EXPECT_FALSE(spec.measure.froude.reduced_density);
}

TEST(CrosscheckFields, SetTheyAreReadRecordedAndPartOfTheRunId) {
  json in = small_wet();
  in["dem"] = {{"velocity_perturbation_m_s", 1e-9}};
  in["output"] = {{"grain_states_tau_c", {0.0, 3.0}}};
  in["measure"] = {{"froude_window_diameters", 30.0},
                   {"froude_velocity", "front_grain"},
                   {"froude_height", "rear"},
                   {"froude_density", "reduced"}};
  const json resolved = resolve_case_json(in);
  EXPECT_EQ(resolved["dem"]["velocity_perturbation_m_s"], 1e-9);
  EXPECT_EQ(resolved["measure"]["froude_height"], "rear");
  EXPECT_EQ(resolve_case_json(resolved), resolved);  // a fixed point
  EXPECT_NE(run_id(resolved), run_id(resolve_case_json(small_wet())));
  const CaseSpec spec = case_from_resolved(resolved);
  EXPECT_EQ(spec.dem.velocity_perturbation_m_s, 1e-9);
  EXPECT_EQ(spec.output.grain_states_tau_c, (std::vector<double>{0.0, 3.0}));
  EXPECT_EQ(spec.measure.froude.window_diameters, 30.0);
  EXPECT_EQ(spec.measure.froude.velocity, measure::FroudeVelocity::front_grain);
  EXPECT_EQ(spec.measure.froude.height, measure::FroudeHeight::rear);
  EXPECT_TRUE(spec.measure.froude.reduced_density);
}

TEST(CrosscheckFields, BadValuesNameTheFieldAndTheValue) {
  const auto error_of = [](const char* group, const char* key, const json& value) {
    json in = small_wet();
    in[group] = {{key, value}};
    try {
      resolve_case_json(in);
    } catch (const InputError& e) {
      return std::string(e.field()) + " = " + e.value();
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("dem", "velocity_perturbation_m_s", -1e-9), "dem.velocity_perturbation_m_s = -1e-09");
  EXPECT_EQ(error_of("dem", "velocity_perturbation_m_s", 1.0), "dem.velocity_perturbation_m_s = 1.0");
  EXPECT_EQ(error_of("measure", "froude_window_diameters", 0.0), "measure.froude_window_diameters = 0.0");
  EXPECT_EQ(error_of("measure", "froude_velocity", "median"), "measure.froude_velocity = \"median\"");
  EXPECT_EQ(error_of("measure", "froude_height", 3), "measure.froude_height = 3");
  EXPECT_EQ(error_of("measure", "froude_density", "dry"), "measure.froude_density = \"dry\"");
  EXPECT_NE(error_of("output", "grain_states_tau_c", json::array({-1.0})).find("output.grain_states_tau_c"),
            std::string::npos);
}

TEST(VelocityPerturbation, SeededBoundedPerTagAndCentred) {
  const double a = 1e-9;
  EXPECT_EQ(velocity_kick(1, 42, 0, a), velocity_kick(1, 42, 0, a));  // deterministic
  EXPECT_NE(velocity_kick(1, 42, 0, a), velocity_kick(2, 42, 0, a));  // the seed matters
  EXPECT_NE(velocity_kick(1, 42, 0, a), velocity_kick(1, 43, 0, a));  // each grain its own
  EXPECT_NE(velocity_kick(1, 42, 0, a), velocity_kick(1, 42, 1, a));  // each component its own
  EXPECT_EQ(velocity_kick(1, 42, 0, 0.0), 0.0);
  double sum = 0.0, sum2 = 0.0;
  const int n = 20000;
  for (int tag = 1; tag <= n; ++tag) {
    const double k = velocity_kick(7, tag, 0, a);
    ASSERT_LE(std::abs(k), a);
    sum += k;
    sum2 += k * k;
  }
  // Uniform on [-a, a]: mean 0 (standard error a / sqrt(3 n)), variance a^2 / 3.
  EXPECT_LT(std::abs(sum / n), 4.0 * a / std::sqrt(3.0 * n));
  EXPECT_NEAR(sum2 / n, a * a / 3.0, 0.03 * a * a / 3.0);
}

}  // namespace
}  // namespace runout
