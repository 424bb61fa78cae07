// `runout status` and `runout show` as a user meets them: a database written here through the store, the
// built runout binary run on it; exit codes, messages, and nothing created or changed by reading.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "db/migrate.hpp"
#include "db_test_support.hpp"
#include "tests/support/run_cli.hpp"

namespace runout::db::testing {
namespace {

using Result = runout::testing::CliResult;
Result runout(const std::string& args) { return runout::testing::run_cli(RUNOUT_EXE, args); }

/// The commit the binary calls current (`runout --version` prints "VERSION (COMMIT)").
std::string binary_commit() {
  const std::string v = runout("--version").output;
  const auto open = v.find('('), close = v.find(')');
  return open == std::string::npos || close == std::string::npos ? "" : v.substr(open + 1, close - open - 1);
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A study of seven runs, one in each status the CLI distinguishes.
class DbCli : public ::testing::Test {
 protected:
  DbCli() {
    const std::string commit = binary_commit();
    Store store(db, OpenMode::create);
    for (int i = 0; i < 7; ++i) runs.push_back(run_spec(i));
    store.register_study(study_record("paperlike"), runs);
    store.register_study(study_record("other"), {runs[0]});
    const std::string me = make_runner_id(unix_now());
    const LeasePolicy policy{commit, false, true, ""};
    const auto finish = [&](int i, const std::string& by_commit) {
      EXPECT_TRUE(store.acquire_lease(runs[i].id, me, 600, policy).acquired);
      write_run_files(dir / runs[i].id);
      EXPECT_TRUE(store.complete(runs[i].id, me, dir / runs[i].id, run_end(by_commit)).ingested);
    };
    finish(0, commit);    // done
    finish(1, "0ld0ld");  // stale
    EXPECT_TRUE(store.acquire_lease(runs[2].id, me, 600, policy).acquired);
    EXPECT_TRUE(store.fail(runs[2].id, me, {{commit, false, "0.1.0", ""}, 1, 2.0},
                           "simulation failed: step 120: NaN velocity\nstderr tail line"));
    // running: this test process is alive
    EXPECT_TRUE(store.acquire_lease(runs[3].id, me, 600, policy).acquired);
    const std::string dead = this_host() + ":" + std::to_string(dead_pid()) + ":0";
    EXPECT_TRUE(store.acquire_lease(runs[4].id, dead, 600, policy).acquired);  // interrupted
    // runs[5] stays pending
    EXPECT_TRUE(
        store.set_not_available(runs[6].id, "fluid \"water\": the LBM coupling is not in this build"));
  }
  TempDir dir;
  const fs::path db = dir / "results.db";
  std::vector<RunSpec> runs;
};

TEST(DbCliErrors, MissingDatabaseIsExitTwoAndNotCreated) {
  TempDir dir;
  const fs::path db = dir / "results.db";
  for (const std::string& cmd : {"status --db " + db.string(), "show abc --db " + db.string()}) {
    const Result r = runout(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_TRUE(has(r.output, "no results database at " + db.string())) << r.output;
    EXPECT_FALSE(fs::exists(db)) << cmd << " created the database";
  }
}

TEST(DbCliErrors, NotADatabaseIsExitTwo) {
  TempDir dir;
  write_text(dir / "notes.txt", "hello\n");
  const Result r = runout("status --db " + (dir / "notes.txt").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "not an SQLite database")) << r.output;
  EXPECT_EQ(read_text(dir / "notes.txt"), "hello\n");
}

// A database written before the snapshot tables (schema 1) is refused by the read-only commands with the
// command that fixes it; `runout migrate` brings it to the current version keeping its rows, and is a no-op
// the second time.
TEST(DbCliMigrate, AVersionOneDatabaseIsNamedThenMigratedKeepingItsRows) {
  TempDir dir;
  const fs::path db = dir / "old.db";
  {
    Connection c(db, OpenMode::create);
    c.exec(migrations().at(0).sql);
    c.exec("PRAGMA user_version = 1");
    c.exec("INSERT INTO runs (id, case_json, status) VALUES ('r1', '{}', 'pending')");
  }
  const Result refused = runout("status --db " + db.string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_TRUE(has(refused.output, "schema version 1 is older")) << refused.output;
  EXPECT_TRUE(has(refused.output, "runout migrate --db " + db.string())) << refused.output;
  const Result migrated = runout("migrate --db " + db.string());
  EXPECT_EQ(migrated.exit_code, 0) << migrated.output;
  EXPECT_TRUE(has(migrated.output, "schema version 1 -> " + std::to_string(kSchemaVersion)))
      << migrated.output;
  {
    Connection c(db, OpenMode::readonly);
    EXPECT_EQ(schema_version(c), kSchemaVersion);
    EXPECT_EQ(c.query_int64("SELECT count(*) FROM runs"), 1);
    EXPECT_EQ(c.query_int64("SELECT count(*) FROM grain_snapshot_sets"), 0);
  }
  EXPECT_EQ(runout("status --db " + db.string()).exit_code, 0);
  const Result again = runout("migrate --db " + db.string());
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_TRUE(has(again.output, "(current)")) << again.output;
  const Result missing = runout("migrate --db " + (dir / "none.db").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "none.db"));
}

// A schema 2 database (one row per fluid block) migrated by `runout migrate`: its blocks become one float32
// grid per run and time, and the command vacuums, so that the file holds no free pages afterwards.
TEST(DbCliMigrate, AVersionTwoDatabaseGetsCompactFluidSnapshotsAndIsVacuumed) {
  TempDir dir;
  const fs::path db = dir / "v2.db";
  constexpr int kNx = 120, kNy = 40;
  {
    Connection c(db, OpenMode::create);
    for (const Migration& m : migrations())
      if (m.version <= 2) c.exec(m.sql);
    c.exec("PRAGMA user_version = 2");
    c.exec("INSERT INTO runs (id, case_json, status) VALUES ('r1', '{}', 'done')");
    Transaction tx(c);
    Statement row = c.prepare(
        "INSERT INTO fluid_snapshots (run_id, t_tau_c, x_m, y_m, ux_m_s, uy_m_s, fluid_fraction) VALUES "
        "('r1', "
        "3, ?, ?, ?, ?, 1)");
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        row.bind(1, 0.0008 + 0.0016 * i)
            .bind(2, 0.0008 + 0.0016 * j)
            .bind(3, 0.01 * i)
            .bind(4, -0.01 * j)
            .run();
        row.reset();
      }
    tx.commit();
  }
  const Result migrated = runout("migrate --db " + db.string());
  EXPECT_EQ(migrated.exit_code, 0) << migrated.output;
  EXPECT_TRUE(has(migrated.output, "schema version 2 -> " + std::to_string(kSchemaVersion)))
      << migrated.output;
  EXPECT_TRUE(has(migrated.output, "vacuumed")) << migrated.output;
  {
    Connection c(db, OpenMode::readonly);
    EXPECT_EQ(c.query_int64("SELECT count(*) FROM fluid_snapshot_grids"), 1);
    EXPECT_EQ(c.query_int64("SELECT nx * ny FROM fluid_snapshot_grids"), kNx * kNy);
    EXPECT_EQ(c.query_int64("SELECT length(ux_m_s) FROM fluid_snapshot_grids"), 4 * kNx * kNy);
    EXPECT_EQ(c.query_int64("PRAGMA freelist_count"), 0);
  }
  const Result shown = runout("show r1 --db " + db.string());
  EXPECT_EQ(shown.exit_code, 0) << shown.output;
}

TEST_F(DbCli, StatusCountsEveryStatusAndListsWhatNeedsAttention) {
  const auto size_before = fs::file_size(db);
  const Result r = runout("status --db " + db.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "study paperlike: 7 runs")) << r.output;
  EXPECT_TRUE(
      has(r.output, "done 1, stale 1, failed 1, running 1, interrupted 1, pending 1, not_available 1"))
      << r.output;
  EXPECT_TRUE(has(r.output, "study other: 1 runs")) << r.output;
  EXPECT_TRUE(has(r.output, runs[2].id.substr(0, 12))) << r.output;
  EXPECT_TRUE(has(r.output, "failed (exit 1): simulation failed: step 120: NaN velocity")) << r.output;
  EXPECT_FALSE(has(r.output, "stderr tail line")) << "only the first line of the error";
  EXPECT_TRUE(has(r.output, "interrupted: leased to")) << r.output;
  EXPECT_TRUE(has(r.output, "stale (1 run): done by commit 0ld0ld")) << r.output;
  EXPECT_TRUE(has(r.output, "not available (1 run): fluid \"water\"")) << r.output;
  EXPECT_TRUE(has(r.output, "fluid=none seed=2 volume_cm3=10000")) << "labels of the failed run\n"
                                                                   << r.output;
  EXPECT_FALSE(has(r.output, runs[1].id.substr(0, 12))) << "stale runs are counted per commit, not listed";
  EXPECT_FALSE(has(r.output, runs[3].id.substr(0, 12))) << "a live run needs no attention";
  EXPECT_FALSE(has(r.output, runs[5].id.substr(0, 12))) << "a pending run needs no attention";
  EXPECT_EQ(fs::file_size(db), size_before) << "status must not write";
}

TEST_F(DbCli, StatusOfOneStudyAndOfAnUnknownOne) {
  const Result one = runout("status --db " + db.string() + " --study other");
  EXPECT_EQ(one.exit_code, 0) << one.output;
  EXPECT_TRUE(has(one.output, "study other: 1 runs")) << one.output;
  EXPECT_FALSE(has(one.output, "paperlike")) << one.output;
  const Result unknown = runout("status --db " + db.string() + " --study nope");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_TRUE(has(unknown.output, "--study = \"nope\": no such study")) << unknown.output;
  EXPECT_TRUE(has(unknown.output, "studies: other, paperlike")) << unknown.output;
}

TEST_F(DbCli, ShowPrintsCaseAttemptsProvenanceAndMetrics) {
  const Result r = runout("show " + runs[0].id.substr(0, 10) + " --db " + db.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "run " + runs[0].id)) << r.output;
  EXPECT_TRUE(has(r.output, "status: done")) << r.output;
  EXPECT_TRUE(has(r.output, "paperlike #0: fluid=none seed=0 volume_cm3=10000")) << r.output;
  EXPECT_TRUE(has(r.output, "\"aspect_ratio\": 0.2")) << r.output;
  EXPECT_TRUE(has(r.output, "#1 new by ")) << r.output;
  EXPECT_TRUE(has(r.output, ": done")) << r.output;
  EXPECT_TRUE(has(r.output, "git_commit = c0ffee")) << r.output;
  EXPECT_TRUE(has(r.output, "runout_norm")) << r.output;
  EXPECT_TRUE(has(r.output, "1.25")) << r.output;
  EXPECT_TRUE(has(r.output, "settled")) << r.output;
  EXPECT_TRUE(has(r.output, "series: " + std::to_string(20 * kSeriesColumns) + " rows")) << r.output;
}

