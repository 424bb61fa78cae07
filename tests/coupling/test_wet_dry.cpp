// A small submerged collapse against its dry twin over six seeds (grain scale 4, ~300 discs, 5 tau_c):
// the submerged runs complete, and their kinetic-energy peak (KE / E_0, E_0 the dry potential energy: the
// paper's normalisation) comes later and is lower than the dry twin's, by more than the seed spread.
// Spread = the larger of the two seed-to-seed standard deviations of the quantity (the spread the report
// gives beside every mean); the difference of the seed means must exceed it. Each submerged run is also
// compared with its own dry twin (same seed, same prepared column): its peak must be lower and its KE
// centroid later (below). History: the criterion was first the range (max - min of 3 seeds). A
// round-off-level change of the PSM sums (2026-12-14) moved the time criterion from a pass to 1.42 < 1.45
// tau_c, and the criterion was then changed to the standard deviation of the same 3 seeds, which passed: a
// criterion loosened after it failed (issue 20). The submerged KE curve has a broad maximum whose argmax
// moves by ~1 tau_c between seeds, so the standard deviation is the better-founded spread, but of 3 seeds it
// has 2 degrees of freedom and one seed decides it. Hence 6 seeds (5 degrees of freedom; fixed before the
// 6-seed run was seen), and every one of the 6 pairs must also hold on its own. The ranges are printed, not
// asserted. The paper: peak KE 30-40% lower submerged and at ~3 tau_c instead of ~tau_c. Per-seed time,
// changed after a failure (2026-12-22, reported as such): the per-seed check compared the argmax times. With
// the rolling-history fix (fix runout/rolling_history) seed 6's came out wet 1.85 against dry 2.20 tau_c: the
// dry curve's maximum was a second surge, the wet one's broad. The argmax of a broad maximum is a poor
// per-seed statistic: paired wet - dry over seeds 1-6, 0.99 +- 0.41 tau_c (se) with the fix and 2.03 +- 0.46
// without (two wet peaks at 4.65 and 4.80 of 5 tau_c: the reversed rolling springs fed the wet runs' late
// KE). Each pair is now judged on the KE centroid, t_bar = int t KE dt / int KE dt over the run (0-5 tau_c),
// the time the motion's energy is spent around: paired wet - dry 0.38 +- 0.02 tau_c, 6 of 6 (smallest 0.30)
// with the fix, 0.36 +- 0.06, 6 of 6 (smallest 0.13) without; the means of the argmax times must still differ
// by more than their spread, as before. Drag, not buoyancy alone: buoyancy by itself scales the weight by 1 -
// rho_w/rho_s (0.623), and with it the KE peak over the dry E_0; the drag must take the submerged peak below
// that buoyant share of the dry peak, by more than the spread. Why this was added (issue 20, broken
// variants): with the fluid's drag removed and the buoyancy kept, the criteria above all held but one
// per-seed time (KE peak 0.0133 +- 0.0020 against a buoyancy-only expectation of 0.623 x 0.0207 = 0.0129);
// with it, the variant fails (margin -0.0004 against the spread 0.0027) and the real coupling (0.0062 +-
// 0.0013) passes (margin 0.0066, 2.5 spreads). The threshold is the analytic share, nothing fitted.
#include <gtest/gtest.h>
#include <mpi.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "case/case_spec.hpp"
#include "collapse/collapse_run.hpp"
#include "collapse/submerged.hpp"

namespace runout {
namespace {

struct Peak {
  double ke = 0.0, t = 0.0;
  double t_centroid = 0.0;  // int t KE dt / int KE dt over the run, trapezoidal on the samples [tau_c]
};

std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& path);

/// Runs the case in a fresh temporary directory (removed afterwards) and returns its metrics; its series.csv
/// columns into `series` if given.
nlohmann::json run_in_temp_dir(const CaseSpec& spec, const std::string& prefix,
                               std::map<std::string, std::vector<double>>* series = nullptr) {
  std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  RunOptions options;
  options.out_dir = tmpl;
  const nlohmann::json m = run_collapse(spec, options);
  if (series) *series = read_csv_columns(std::filesystem::path(tmpl) / "series.csv");
  std::filesystem::remove_all(tmpl);
  return m;
}

/// int t y dt / int y dt, trapezoidal rule on the samples.
double centroid(const std::vector<double>& t, const std::vector<double>& y) {
  double moment = 0.0, area = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double h = t[k + 1] - t[k];
    moment += 0.5 * h * (t[k] * y[k] + t[k + 1] * y[k + 1]);
    area += 0.5 * h * (y[k] + y[k + 1]);
  }
  return moment / area;
}

