// `runout run --executor`, `runout collect` and `runout plan --ranks-per-run` at the command line, without a
// Slurm (the real one: tests/slurm/test_slurm_study.py, label slurm): bad flags are bad input naming the flag
// and its value (exit 2, no database written); the plan's core-hours scale with the ranks per run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "tests/support/run_cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using Result = runout::testing::CliResult;
Result run(const std::string& args) { return runout::testing::run_cli(RUNOUT_EXE, args); }

using runout::testing::TempDir;

const char* const kTinyStudy = R"({"name": "tiny", "description": "one tiny dry run",
  "base": {"aspect_ratio": 0.2, "t_end_tau_c": 0.5, "grains": {"scale": 4}, "fluid": "none", "seed": 1},
  "vary": {"volume_cm3": [2000, 3000]}})";

TEST(CliExecutorBadInput, EachBadFlagIsNamedWithItsValueAndNothingIsWritten) {
  TempDir dir("runout-executor");
  const fs::path study = dir.write("tiny.json", kTinyStudy);
  const fs::path db = dir.path() / "x.db";
  const std::string base = "run " + study.string() + " --db " + db.string() + " ";
  const std::pair<std::string, std::string> cases[] = {
      {"--executor pbs", "--executor = pbs: local or slurm"},
      {"--executor slurm --array-limit 0", "--array-limit = 0: at least 1"},
      {"--executor slurm --ranks-per-run 0", "--ranks-per-run = 0: at least 1"},
      {"--executor slurm --ranks-per-run -3", "--ranks-per-run = -3: at least 1"},
      {"--array-limit 2", "--array-limit = 2: only with --executor slurm"},
      {"--partition debug", "--partition = debug: only with --executor slurm"},
  };
  for (const auto& [flags, message] : cases) {
    const Result r = run(base + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << flags << "\n" << r.output;
    EXPECT_FALSE(fs::exists(db)) << flags << ": bad input wrote the database";
  }
  const Result p = run("plan " + study.string() + " --db " + db.string() + " --ranks-per-run 0");
  EXPECT_EQ(p.exit_code, 2) << p.output;
  EXPECT_NE(p.output.find("--ranks-per-run = 0: at least 1"), std::string::npos) << p.output;
}

TEST(CliExecutorBadInput, CollectNeedsAnExistingDatabaseAndStudy) {
  TempDir dir("runout-executor");
  const Result none = run("collect --db " + (dir.path() / "none.db").string());
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("no results database"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(dir.path() / "none.db"));
}

TEST(CliExecutor, WithoutSbatchTheSlurmExecutorSaysSoAndRunsNothing) {
  TempDir dir("runout-executor");
  const fs::path study = dir.write("tiny.json", kTinyStudy);
  const fs::path db = dir.path() / "x.db";
  const Result r =
      runout::testing::run_cli("PATH=/nonexistent " + std::string(RUNOUT_EXE),
                               "run " + study.string() + " --db " + db.string() + " --executor slurm");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("sbatch is not on PATH"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "x.runs" / "runs")) << "no run directory is prepared";
}

/// The total core-hours of `runout plan`'s last line.
double total_core_hours(const std::string& output) {
  std::smatch m;
  const std::regex total("estimate total: ([0-9.e+-]+) core-h");
  if (!std::regex_search(output, m, total)) return -1.0;
  return std::stod(m[1]);
}

TEST(CliExecutor, PlanCoreHoursAreRanksTimesTheOneCoreEstimate) {
  TempDir dir("runout-executor");
  const fs::path study = dir.write("tiny.json", kTinyStudy);
  const std::string base = "plan " + study.string() + " --db " + (dir.path() / "x.db").string();
  const Result one = run(base);
  const Result four = run(base + " --ranks-per-run 4");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  ASSERT_EQ(four.exit_code, 0) << four.output;
  EXPECT_NE(four.output.find("4 rank(s) per run"), std::string::npos) << four.output;
  const double a = total_core_hours(one.output), b = total_core_hours(four.output);
  ASSERT_GT(a, 0.0) << one.output;
  // Both printed to 3 significant digits: 4x within their rounding (0.5 in the third digit of each).
  EXPECT_NEAR(b / a, 4.0, 4.0 * 2 * 0.005 / 1.0) << one.output << four.output;
}

}  // namespace
