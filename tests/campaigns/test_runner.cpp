// Reliability of the runner and the results database (issue 3, "Reliability"): kill -9 mid-study and resume,
// two runners on one database (and one of them killed while holding a lease), unusable database paths, a full
// disk, a run directory deleted under the runner. Every test runs the real `runout` binary on tiny dry
// columns (seconds per run) and inspects the database with SQLite.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include "campaigns/child_process.hpp"
#include "db/sqlite.hpp"

namespace runout::campaigns {
namespace {

namespace fs = std::filesystem;

/// A scratch directory with a study of `volumes` x 3 seeds of dry, tiny columns.
class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("runout-runner-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write_study("[2000, 3000]", 3);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  void write_study(const std::string& volumes, double t_end) {
    std::ofstream(study()) << R"({"name": "reliability", "description": "runner tests: tiny dry columns",
      "base": {"aspect_ratio": 0.2, "fluid": "none", "grains": {"scale": 4}, "t_end_tau_c": )"
                           << t_end << R"(},
      "vary": {"volume_cm3": )"
                           << volumes << R"(, "seed": [1, 2, 3]}})";
  }

  fs::path study() const { return dir_ / "study.json"; }
  fs::path db() const { return dir_ / "results.db"; }

  /// Starts `runout run` in the background (its output in dir_/<tag>.out/.err).
  std::unique_ptr<ChildProcess> start_runner(const std::string& tag, std::vector<std::string> extra = {}) {
    SpawnSpec s;
    s.argv = {RUNOUT_EXE, "run", study().string(), "--db", db().string()};
    for (auto& e : extra) s.argv.push_back(e);
    s.stdout_path = dir_ / (tag + ".out");
    s.stderr_path = dir_ / (tag + ".err");
    return std::make_unique<ChildProcess>(s);
  }

  int run_runner(const std::string& tag, std::vector<std::string> extra = {}) {
    return start_runner(tag, std::move(extra))->wait();
  }

  std::int64_t count(const std::string& sql) const {
    const db::Connection c(db(), db::OpenMode::readonly);
    return c.query_int64(sql);
  }