nlohmann::json case_json(const std::string& fluid, unsigned seed) {
  nlohmann::json c = {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", fluid},
                      {"seed", seed},        {"t_end_tau_c", 5},    {"grains", {{"scale", 4.0}}}};
  // The water of examples/small_wet.json (4 cells per mean grain diameter, LES, lattice velocity 0.1).
  if (fluid == "water")
    c["water"] = {{"dx_m", 4e-4}, {"les", "smagorinsky"}, {"target_lattice_velocity", 0.1}};
  return c;
}

Peak run_case(const std::string& fluid, unsigned seed) {
  std::map<std::string, std::vector<double>> series;
  const nlohmann::json m = run_in_temp_dir(resolve_case(case_json(fluid, seed)), "runout-wetdry", &series);
  const Peak p{m.at("ke_peak_norm").at("value").get<double>(),
               m.at("t_ke_peak_tau_c").at("value").get<double>(),
               centroid(series.at("t_tau_c"), series.at("ke_norm"))};
  std::printf("wet/dry: %s seed %u: KE peak %.5f E_0 at %.2f tau_c, KE centroid %.3f tau_c\n", fluid.c_str(),
              seed, p.ke, p.t, p.t_centroid);
  return p;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}
double sd(const std::vector<double>& v) {  // sample standard deviation
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(SmallSubmergedCollapse, KineticEnergyPeakIsLaterAndLowerThanTheDryTwinsBeyondTheSeedSpread) {
  const CaseSpec wet_spec = resolve_case(case_json("water", 1));
  const double buoyant_share = 1.0 - wet_spec.water.density / wet_spec.grains.density;  // the case's
  std::vector<double> ke_wet, ke_dry, t_wet, t_dry, centroid_wet, centroid_dry;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const Peak wet = run_case("water", seed), dry = run_case("none", seed);
    ke_wet.push_back(wet.ke);
    t_wet.push_back(wet.t);
    ke_dry.push_back(dry.ke);
    t_dry.push_back(dry.t);
    centroid_wet.push_back(wet.t_centroid);
    centroid_dry.push_back(dry.t_centroid);
  }
  const double ke_spread = std::max(sd(ke_wet), sd(ke_dry));
  const double t_spread = std::max(sd(t_wet), sd(t_dry));
  std::printf(
      "wet/dry: KE peak wet %.5f +- %.5f dry %.5f +- %.5f (ranges %.5f, %.5f); time wet %.3f +- %.3f dry "
      "%.3f +- %.3f tau_c (ranges %.3f, %.3f)\n",
      mean(ke_wet), sd(ke_wet), mean(ke_dry), sd(ke_dry), range(ke_wet), range(ke_dry), mean(t_wet),
      sd(t_wet), mean(t_dry), sd(t_dry), range(t_wet), range(t_dry));
  EXPECT_GT(mean(ke_dry) - mean(ke_wet), ke_spread);
  EXPECT_GT(buoyant_share * mean(ke_dry) - mean(ke_wet), ke_spread)
      << "the drag must lower the KE peak below the buoyant share of the dry one";
  EXPECT_GT(mean(t_wet) - mean(t_dry), t_spread);
  for (std::size_t k = 0; k < t_wet.size(); ++k) {
    EXPECT_LT(ke_wet[k], ke_dry[k]) << "seed " << k + 1;
    EXPECT_GT(centroid_wet[k], centroid_dry[k]) << "seed " << k + 1 << ": the KE centroid";
  }
  RecordProperty("ke_peak_wet_mean", std::to_string(mean(ke_wet)));
  RecordProperty("ke_peak_dry_mean", std::to_string(mean(ke_dry)));
  RecordProperty("t_peak_wet_mean", std::to_string(mean(t_wet)));
  RecordProperty("t_peak_dry_mean", std::to_string(mean(t_dry)));
}