TEST_F(DbCli, ShowJsonIsOneObjectWithTheRunsRecord) {
  const Result r = runout("show " + runs[2].id + " --db " + db.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["exit_status"], 1);
  EXPECT_EQ(j["case"]["seed"], 2);
  EXPECT_EQ(j["attempts"].size(), 1u);
  EXPECT_EQ(j["attempts"][0]["outcome"], "failed");
  EXPECT_TRUE(has(j["error"].get<std::string>(), "stderr tail line"));

  const nlohmann::json done =
      nlohmann::json::parse(runout("show " + runs[0].id + " --db " + db.string() + " --json").output);
  EXPECT_DOUBLE_EQ(done["metrics"]["runout_norm"]["value"].get<double>(), 1.25);
  EXPECT_EQ(done["metrics"]["stop_reason"]["value"], "settled");
  EXPECT_EQ(done["provenance"]["git_commit"], "c0ffee");
  EXPECT_EQ(done["studies"].size(), 2u);
}

TEST_F(DbCli, ShowOfAnUnknownOrAmbiguousIdIsExitTwo) {
  const Result unknown = runout("show zzzz --db " + db.string());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_TRUE(has(unknown.output, "no run with id \"zzzz\"")) << unknown.output;
  {
    Store store(db, OpenMode::existing);
    RunSpec a = run_spec(20), b = run_spec(21);
    a.id = "feed" + std::string(59, '0') + "a";
    b.id = "feed" + std::string(59, '0') + "b";
    store.register_study(study_record("prefixes"), {a, b});
  }
  const Result ambiguous = runout("show feed --db " + db.string());
  EXPECT_EQ(ambiguous.exit_code, 2) << ambiguous.output;
  EXPECT_TRUE(has(ambiguous.output, "run id prefix \"feed\" matches 2 runs")) << ambiguous.output;
}

}  // namespace
}  // namespace runout::db::testing