  std::string text_of(const std::string& tag, const char* ext) const {
    std::ifstream in(dir_ / (tag + ext));
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

  /// Waits until `sql` (a count) reaches `at_least`; false on timeout.
  bool wait_for(const std::string& sql, std::int64_t at_least, double timeout_s = 180) const {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
      try {
        if (fs::exists(db()) && count(sql) >= at_least) return true;
      } catch (const db::DbError&) {  // created but not migrated yet
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  void expect_integrity_ok() const {
    const db::Connection c(db(), db::OpenMode::readonly);
    db::Statement s = c.prepare("PRAGMA integrity_check");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.column_text(0), "ok");
  }

  /// Every run of the study done, once in study_runs, with one set of metrics.
  void expect_all_done(std::int64_t runs) const {
    EXPECT_EQ(count("SELECT count(*) FROM runs"), runs);
    EXPECT_EQ(count("SELECT count(*) FROM study_runs"), runs);
    EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'done'"), runs);
    EXPECT_EQ(count("SELECT count(DISTINCT run_id) FROM metrics"), runs);
    // The same metric set for every run: no run ingested twice or half.
    EXPECT_EQ(count("SELECT count(DISTINCT n) FROM (SELECT count(*) AS n FROM metrics GROUP BY run_id)"), 1);
    EXPECT_EQ(count("SELECT count(*) FROM metrics WHERE name = 'runout_norm'"), runs);
  }

  fs::path dir_;
};

TEST_F(RunnerTest, KillNineMidStudyThenResumeKeepsDoneRunsAndRerunsTheInterruptedOne) {
  auto runner = start_runner("first");
  ASSERT_TRUE(wait_for("SELECT count(*) FROM runs WHERE status = 'done'", 2)) << text_of("first", ".err");
  // Kill while the next run is leased (a jobs-1 runner leases the next run right after finishing one).
  ASSERT_TRUE(wait_for("SELECT count(*) FROM runs WHERE status = 'running'", 1));
  kill(runner->pid(), SIGKILL);
  EXPECT_EQ(runner->wait(), 128 + SIGKILL);
  expect_integrity_ok();
  const std::int64_t done_before = count("SELECT count(*) FROM runs WHERE status = 'done'");
  ASSERT_GE(done_before, 2);
  ASSERT_LT(done_before, 6) << "the study finished before the kill: nothing was interrupted";
  std::map<std::string, std::string> finished;
  {
    const db::Connection c(db(), db::OpenMode::readonly);
    db::Statement s = c.prepare("SELECT id, finished_at FROM runs WHERE status = 'done'");
    while (s.step()) finished[s.column_text(0)] = s.column_text(1);
  }

  ASSERT_EQ(run_runner("second"), 0) << text_of("second", ".err");
  expect_all_done(6);
  expect_integrity_ok();
  // Completed runs were kept (not rerun), the interrupted one was rerun with that reason.
  for (const auto& [id, when] : finished) {
    const db::Connection c(db(), db::OpenMode::readonly);
    db::Statement s = c.prepare("SELECT finished_at, attempts FROM runs WHERE id = ?");
    s.bind(1, id);
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.column_text(0), when);
    EXPECT_EQ(s.column_int64(1), 1);
  }
  EXPECT_EQ(count("SELECT count(*) FROM run_attempts WHERE reason = 'interrupted-rerun'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM run_attempts WHERE outcome = 'interrupted'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE attempts = 2"), 1);
  EXPECT_NE(text_of("second", ".out").find("interrupted-rerun"), std::string::npos);
}

TEST_F(RunnerTest, TwoRunnersShareOneStudyEachRunExecutedOnce) {
  auto a = start_runner("a");
  auto b = start_runner("b");
  EXPECT_EQ(a->wait(), 0) << text_of("a", ".err");
  EXPECT_EQ(b->wait(), 0) << text_of("b", ".err");
  expect_all_done(6);
  expect_integrity_ok();
  EXPECT_EQ(count("SELECT count(*) FROM run_attempts"), 6);  // exactly once each
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE attempts != 1"), 0);
  EXPECT_EQ(count("SELECT count(DISTINCT runner) FROM run_attempts"), 2);  // both made progress
}

TEST_F(RunnerTest, RunnerKilledWhileHoldingALeaseDoesNotBlockTheOther) {
  write_study("[2000, 3000]", 4);  // runs long enough to be caught holding a lease
  auto a = start_runner("a", {"--lease", "5"});
  ASSERT_TRUE(wait_for("SELECT count(*) FROM runs WHERE status = 'running'", 1)) << text_of("a", ".err");
  auto b = start_runner("b", {"--lease", "5"});
  // Kill A while it holds a lease (its current run), after B has started.
  ASSERT_TRUE(wait_for("SELECT count(DISTINCT claimed_by) FROM runs WHERE status = 'running'", 2));
  kill(a->pid(), SIGKILL);
  a->wait();
  EXPECT_EQ(b->wait(), 0) << text_of("b", ".err");
  expect_all_done(6);
  expect_integrity_ok();
  EXPECT_EQ(count("SELECT count(*) FROM run_attempts WHERE reason = 'interrupted-rerun'"), 1);
}

TEST_F(RunnerTest, UnusableDatabasePathsAreClearErrorsAndCreateNothing) {
  std::ofstream(dir_ / "regular") << "not a directory\n";
  std::ofstream(dir_ / "text.db")
      << "this is not an SQLite database, and it is long enough to have a header\n";
  fs::create_directories(dir_ / "a_directory.db");
  const std::map<std::string, std::string> cases = {
      {(dir_ / "regular" / "results.db").string(), "not a directory"},
      {(dir_ / "missing" / "results.db").string(), "does not exist"},
      {(dir_ / "a_directory.db").string(), "is a directory"},
      {(dir_ / "text.db").string(), "not"},
  };
  for (const auto& [path, message] : cases) {
    const std::string cmd = std::string(RUNOUT_EXE) + " run " + study().string() + " --db " + path + " > " +
                            (dir_ / "out").string() + " 2> " + (dir_ / "err").string();
    const int raw = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(raw), 2) << path;
    const std::string err = text_of("err", "");
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find(message), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  EXPECT_FALSE(fs::exists(dir_ / "results.runs"));
  std::ifstream text(dir_ / "text.db");
  std::string first;
  std::getline(text, first);
  EXPECT_EQ(first.rfind("this is not an SQLite database", 0), 0u);  // untouched
}

TEST_F(RunnerTest, FullDiskStopsCleanlyAndTheStudyCompletesLater) {
  // The runner (and its children) may write at most 120 kB per file: the database outgrows that while
  // ingesting series, as on a full disk (SQLITE_FULL / EFBIG).
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    rlimit limit{120 * 1024, 120 * 1024};
    setrlimit(RLIMIT_FSIZE, &limit);
    signal(SIGXFSZ, SIG_IGN);
    const std::string out = (dir_ / "full.out").string(), err = (dir_ / "full.err").string();
    freopen(out.c_str(), "w", stdout);
    freopen(err.c_str(), "w", stderr);
    execl(RUNOUT_EXE, RUNOUT_EXE, "run", study().c_str(), "--db", db().c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int raw = 0;
  waitpid(pid, &raw, 0);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_NE(WEXITSTATUS(raw), 0) << "a full disk must not look like success";
  const std::string err = text_of("full", ".err") + text_of("full", ".out");
  EXPECT_TRUE(err.find("full") != std::string::npos || err.find("too large") != std::string::npos) << err;
  expect_integrity_ok();
  EXPECT_LT(count("SELECT count(*) FROM runs WHERE status = 'done'"), 6);
  // With space again, the same command finishes the study; nothing is duplicated.
  ASSERT_EQ(run_runner("after"), 0) << text_of("after", ".err");
  expect_all_done(6);
  expect_integrity_ok();
}

TEST_F(RunnerTest, RunDirectoryDeletedUnderTheRunnerIsAFailedRunNotACrash) {
  write_study("[2000]", 6);
  auto runner = start_runner("first");
  ASSERT_TRUE(wait_for("SELECT count(*) FROM runs WHERE status = 'running'", 1)) << text_of("first", ".err");
  std::string id;
  {
    const db::Connection c(db(), db::OpenMode::readonly);
    db::Statement s = c.prepare("SELECT id FROM runs WHERE status = 'running'");
    ASSERT_TRUE(s.step());
    id = s.column_text(0);
  }
  const fs::path run_dir = dir_ / "results.runs" / "runs" / id;
  for (int k = 0; k < 100 && !fs::exists(run_dir / "stderr.log"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  fs::remove_all(run_dir);
  EXPECT_EQ(runner->wait(), 1) << "one run failed" << text_of("first", ".err");
  expect_integrity_ok();
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'failed'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'done'"), 2);  // the study went on
  EXPECT_EQ(count("SELECT count(*) FROM metrics WHERE run_id = '" + id + "'"), 0);
  {
    const db::Connection c(db(), db::OpenMode::readonly);
    db::Statement s = c.prepare("SELECT error FROM runs WHERE id = ?");
    s.bind(1, id);
    ASSERT_TRUE(s.step());
    EXPECT_FALSE(s.column_text(0).empty());
  }
  ASSERT_EQ(run_runner("second"), 0) << text_of("second", ".err");
  expect_all_done(3);
  EXPECT_EQ(count("SELECT count(*) FROM run_attempts WHERE reason = 'failed-rerun'"), 1);
}

TEST_F(RunnerTest, TimedOutRunIsStoppedAndRecordedFailedWithItsReason) {
  write_study("[3000]", 6);
  const int status = run_runner("first", {"--timeout", "1.5"});
  EXPECT_EQ(status, 1) << text_of("first", ".err");
  expect_integrity_ok();
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'failed' AND error LIKE 'timed out after%'"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM metrics"), 0);
  EXPECT_NE(text_of("first", ".out").find("timed out"), std::string::npos);
}

TEST_F(RunnerTest, RunsOfOneVolumeAndSeedShareOnePreparedColumn) {
  // Two run lengths of the same column: the preparation inputs are equal, so the second run of each seed
  // loads the column the first one prepared (recorded in its provenance).
  std::ofstream(study()) << R"({"name": "shared", "description": "one column, two run lengths",
      "base": {"aspect_ratio": 0.2, "fluid": "none", "grains": {"scale": 4}, "volume_cm3": 2000},
      "vary": {"seed": [1, 2], "t_end_tau_c": [1, 2]}})";
  ASSERT_EQ(run_runner("first", {"--jobs", "1"}), 0) << text_of("first", ".err");
  expect_all_done(4);
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE json_extract(provenance_json, '$.column_cache') = 'miss'"),
            2);
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE json_extract(provenance_json, '$.column_cache') = 'hit'"),
            2);
  EXPECT_EQ(count("SELECT count(DISTINCT json_extract(provenance_json, '$.column_key')) FROM runs"), 2);
  // The shared column gives the twins the same grains.
  EXPECT_EQ(count("SELECT count(DISTINCT m.value) FROM metrics m JOIN runs r ON r.id = m.run_id "
                  "WHERE m.name = 'n_discs' AND json_extract(r.case_json, '$.seed') = 1"),
            1);
}