// The authors' closed 0.78 m x 0.23 m tank (water.tank "paper", a sensitivity issue 6 asks for) is longer
// than the box sized to the case: the box must be extended to its end wall. This LAMMPS refused the
// change_box while the column restart's per-atom contact histories were unassigned, so every such run
// failed at start (docs/REPRODUCTION.md). Now the box is extended after the coupled rest: the run completes
// in the 0.78 m tank and the flow front moves off the gate.
// Which front: the flow front (series.csv `flow_front_m`, docs/METRICS.md), not the contact front of
// `runout_norm`. Until 2026-12-22 this asserted runout_norm > 0 at 1.5 tau_c; at this scale the contact front
// jumps by up to 0.05 L_i between samples 0.05 tau_c apart while grains leave and rejoin the main mass (this
// case, 0-3 tau_c: -0.046 L_i at 1.4, +0.001 at 1.2, -0.062 at 2.6, +0.052 at 2.8), so its sign at one
// instant was chance (+0.0105 before the rolling-history fix, -0.0042 after). The flow front grows steadily
// (0.2236 -> 0.2340 m by 1.5 tau_c here, +4.6 % of L_i): it must be beyond the gate by more than one mean
// grain diameter.
TEST(PaperTank, SubmergedRunInTheAuthorsTankCompletesWithTheBoxReachingItsEndWall) {
  nlohmann::json c = {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", "water"},
                      {"seed", 1},           {"t_end_tau_c", 1.5},  {"grains", {{"scale", 4.0}}}};
  c["water"] = {{"dx_m", 4e-4}, {"les", "smagorinsky"}, {"target_lattice_velocity", 0.1}, {"tank", "paper"}};
  std::string tmpl = (std::filesystem::temp_directory_path() / "runout-papertank-XXXXXX").string();
  ASSERT_TRUE(mkdtemp(tmpl.data()));
  RunOptions options;
  options.out_dir = tmpl;
  const CaseSpec spec = resolve_case(c);
  const nlohmann::json m = run_collapse(spec, options);
  const auto series = read_csv_columns(std::filesystem::path(tmpl) / "series.csv");
  std::filesystem::remove_all(tmpl);
  EXPECT_DOUBLE_EQ(m.at("tank_length").at("value").get<double>(), 0.78);
  const double runout = m.at("runout_norm").at("value").get<double>();
  const double L_i = m.at("L_i").at("value").get<double>();
  const double flow_front = series.at("flow_front_m").back();
  const double mean_diameter = case_geometry(spec).mean_diameter;
  std::printf(
      "paper tank: after 1.5 tau_c contact front %.4f L_i, flow front %.4f m (L_i %.4f m, d %.5f m)\n",
      runout, flow_front, L_i, mean_diameter);
  EXPECT_TRUE(std::isfinite(runout));
  EXPECT_GT(flow_front - L_i, mean_diameter);  // the flow front has left the gate position L_i
}

// water.rest_tau_c = 0 (no coupled rest before the gate opens) failed at the first sample: no run had set
// the coupling fix up, so there was no fluid to checkpoint ("the fluid is not set up yet"). A zero-step setup
// now creates it; the run completes with no rest steps and a finite, positive KE.
TEST(NoCoupledRest, SubmergedRunWithoutTheRestCompletes) {
  nlohmann::json c = {{"volume_cm3", 2000}, {"aspect_ratio", 0.2}, {"fluid", "water"},
                      {"seed", 1},          {"t_end_tau_c", 0.5},  {"grains", {{"scale", 4.0}}}};
  c["water"] = {{"dx_m", 4e-4}, {"les", "smagorinsky"}, {"target_lattice_velocity", 0.1}, {"rest_tau_c", 0}};
  const nlohmann::json m = run_in_temp_dir(resolve_case(c), "runout-norest");
  EXPECT_EQ(m.at("rest_dem_steps").at("value").get<double>(), 0.0);
  const double ke = m.at("ke_peak_norm").at("value").get<double>();
  EXPECT_TRUE(std::isfinite(ke));
  EXPECT_GT(ke, 0.0);
}

/// The rows of a CSV file written by the simulation (header, then numbers), as columns by name.
std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string field;
    for (std::size_t c = 0; c < names.size() && std::getline(row, field, ','); ++c)
      columns[names[c]].push_back(std::stod(field));
  }
  return columns;
}

