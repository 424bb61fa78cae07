// The CLI as a researcher meets it: bad input gives exit 2, one message naming the field and the value,
// and nothing written to --out; a small dry collapse settles with a physical run-out and is reproducible.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using Result = runout::testing::CliResult;
Result run(const std::string& args) { return runout::testing::run_cli(RUNOUT_EXE, args); }

using runout::testing::TempDir;

const char* kMinimal =
    R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "seed": 1, "t_end_tau_c": 10)";

struct BadCase {
  const char* name;
  std::string text;
  std::string must_mention;  // the field (and where useful the value)
};

// Test names and failure messages show the case's name, not its bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ExitTwoOneMessageNothingWritten) {
  TempDir dir;
  const auto file = dir.write("case.json", GetParam().text);
  const fs::path out = dir.path() / "out";
  const Result r = run("simulate " + file.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().must_mention), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;  // one message
  EXPECT_FALSE(fs::exists(out)) << "bad input must not create --out";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCase{"malformed", "{\"volume_cm3\": 10000,", "malformed JSON"},
        BadCase{"not_an_object", "[1, 2]", "expected a JSON object"},
        BadCase{"unknown_key", std::string(kMinimal) + ", \"colour\": 1}", "colour"},
        BadCase{"unknown_nested_key", std::string(kMinimal) + ", \"grains\": {\"radius\": 1}}",
                "grains.radius"},
        BadCase{"missing_volume", R"({"aspect_ratio": 0.2, "fluid": "none", "seed": 1, "t_end_tau_c": 10})",
                "volume_cm3"},
        BadCase{"missing_seed",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 10})", "seed"},
        BadCase{"zero_aspect",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0, "fluid": "none", "seed": 1, "t_end_tau_c": 10})",
                "aspect_ratio = 0"},
        BadCase{"negative_aspect",
                R"({"volume_cm3": 1e4, "aspect_ratio": -1, "fluid": "none", "seed": 1, "t_end_tau_c": 10})",
                "aspect_ratio = -1"},
        BadCase{"negative_radius", std::string(kMinimal) + ", \"grains\": {\"r_min_m\": -0.0005}}",
                "grains.r_min_m = -0.0005"},
        BadCase{"inverted_radii",
                std::string(kMinimal) + ", \"grains\": {\"r_min_m\": 0.001, \"r_max_m\": 0.0005}}",
                "grains.r_max_m = 0.0005"},
        BadCase{"string_number",
                R"({"volume_cm3": "ten", "aspect_ratio": 0.2, "fluid": "none", "seed": 1, "t_end_tau_c": 1})",
                "volume_cm3 = \"ten\""},
        BadCase{"bad_fluid",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0.2, "fluid": "oil", "seed": 1, "t_end_tau_c": 1})",
                "fluid = \"oil\""},
        BadCase{"water_tau_below_the_stability_limit",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0.2, "fluid": "water", "seed": 1, "t_end_tau_c": 1,
                    "water": {"tau": 0.502}})",
                "water.tau = 0.502"},
        BadCase{"water_group_in_a_dry_case", std::string(kMinimal) + ", \"water\": {\"tau\": 0.6}}",
                "only with fluid \"water\""},
        BadCase{"restitution_too_low", std::string(kMinimal) + ", \"contact\": {\"restitution\": 0.01}}",
                "contact.restitution = 0.01"},
        BadCase{"fractional_seed",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0.2, "fluid": "none", "seed": 1.5, "t_end_tau_c": 1})",
                "seed = 1.5"},
        BadCase{"negative_checkpoint_interval",
                std::string(kMinimal) + ", \"output\": {\"checkpoint_interval_tau_c\": -0.5}}",
                "output.checkpoint_interval_tau_c = -0.5"},
        BadCase{"buoyancy_not_a_boolean",
                R"({"volume_cm3": 1e4, "aspect_ratio": 0.2, "fluid": "water", "seed": 1, "t_end_tau_c": 1,
                    "water": {"buoyancy": "no"}})",
                "water.buoyancy = \"no\""},
        BadCase{"unknown_contact_model", std::string(kMinimal) + ", \"contact\": {\"model\": \"hertz\"}}",
                "contact.model = \"hertz\""},
        BadCase{"paper_code_zero_damping",
                std::string(kMinimal) +
                    ", \"contact\": {\"model\": \"paper_code\", \"normal_damping_N_s_m2\": 0}}",
                "contact.normal_damping_N_s_m2 = 0"},
        BadCase{"tsuji_row_with_paper_code",
                std::string(kMinimal) + ", \"contact\": {\"model\": \"paper_code\", \"restitution\": 0.3}}",
                "contact.restitution = 0.3"},
        BadCase{"unknown_rotation", std::string(kMinimal) + ", \"contact\": {\"rotation\": \"none\"}}",
                "contact.rotation = \"none\""},
        BadCase{"missing_column_file",
                std::string(kMinimal) + ", \"column\": {\"from_file\": \"/nonexistent/grains.csv\"}}",
                "column.from_file = /nonexistent/grains.csv"}),
    [](const auto& info) { return std::string(info.param.name); });