TEST_F(RunnerTest, SmokeStudyEndToEndThenReportAndCheckAsMakeRunDoes) {
  // campaigns/smoke.json: dry and submerged runs, then the report with figures and the paper's checks, the
  // pipeline of `make run` at a size of seconds.
  const std::string smoke = std::string(RUNOUT_SOURCE_DIR) + "/campaigns/smoke.json";
  SpawnSpec s;
  s.argv = {RUNOUT_EXE, "run", smoke, "--db", db().string(), "--jobs", "2"};
  s.stdout_path = dir_ / "smoke.out";
  s.stderr_path = dir_ / "smoke.err";
  ASSERT_EQ(ChildProcess(s).wait(), 0) << text_of("smoke", ".err");
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'done'"), 8);
  // Each submerged run loaded the column its dry twin prepared.
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE json_extract(case_json, '$.fluid') = 'water' AND "
                  "json_extract(provenance_json, '$.column_cache') = 'hit'"),
            4);
  s.argv = {RUNOUT_EXE, "report",   "--db", db().string(), "--study",
            "smoke",    "--format", "md",   "--out",       (dir_ / "report").string()};
  s.stdout_path = dir_ / "report.out";
  s.stderr_path = dir_ / "report.err";
  ASSERT_EQ(ChildProcess(s).wait(), 0) << text_of("report", ".err");
  EXPECT_TRUE(fs::exists(dir_ / "report" / "report.md"));
  EXPECT_TRUE(fs::exists(dir_ / "report" / "fig3a_runout_evolution.png"));
  s.argv = {RUNOUT_EXE, "check", "--db", db().string(), "--study", "smoke"};
  s.stdout_path = dir_ / "check.out";
  s.stderr_path = dir_ / "check.err";
  const int check = ChildProcess(s).wait();
  EXPECT_TRUE(check == 0 || check == 3) << "exit " << check << ": " << text_of("check", ".err");
  EXPECT_NE(text_of("check", ".out").find("S1-runout-increases-dry"), std::string::npos);
}

}  // namespace
}  // namespace runout::campaigns
