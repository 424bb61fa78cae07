// report/gap.py (issue 16, point 5) on synthetic decomposition studies whose every number is computed here by
// hand from the stored values: seed means and standard errors, the KE peak ratio against the dry twin of the
// same contact law (paired, and the ratio of means with the delta-method se), fronts interpolated from the
// series, settled-only final run-outs, paired and Welch step changes with their marks, the missing point, and
// bad input (exit 2, nothing written).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "db/sqlite.hpp"
#include "report/output.hpp"
#include "tests/report/synthetic_study.hpp"
#include "tests/support/read_file.hpp"
#include "tests/support/run_cli.hpp"

namespace {

using runout::testing::read_file;

namespace fs = std::filesystem;
using nlohmann::json;
using runout::report::testing::SyntheticDatabase;
using runout::report::testing::SyntheticRun;

constexpr double kRelTol = 1e-12;  // the script's arithmetic against ours: rounding only

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}
/// Standard error of the mean: sample sd / sqrt(n).
double se(const std::vector<double>& v) {
  const double m = mean(v);
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1)) / std::sqrt(static_cast<double>(v.size()));
}
std::vector<double> ratio(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r;
  for (std::size_t k = 0; k < a.size(); ++k) r.push_back(a[k] / b[k]);
  return r;
}
std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r;
  for (std::size_t k = 0; k < a.size(); ++k) r.push_back(a[k] - b[k]);
  return r;
}

void expect_rel(const json& value, double expected, const std::string& what) {
  ASSERT_TRUE(value.is_number()) << what << ": " << value.dump();
  EXPECT_NEAR(value.get<double>(), expected, kRelTol * std::fabs(expected)) << what;
}

/// The values of one run. Its series runout_norm is a t^2 at t = 0, 0.5, 1.5, 2.5, 3.5 (up to `series_end`),
/// so linear interpolation gives 1.25 a at t = 1 and 9.25 a at t = 3 (the curve itself: a and 9 a).
struct RunValues {
  std::string id;
  int seed;
  std::string fluid;  // none | water
  std::string point;  // labels other than fluid and seed, e.g. "\"water.buoyancy\":false"
  std::string model;  // "" physical | paper_code
  std::map<std::string, double> metrics = {};
  double a = 0.0;
  std::string stop = "settled";
  double series_end = 3.5;
  std::string status = "done";
};

SyntheticRun make(const RunValues& v) {
  SyntheticRun r;
  r.id = v.id;
  r.volume_cm3 = 2500;
  r.fluid = v.fluid;
  r.seed = v.seed;
  r.model = v.model;
  r.status = v.status;
  r.labels_json = "{\"fluid\":\"" + v.fluid +
                  "\",\"model\":" + (v.model.empty() ? "null" : "\"" + v.model + "\"") +
                  ",\"seed\":" + std::to_string(v.seed) + (v.point.empty() ? "" : "," + v.point) + "}";
  if (v.status != "done") return r;
  r.metrics = v.metrics;
  r.text_metrics["stop_reason"] = v.stop;
  std::vector<double> t, y;
  for (double ti : {0.0, 0.5, 1.5, 2.5, 3.5})
    if (ti <= v.series_end) {
      t.push_back(ti);
      y.push_back(v.a * ti * ti);
    }
  r.series["runout_norm"] = {t, y};
  return r;
}

// Dry twins and the submerged points, per seed 1, 2, 3.
const std::vector<double> kDryTsujiKe = {0.020, 0.022, 0.024}, kDryTsujiRunout = {0.40, 0.42, 0.47},
                          kDryTsujiA = {0.020, 0.024, 0.025};
const std::vector<double> kDryPaperKe = {0.019, 0.021, 0.023}, kDryPaperA = {0.030, 0.028, 0.033};
const std::vector<double> kDefaultKe = {0.0066, 0.0070, 0.0081}, kDefaultT = {3.0, 3.5, 3.25},
                          kDefaultRunout = {0.45, 0.46, 0.50}, kDefaultA = {0.010, 0.012, 0.011},
                          kDefaultFroude = {0.50, 0.52, 0.49};
const std::vector<double> kBuoyancyKe = {0.0100, 0.0105, 0.0118}, kBuoyancyT = {2.0, 2.25, 2.75},
                          kBuoyancyRunout = {0.40, 0.43, 0.44}, kBuoyancyA = {0.015, 0.016, 0.018},
                          kBuoyancyFroude = {0.61, 0.60, 0.66};