// A bad grain list (column.from_file): exit 2, the file's line and value named, nothing written.
TEST(BadInputFile, ColumnFileNamesTheLine) {
  TempDir dir;
  const auto grains = dir.write("grains.csv", "x,y,r\n0.0007,0.0007,0.0007\n0.0021,zero,0.0007\n");
  const auto file = dir.write(
      "case.json", std::string(kMinimal) + ", \"column\": {\"from_file\": \"" + grains.string() + "\"}}");
  const fs::path out = dir.path() / "out";
  const Result r = run("simulate " + file.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(grains.string() + " line 3: y = \"zero\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(BadInputFile, MissingCaseFile) {
  TempDir dir;
  const Result r =
      run("simulate " + (dir.path() / "nope.json").string() + " --out " + (dir.path() / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot be opened"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "o"));
}

TEST(BadInputFile, OutIsARegularFile) {
  TempDir dir;
  const auto file = dir.write("case.json", std::string(kMinimal) + "}");
  const auto blocker = dir.write("blocker", "x");
  const Result r = run("simulate " + file.string() + " --out " + blocker.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
}

TEST(Cli, UsageErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(run("").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  EXPECT_EQ(run("simulate").exit_code, 2);
  EXPECT_EQ(run("--help").exit_code, 0);
  EXPECT_EQ(run("simulate --help").exit_code, 0);
}

TEST(Cli, ResolvePrintsEveryDefault) {
  TempDir dir;
  const auto file = dir.write("case.json", std::string(kMinimal) + "}");
  const Result r = run("resolve " + file.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(r.output);
  EXPECT_DOUBLE_EQ(j["grains"]["density_kg_m3"].get<double>(), 2650.0);
  EXPECT_DOUBLE_EQ(j["contact"]["kn_N_m"].get<double>(), 1.6e6);
}

json metrics_of(const fs::path& dir) {
  json m = json::parse(std::ifstream(dir / "metrics.json"));
  for (const char* k : {"wall_time_s", "wall_time_preparation_s", "wall_time_collapse_s",
                        "wall_time_measure_s", "atom_steps_per_s"})
    m.erase(k);
  return m;
}

// A few hundred discs (the 10,000 cm^3 column at grain scale 4, six grain layers): the collapse settles
// (coarse grains keep a collisional front alive for long: ~17 tau_c) with the run-out of this model at this
// scale, writes every output, and the same case and seed give identical metrics. Run-out band: the dry
// run-out of this model at grain scale 4, a = 0.2, measured on seeds 1-6 of this case (25 tau_c, 2026-12-21;
// docs/VALIDATION.md): 0.192, 0.309, 0.096, 0.197, 0.195, 0.161 L_i, mean 0.192, sd 0.069 (the quick study's
// 3 seeds at 12 tau_c: 0.189, docs/REPRODUCTION.md). Asserted: mean +- 2 sd, [0.05, 0.33]. Not the scaling
// law's 0.24-0.33 (real grains) nor this model's 0.50 at paper scale (docs/DRY_COLLAPSE.md): grain scale is a
// model change (0.38 at scale 2).
TEST(SmallCollapse, SettlesWithPhysicalRunoutAndIsReproducible) {
  TempDir dir;
  const auto file =
      dir.write("case.json", R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "seed": 5,
    "t_end_tau_c": 25, "grains": {"scale": 4.0}})");
  const Result a = run("simulate " + file.string() + " --out " + (dir.path() / "a").string() + " --quiet");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  for (const char* f : {"metrics.json", "series.csv", "profiles.csv", "case.json", "provenance.json"})
    EXPECT_TRUE(fs::exists(dir.path() / "a" / f)) << f;
  const json m = metrics_of(dir.path() / "a");
  const double runout = m["runout_norm"]["value"];
  EXPECT_GT(runout, 0.05);
  EXPECT_LT(runout, 0.33);
  EXPECT_GT(m["n_discs"]["value"].get<int>(), 200);
  EXPECT_LT(m["n_discs"]["value"].get<int>(), 600);
  EXPECT_EQ(m["stop_reason"]["value"], "settled") << m.dump(1);
  const Result b = run("simulate " + file.string() + " --out " + (dir.path() / "b").string() + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(metrics_of(dir.path() / "b"), m);
}

TEST(Cli, BenchLbmRefusesBadOptionsNamingThem) {
  // (The measurement itself allocates arrays of 4x the last-level cache; lbmcore's test_benchmark covers it.)
  for (const char* bad : {"--nx 0", "--operator foo", "--precision f16"}) {
    const auto b = run(std::string("bench lbm ") + bad);
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.output;
    EXPECT_NE(b.output.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos)
        << b.output;
  }
}

}  // namespace

namespace {

// `runout crosscheck` (issue 16): two generated states, ours (CSV) and one in the authors' 28-column format,
// give their fronts and KE as JSON; a bad state file exits 2 naming the file and the line.
TEST(Cli, CrosscheckComparesOursWithTheAuthorsFormat) {
  TempDir dir("crosscheck");
  // t = 0: two discs side by side on the base, L_i = 4 mm.
  dir.write("ini.csv", "x_m,y_m,r_m,vx_m_s,vy_m_s\n0.001,0.001,0.001,0,0\n0.003,0.001,0.001,0,0\n");
  // Ours: a triangle of touching discs on the base, the right one's edge at 5 mm; it moves at 0.1 m/s.
  dir.write("ours.csv",
            "x_m,y_m,r_m,vx_m_s,vy_m_s\n0.00099,0.00099,0.001,0,0\n0.00298,0.00099,0.001,0.1,0\n"
            "0.001985,0.0027,0.001,0,0\n");
  // Theirs: the same discs, one more on the base at x = 10 mm (furthest edge 11 mm), at rest.
  std::string theirs;
  for (const char* xyr : {"0.00099\t0.00099", "0.00298\t0.00099", "0.001985\t0.0027", "0.01\t0.00099"})
    theirs += std::string("0\t0.001\t") + xyr +
              "\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t0\t1\n";
  dir.write("theirs.dat", theirs);
  const auto p = [&](const char* f) { return (dir.path() / f).string(); };
  const Result r =
      runout::testing::run_cli(RUNOUT_EXE,
                               "crosscheck --ours " + p("ours.csv") + " --theirs " + p("theirs.dat") +
                                   " --initial " + p("ini.csv") + " --json --froude-grid",
                               false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(r.output);
  EXPECT_NEAR(j["initial"]["L_i_m"].get<double>(), 0.004, 1e-15);
  // Walls counted, the left and right discs have 2 grain contacts + the base (and the left one the wall).
  EXPECT_NEAR(j["ours"]["front_walls_norm"].get<double>(), (0.00398 - 0.004) / 0.004, 1e-12);
  EXPECT_NEAR(j["theirs"]["furthest_norm"].get<double>(), (0.011 - 0.004) / 0.004, 1e-12);
  const double m = 2650.0 * 3.14159265358979323846 * 1e-6;
  EXPECT_NEAR(j["ours"]["ke_norm"].get<double>(), 0.5 * m * 0.01 / (2.0 * m * 9.81 * 0.001), 1e-12);
  EXPECT_EQ(j["theirs"]["ke_norm"].get<double>(), 0.0);
  EXPECT_EQ(j["ours"]["froude"].size(), 144u);
  // Speeds: ours {0, 0.1, 0}, theirs {0, 0, 0, 0}: the CDFs differ by 1/3 above 0.
  EXPECT_NEAR(j["speed_ks_distance"].get<double>(), 1.0 / 3.0, 1e-12);

  dir.write("bad.csv", "x_m,y_m,r_m,vx_m_s,vy_m_s\n0.001,0.001,oops,0,0\n");
  const Result bad = runout::testing::run_cli(
      RUNOUT_EXE, "crosscheck --ours " + p("bad.csv") + " --initial " + p("ini.csv"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.csv:2"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("oops"), std::string::npos) << bad.output;
}

}  // namespace