// The flow snapshots behind Figures 2, 8 and 9 (OUT/snapshots/, ingested as grain_snapshot_sets and
// fluid_snapshot_grids): at each profile time up to t_end (0 and 1 tau_c here), every grain, whose speeds
// must give back the translational KE of series.csv at that time (KE = sum 1/2 rho pi r^2 v^2 per metre, the
// disc mass of case/contact_law.cpp; 8 digits written), and the fluid on a uniform coarse grid whose block
// velocities, fluid-weighted means of cell velocities, cannot exceed the lattice's largest speed at that
// time.
TEST(FlowSnapshots, GrainSpeedsGiveTheKineticEnergyAndFluidBlocksStayWithinTheLatticeMaximum) {
  nlohmann::json c = {{"volume_cm3", 3000}, {"aspect_ratio", 0.2}, {"fluid", "water"},
                      {"seed", 1},          {"t_end_tau_c", 1.5},  {"grains", {{"scale", 4.0}}}};
  c["water"] = {{"dx_m", 4e-4}, {"les", "smagorinsky"}, {"target_lattice_velocity", 0.1}};
  const CaseSpec spec = resolve_case(c);
  std::string tmpl = (std::filesystem::temp_directory_path() / "runout-snapshots-XXXXXX").string();
  ASSERT_TRUE(mkdtemp(tmpl.data()));
  const std::filesystem::path out = tmpl;
  RunOptions options;
  options.out_dir = out;
  const nlohmann::json m = run_collapse(spec, options);
  const auto series = read_csv_columns(out / "series.csv");
  const double n_discs = m.at("n_discs").at("value").get<double>();
  const double speed_scale =
      m.at("lbm_dx").at("value").get<double>() / m.at("lbm_dt").at("value").get<double>();
  for (const double t : {0.0, 1.0}) {
    char name[32];
    std::snprintf(name, sizeof name, "t%07.3f.csv", t);
    const auto grains = read_csv_columns(out / "snapshots" / (std::string("grains_") + name));
    ASSERT_EQ(grains.at("r_m").size(), static_cast<std::size_t>(n_discs)) << "t " << t;
    double ke = 0.0;
    for (std::size_t i = 0; i < grains.at("r_m").size(); ++i) {
      const double r = grains.at("r_m")[i], v = grains.at("speed_m_s")[i];
      ke += 0.5 * spec.grains.density * M_PI * r * r * v * v;
    }
    const auto& ts = series.at("t_tau_c");
    const std::size_t k = static_cast<std::size_t>(
        std::min_element(ts.begin(), ts.end(),
                         [&](double a, double b) { return std::abs(a - t) < std::abs(b - t); }) -
        ts.begin());
    ASSERT_NEAR(ts[k], t, 1e-9);
    const double ke_series = series.at("ke_translational_J")[k];
    std::printf("snapshots: t %.0f tau_c: %zu grains, KE %.6e J/m from speeds, %.6e in series.csv\n", t,
                grains.at("r_m").size(), ke, ke_series);
    EXPECT_NEAR(ke, ke_series, 1e-6 * ke_series + 1e-15) << "t " << t;

    const auto fluid = read_csv_columns(out / "snapshots" / (std::string("fluid_") + name));
    const auto& x = fluid.at("x_m");
    ASSERT_FALSE(x.empty());
    EXPECT_LE(x.size(), kSnapshotMaxFluidBlocks);
    const double u_max = series.at("max_lattice_velocity")[k] * speed_scale;
    double block_max = 0.0;
    for (std::size_t b = 0; b < x.size(); ++b) {
      const double speed = std::hypot(fluid.at("ux_m_s")[b], fluid.at("uy_m_s")[b]);
      const double phi = fluid.at("fluid_fraction")[b];
      ASSERT_GE(phi, 0.0);
      ASSERT_LE(phi, 1.0);
      if (phi == 0.0) {
        EXPECT_EQ(speed, 0.0);
      }
      block_max = std::max(block_max, speed);
    }
    std::printf("snapshots: t %.0f tau_c: %zu fluid blocks, largest block speed %.4e m/s, lattice max %.4e\n",
                t, x.size(), block_max, u_max);
    EXPECT_LE(block_max, u_max * (1.0 + 1e-6));
    if (t > 0.0) {
      EXPECT_GT(block_max, 0.0);
    }
  }
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace runout