const std::vector<double> kPaperKe = {0.0120, 0.0130};

class ReportGap : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("runout-report-gap-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string why;
    python_ = runout::report::find_python_with_matplotlib(why);
    why_ = why;
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The decomposition "gap": dry tsuji and dry paper_code (the twins), then the submerged points default ->
  /// water.buoyancy false (seed 3 stopped at t_end before 3 tau_c: its final run-out, angles and 3 tau_c
  /// front are withheld) -> water.coupling ibb (all pending: missing) -> model paper_code (seeds 1, 2; seed 3
  /// failed). "gap_welch": the default and a water.buoyancy false point on other seeds (4, 5): no pairing.
  /// "two_volumes": not a decomposition.
  fs::path database() {
    const fs::path p = dir_ / "results.db";
    std::vector<SyntheticRun> gap, welch, two_volumes;
    for (int s = 1; s <= 3; ++s) {
      const std::size_t k = static_cast<std::size_t>(s - 1);
      gap.push_back(make({"dt" + std::to_string(s),
                          s,
                          "none",
                          "\"water.buoyancy\":null,\"water.coupling\":null",
                          "",
                          {{"ke_peak_norm", kDryTsujiKe[k]}, {"runout_norm", kDryTsujiRunout[k]}},
                          kDryTsujiA[k]}));
    }
    for (int s = 1; s <= 3; ++s) {
      const std::size_t k = static_cast<std::size_t>(s - 1);
      gap.push_back(make({"dp" + std::to_string(s),
                          s,
                          "none",
                          "\"water.buoyancy\":null,\"water.coupling\":null",
                          "paper_code",
                          {{"ke_peak_norm", kDryPaperKe[k]}, {"runout_norm", 0.30}},
                          kDryPaperA[k],
                          "t_end"}));
    }
    for (int s = 1; s <= 3; ++s) {
      const std::size_t k = static_cast<std::size_t>(s - 1);
      gap.push_back(make({"w0" + std::to_string(s),
                          s,
                          "water",
                          "\"water.buoyancy\":null,\"water.coupling\":null",
                          "",
                          {{"ke_peak_norm", kDefaultKe[k]},
                           {"t_ke_peak_tau_c", kDefaultT[k]},
                           {"runout_norm", kDefaultRunout[k]},
                           {"froude_peak", kDefaultFroude[k]},
                           {"aoa_min_deg", 40.0 + s}},
                          kDefaultA[k]}));
    }
    for (int s = 1; s <= 3; ++s) {
      const std::size_t k = static_cast<std::size_t>(s - 1);
      RunValues v{"w1" + std::to_string(s),
                  s,
                  "water",
                  "\"water.buoyancy\":false,\"water.coupling\":null",
                  "",
                  {{"ke_peak_norm", kBuoyancyKe[k]},
                   {"t_ke_peak_tau_c", kBuoyancyT[k]},
                   {"runout_norm", kBuoyancyRunout[k]},
                   {"froude_peak", kBuoyancyFroude[k]},
                   {"aoa_min_deg", 50.0 + 2 * s}},
                  kBuoyancyA[k]};
      if (s == 3) {
        v.stop = "t_end";
        v.series_end = 2.5;
        v.metrics["aoa_from_final_state"] = 1.0;
      }
      gap.push_back(make(v));
    }
    for (int s = 1; s <= 3; ++s)
      gap.push_back(make({"w2" + std::to_string(s),
                          s,
                          "water",
                          "\"water.buoyancy\":false,\"water.coupling\":\"ibb\"",
                          "",
                          {},
                          0.0,
                          "settled",
                          3.5,
                          "pending"}));
    for (int s = 1; s <= 3; ++s) {
      RunValues v{"w3" + std::to_string(s), s, "water", "\"water.buoyancy\":null,\"water.coupling\":null",
                  "paper_code"};
      if (s < 3)
        v.metrics = {{"ke_peak_norm", kPaperKe[static_cast<std::size_t>(s - 1)]}};
      else
        v.status = "failed";
      gap.push_back(make(v));
    }
    for (int s = 1; s <= 3; ++s) {
      const std::size_t k = static_cast<std::size_t>(s - 1);
      welch.push_back(make({"xd" + std::to_string(s),
                            s,
                            "none",
                            "\"water.buoyancy\":null",
                            "",
                            {{"ke_peak_norm", kDryTsujiKe[k]}},
                            kDryTsujiA[k]}));
      welch.push_back(make({"x0" + std::to_string(s),
                            s,
                            "water",
                            "\"water.buoyancy\":null",
                            "",
                            {{"ke_peak_norm", kDefaultKe[k]}, {"t_ke_peak_tau_c", kDefaultT[k]}},
                            kDefaultA[k]}));
    }
    for (int s = 4; s <= 5; ++s)
      welch.push_back(make({"x1" + std::to_string(s),
                            s,
                            "water",
                            "\"water.buoyancy\":false",
                            "",
                            {{"ke_peak_norm", kBuoyancyKe[static_cast<std::size_t>(s - 4)]},
                             {"t_ke_peak_tau_c", kBuoyancyT[static_cast<std::size_t>(s - 4)]}},
                            kBuoyancyA[static_cast<std::size_t>(s - 4)]}));
    for (int s = 1; s <= 2; ++s) {
      SyntheticRun r = make({"v" + std::to_string(s), 1, "water", "", "", {{"ke_peak_norm", 0.01}}, 0.01});
      r.volume_cm3 = 2500.0 * s;
      r.labels_json = "{\"seed\":1,\"volume_cm3\":" + std::to_string(2500 * s) + "}";
      two_volumes.push_back(r);
    }
    {
      SyntheticDatabase db(p);
      db.add_study("gap", gap);
      db.add_study("gap_welch", welch);
      db.add_study("two_volumes", two_volumes);
    }
    // A resolved paper_code case names its contact law (docs/CASE.md "Model presets"); the synthetic case
    // carries the model only.
    runout::db::Connection connection(p, runout::db::OpenMode::existing);
    connection.exec(
        "UPDATE runs SET case_json = json_set(case_json, '$.contact', json('{\"model\":\"paper_code\"}')) "
        "WHERE json_extract(case_json, '$.model') = 'paper_code'");
    return p;
  }

  runout::testing::CliResult gap(const fs::path& db, const std::string& study, const fs::path& out) {
    return runout::testing::run_cli(python_,
                                    (fs::path(RUNOUT_SOURCE_DIR) / "report" / "gap.py").string() + " --db " +
                                        db.string() + " --study " + study + " --out " + out.string(),
                                    true);
  }

  fs::path dir_;
  std::string python_, why_;
};

TEST_F(ReportGap, PointsStepsAndTheMissingPointAgainstHandComputedValues) {
  if (python_.empty()) GTEST_SKIP() << "matplotlib absent (" << why_ << ")";
  const fs::path db = database();
  const fs::path out = dir_ / "gap";
  const auto r = gap(db, "gap", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(read_file(out / "gap.json"));
  ASSERT_EQ(j["points"].size(), 4u) << j.dump(1);
  const json& p0 = j["points"][0];
  const json& p1 = j["points"][1];
  const json& p2 = j["points"][2];
  const json& p3 = j["points"][3];
  EXPECT_EQ(p0["point"], "default");
  EXPECT_EQ(p1["point"], "water.buoyancy = false");
  EXPECT_EQ(p2["point"], "water.buoyancy = false, water.coupling = ibb");  // the labels it sets
  EXPECT_EQ(p3["point"], "model = paper_code");
  EXPECT_EQ(p0["dry_twin"], "dry, tsuji");
  EXPECT_EQ(p3["dry_twin"], "dry, paper_code");
  EXPECT_EQ(p3["model"], "paper_code");
  EXPECT_EQ(p3["contact_law"], "paper_code");

  // KE peak ratio, paired by seed with the dry twin of the same contact law.
  const auto r0 = ratio(kDefaultKe, kDryTsujiKe), r1 = ratio(kBuoyancyKe, kDryTsujiKe);
  const auto r3 = ratio(kPaperKe, {kDryPaperKe[0], kDryPaperKe[1]});
  const json& k0 = p0["numbers"]["ke_peak_ratio"];
  EXPECT_EQ(k0["method"], "paired");
  EXPECT_EQ(k0["n"], 3);
  expect_rel(k0["mean"], mean(r0), "default ratio");
  expect_rel(k0["se"], se(r0), "default ratio se");
  expect_rel(p1["numbers"]["ke_peak_ratio"]["mean"], mean(r1), "buoyancy ratio");
  expect_rel(p3["numbers"]["ke_peak_ratio"]["mean"], mean(r3),
             "paper_code ratio (seeds 1, 2; paper_code dry)");
  expect_rel(p3["numbers"]["ke_peak_ratio"]["se"], se(r3), "paper_code ratio se");
  EXPECT_EQ(p3["numbers"]["ke_peak_ratio"]["n"], 2);
  EXPECT_EQ(p3["done"], 2);

  // Seed means and se of metrics; fronts interpolated (1.25 a at 1 tau_c, 9.25 a at 3 tau_c).
  expect_rel(p0["numbers"]["t_ke_peak_tau_c"]["mean"], mean(kDefaultT), "t peak");
  expect_rel(p0["numbers"]["t_ke_peak_tau_c"]["se"], se(kDefaultT), "t peak se");
  expect_rel(p0["numbers"]["front_1tau_c"]["mean"], 1.25 * mean(kDefaultA), "front 1");
  expect_rel(p0["numbers"]["front_3tau_c"]["mean"], 9.25 * mean(kDefaultA), "front 3");
  expect_rel(p0["numbers"]["front_3tau_c"]["se"], 9.25 * se(kDefaultA), "front 3 se");
  expect_rel(p0["numbers"]["froude_peak"]["se"], se(kDefaultFroude), "Froude se");
  EXPECT_TRUE(p0["numbers"]["pore_pressure_norm_tau_c"]["mean"].is_null());
  EXPECT_EQ(p0["numbers"]["pore_pressure_norm_tau_c"]["n"], 0);
  // Seed 3 of water.buoyancy false stopped at t_end at 2.5 tau_c: its final run-out, angles and front at
  // 3 tau_c are withheld; its front at 1 tau_c counts.
  const std::vector<double> settled_runout = {kBuoyancyRunout[0], kBuoyancyRunout[1]};
  expect_rel(p1["numbers"]["runout_norm"]["mean"], mean(settled_runout), "settled run-out");
  EXPECT_EQ(p1["numbers"]["runout_norm"]["n"], 2);
  EXPECT_EQ(p1["numbers"]["runout_norm"]["withheld"], 1);
  EXPECT_EQ(p1["numbers"]["runout_norm"]["withheld_as"], "not settled");
  EXPECT_EQ(p1["numbers"]["front_3tau_c"]["withheld_as"], "not reached");
  EXPECT_EQ(p1["numbers"]["aoa_min_deg"]["n"], 2);
  EXPECT_EQ(p1["numbers"]["front_1tau_c"]["n"], 3);
  EXPECT_EQ(p1["numbers"]["front_3tau_c"]["n"], 2);
  expect_rel(p1["numbers"]["front_1tau_c"]["mean"], 1.25 * mean(kBuoyancyA), "front 1, all seeds");

  // Dry twins' own rows: the paper_code twin stopped at t_end, so no final run-out.
  ASSERT_EQ(j["dry_twins"].size(), 2u);
  const json& dt = j["dry_twins"][0];
  EXPECT_EQ(dt["point"], "dry, tsuji");
  expect_rel(dt["numbers"]["ke_peak_norm"]["mean"], mean(kDryTsujiKe), "dry ke");
  expect_rel(dt["numbers"]["runout_norm"]["se"], se(kDryTsujiRunout), "dry run-out se");
  expect_rel(dt["numbers"]["front_3tau_c"]["mean"], 9.25 * mean(kDryTsujiA), "dry front 3");
  EXPECT_EQ(j["dry_twins"][1]["numbers"]["runout_norm"]["n"], 0);
  EXPECT_EQ(j["dry_twins"][1]["numbers"]["runout_norm"]["withheld"], 3);

  // Steps: default -> buoyancy false paired by seed; the two steps through the missing ibb point have none.
  ASSERT_EQ(j["steps"].size(), 3u);
  const json& c = j["steps"][0]["changes"];
  const auto dr = minus(r1, r0), dt_peak = minus(kBuoyancyT, kDefaultT);
  EXPECT_EQ(c["ke_peak_ratio"]["method"], "paired");
  expect_rel(c["ke_peak_ratio"]["change"], mean(dr), "ratio change");
  expect_rel(c["ke_peak_ratio"]["se"], se(dr), "ratio change se");
  EXPECT_EQ(c["ke_peak_ratio"]["moved"], std::fabs(mean(dr)) > 2.0 * se(dr));
  expect_rel(c["t_ke_peak_tau_c"]["change"], mean(dt_peak), "t peak change");
  expect_rel(c["t_ke_peak_tau_c"]["se"], se(dt_peak), "t peak change se");
  // Run-out paired on the seeds both have settled (1, 2): -0.05, -0.03: change -0.04, se 0.01, marked.
  const auto drun = minus(settled_runout, {kDefaultRunout[0], kDefaultRunout[1]});
  EXPECT_EQ(c["runout_norm"]["n"], 2);
  expect_rel(c["runout_norm"]["change"], mean(drun), "run-out change");
  expect_rel(c["runout_norm"]["se"], se(drun), "run-out change se");
  EXPECT_EQ(c["runout_norm"]["moved"], true);
  EXPECT_TRUE(j["steps"][1]["changes"].empty());
  EXPECT_TRUE(j["steps"][2]["changes"].empty());
  EXPECT_EQ(j["missing"], json::array({"water.buoyancy = false, water.coupling = ibb"}));

  const std::string md = read_file(out / "gap.md");
  EXPECT_NE(md.find("Missing points: water.buoyancy = false, water.coupling = ibb (model physical): no "
                    "finished run of 3 (3 pending)."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| water.buoyancy = false, water.coupling = ibb | physical | tsuji | dry, tsuji | 0 / 3 "
                    "| missing |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("not settled (3)"), std::string::npos) << md;
  const std::string png = read_file(out / "gap.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_F(ReportGap, WithoutSharedSeedsTheRatioIsOfMeansAndTheStepWelch) {
  if (python_.empty()) GTEST_SKIP() << "matplotlib absent (" << why_ << ")";
  const fs::path db = database();
  const fs::path out = dir_ / "welch";
  const auto r = gap(db, "gap_welch", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(read_file(out / "gap.json"));
  const std::vector<double> ke = {kBuoyancyKe[0], kBuoyancyKe[1]}, t = {kBuoyancyT[0], kBuoyancyT[1]};
  const json& k1 = j["points"][1]["numbers"]["ke_peak_ratio"];
  EXPECT_EQ(k1["method"], "ratio of means");
  const double ratio_of_means = mean(ke) / mean(kDryTsujiKe);
  const double delta_se = ratio_of_means * std::sqrt(std::pow(se(ke) / mean(ke), 2) +
                                                     std::pow(se(kDryTsujiKe) / mean(kDryTsujiKe), 2));
  expect_rel(k1["mean"], ratio_of_means, "ratio of means");
  expect_rel(k1["se"], delta_se, "delta-method se");
  EXPECT_EQ(k1["n"], 2);
  EXPECT_EQ(k1["n_dry"], 3);
  const json& c = j["steps"][0]["changes"];
  const auto r0 = ratio(kDefaultKe, kDryTsujiKe);
  EXPECT_EQ(c["ke_peak_ratio"]["method"], "Welch");
  expect_rel(c["ke_peak_ratio"]["change"], ratio_of_means - mean(r0), "ratio change");
  expect_rel(c["ke_peak_ratio"]["se"], std::hypot(delta_se, se(r0)), "ratio change se");
  EXPECT_EQ(c["t_ke_peak_tau_c"]["method"], "Welch");
  expect_rel(c["t_ke_peak_tau_c"]["change"], mean(t) - mean(kDefaultT), "t change");
  expect_rel(c["t_ke_peak_tau_c"]["se"], std::hypot(se(t), se(kDefaultT)), "t change se (Welch)");
  EXPECT_EQ(c["t_ke_peak_tau_c"]["n"], json::array({3, 2}));
}

TEST_F(ReportGap, BadInputExitsTwoNamingTheFlagAndWritesNothing) {
  if (python_.empty()) GTEST_SKIP() << "matplotlib absent (" << why_ << ")";
  const fs::path db = database();
  const fs::path out = dir_ / "bad";
  const auto missing_db = gap(dir_ / "nosuch.db", "gap", out);
  EXPECT_EQ(missing_db.exit_code, 2) << missing_db.output;
  EXPECT_NE(missing_db.output.find("--db " + (dir_ / "nosuch.db").string()), std::string::npos)
      << missing_db.output;
  const auto unknown = gap(db, "nosuch", out);
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--study nosuch: no such study"), std::string::npos) << unknown.output;
  const auto not_decomposition = gap(db, "two_volumes", out);
  EXPECT_EQ(not_decomposition.exit_code, 2) << not_decomposition.output;
  EXPECT_NE(not_decomposition.output.find("--study two_volumes: not a decomposition"), std::string::npos)
      << not_decomposition.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
