// Ingest of a finished run's files: the right rows with the right values, in one transaction, only by the
// lease holder; malformed or missing files make the run failed with the reason and leave no partial rows.
#include <gtest/gtest.h>

#include <map>

#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"
#include "db_test_support.hpp"

namespace runout::db::testing {
namespace {

constexpr double kLease = 600.0;

class Ingest : public ::testing::Test {
 protected:
  Ingest() : store(dir / "r.db", OpenMode::create, clock.clock()), spec(run_spec(1)) {
    store.register_study(study_record("s"), {spec});
    policy.current_commit = "c0ffee";
    lease();
  }
  void lease() { ASSERT_TRUE(store.acquire_lease(spec.id, runner, kLease, policy).acquired); }
  std::int64_t count(const std::string& table) const {
    Statement s = store.connection().prepare("SELECT count(*) FROM " + table + " WHERE run_id = ?");
    s.bind(1, spec.id).step();
    return s.column_int64(0);
  }
  /// Writes good files, breaks one, completes: the run must end failed, with `reason_part` in its error.
  void expect_failed_without_rows(const std::string& reason_part) {
    const CompleteResult r = store.complete(spec.id, runner, run_dir, run_end());
    EXPECT_FALSE(r.ingested);
    EXPECT_NE(r.error.find(reason_part), std::string::npos) << r.error;
    const RunRow row = *store.run(spec.id);
    EXPECT_EQ(row.status, "failed");
    EXPECT_NE(row.error.value_or("").find(reason_part), std::string::npos) << row.error.value_or("");
    EXPECT_FALSE(row.lease_holder.has_value());
    for (const char* table : {"metrics", "series", "profiles", "grain_snapshot_sets", "fluid_snapshot_grids"})
      EXPECT_EQ(count(table), 0) << table;
    EXPECT_EQ(store.attempts(spec.id).back().outcome.value(), "failed");
    EXPECT_EQ(store.integrity_check(), "ok");
  }

  TempDir dir;
  ManualClock clock;
  Store store;
  RunSpec spec;
  LeasePolicy policy;
  const std::string runner = this_host() + ":" + std::to_string(::getpid()) + ":1";
  const fs::path run_dir = dir / "run";
};

TEST_F(Ingest, SampleRunGivesTheRightRows) {
  write_run_files(run_dir, 20, 1.25);
  const CompleteResult r = store.complete(spec.id, runner, run_dir, {{"c0ffee", true, "0.1.0", ""}, 0, 12.5});
  ASSERT_TRUE(r.ingested) << r.error;

  const RunRow row = *store.run(spec.id);
  EXPECT_EQ(row.status, "done");
  EXPECT_FALSE(row.lease_holder.has_value());
  EXPECT_FALSE(row.lease_expires.has_value());
  EXPECT_EQ(row.code_commit.value(), "c0ffee");
  EXPECT_TRUE(row.code_dirty.value());
  EXPECT_EQ(row.exit_status.value(), 0);
  EXPECT_DOUBLE_EQ(row.wall_s.value(), 12.5);
  EXPECT_EQ(row.run_dir.value(), run_dir.string());
  EXPECT_NE(row.provenance_json.value().find("\"git_commit\":\"c0ffee\""), std::string::npos);
  EXPECT_EQ(store.attempts(spec.id).back().outcome.value(), "done");

  const auto metrics = store.metrics(spec.id);
  ASSERT_EQ(metrics.size(), static_cast<std::size_t>(kSampleMetrics));
  std::map<std::string, MetricRow> by_name;
  for (const auto& m : metrics) by_name[m.name] = m;
  EXPECT_DOUBLE_EQ(by_name["runout_norm"].value.value(), 1.25);
  EXPECT_EQ(by_name["runout_norm"].unit, "1");
  EXPECT_EQ(by_name["preparation_converged"].value.value(), 1.0);  // a boolean as 0/1
  EXPECT_EQ(by_name["stop_reason"].text_value.value(), "settled");
  EXPECT_FALSE(by_name["stop_reason"].value.has_value());
  EXPECT_FALSE(by_name["aoa_min_deg"].value.has_value());  // JSON null: not evaluable
  EXPECT_EQ(by_name["tau_c"].unit, "s");

  EXPECT_EQ(count("series"), 20 * kSeriesColumns);
  EXPECT_EQ(count("profiles"), kSampleProfilePoints);
  Statement ke = store.connection().prepare(
      "SELECT t_tau_c, value FROM series WHERE run_id = ? AND name = 'ke_norm' ORDER BY t_tau_c");
  ke.bind(1, spec.id);
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(ke.step());
    EXPECT_NEAR(ke.column_double(0), 0.1 * k, 1e-12);
    EXPECT_NEAR(ke.column_double(1), sample_ke_norm(k), 1e-11);  // 12 significant digits written
  }
  EXPECT_FALSE(ke.step());
  EXPECT_EQ(store.connection().query_int64(
                "SELECT count(*) FROM profiles WHERE from_final_state = 1 AND t_tau_c = 4"),
            5);
}

TEST_F(Ingest, ARerunReplacesTheRowsOfThePreviousResult) {
  write_run_files(run_dir, 20, 1.25);
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end("0ld")).ingested);
  LeasePolicy rerun = policy;
  rerun.rerun_stale = true;
  ASSERT_TRUE(store.acquire_lease(spec.id, runner, kLease, rerun).acquired);
  write_run_files(run_dir, 7, 2.5);
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end()).ingested);
  EXPECT_EQ(count("series"), 7 * kSeriesColumns);
  EXPECT_EQ(count("metrics"), kSampleMetrics);
  Statement s =
      store.connection().prepare("SELECT value FROM metrics WHERE run_id = ? AND name = 'runout_norm'");
  s.bind(1, spec.id).step();
  EXPECT_DOUBLE_EQ(s.column_double(0), 2.5);
  EXPECT_EQ(store.run(spec.id)->attempts, 2);
}

TEST_F(Ingest, NewSeriesColumnsAreIngestedGenerically) {
  write_run_files(run_dir, 3);
  write_text(run_dir / "series.csv", "t_tau_c,froude,ke_norm_buoyant\n0,0.5,0.1\n1,0.25,0.05\n");
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end()).ingested);
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM series WHERE name = 'froude'"), 2);
}

TEST_F(Ingest, SnapshotFilesAreIngestedAndARunWithoutThemHasNone) {
  write_run_files(run_dir);
  write_text(
      run_dir / "snapshots" / "grains_t003.000.csv",
      "t_tau_c,grain,x_m,y_m,r_m,speed_m_s\n3,1,0.01,0.002,0.0007,0.05\n3,2,0.012,0.002,0.0009,0.04\n");
  write_text(run_dir / "snapshots" / "grains_t000.000.csv",
             "t_tau_c,grain,x_m,y_m,r_m,speed_m_s\n0,1,0.01,0.002,0.0007,0\n");
  write_text(run_dir / "snapshots" / "fluid_t003.000.csv",
             "t_tau_c,x_m,y_m,ux_m_s,uy_m_s,fluid_fraction\n3,0.0008,0.0008,0.01,-0.02,0.75\n"
             "3,0.0024,0.0008,0.0,0.0,0\n");
  write_text(run_dir / "snapshots" / "notes.txt", "not a snapshot");
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end()).ingested);
  EXPECT_EQ(count("grain_snapshot_sets"), 2);   // one row per snapshot time
  EXPECT_EQ(count("fluid_snapshot_grids"), 1);  // one row per snapshot time
  const std::vector<GrainSnapshotSet> grains = load_grain_snapshots(store.connection(), spec.id);
  ASSERT_EQ(grains.size(), 2u);
  EXPECT_EQ(grains[0].t_tau_c, 0.0);
  EXPECT_EQ(grains[1].t_tau_c, 3.0);
  ASSERT_EQ(grains[1].grain, (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(grains[1].x_m[1], 0.012f);  // float32: the nearest float to the file's value
  EXPECT_EQ(grains[1].r_m[1], 0.0009f);
  EXPECT_EQ(grains[1].speed_m_s[1], 0.04f);
  const std::vector<FluidSnapshotGrid> fluid = load_fluid_snapshots(store.connection(), spec.id);
  ASSERT_EQ(fluid.size(), 1u);
  EXPECT_EQ(fluid[0].t_tau_c, 3.0);
  EXPECT_EQ(fluid[0].nx, 2);
  EXPECT_EQ(fluid[0].ny, 1);
  EXPECT_DOUBLE_EQ(fluid[0].x0_m, 0.0008);
  EXPECT_DOUBLE_EQ(fluid[0].dx_m, 0.0016);
  EXPECT_EQ(fluid[0].uy_m_s[0], -0.02f);  // float32: the nearest float to the file's value
  EXPECT_EQ(fluid[0].fluid_fraction[0], 0.75f);
  EXPECT_EQ(fluid[0].fluid_fraction[1], 0.0f);

  // A rerun without snapshots (an older code's files) replaces them by none.
  LeasePolicy rerun = policy;
  rerun.rerun_stale = true;
  store.connection().exec("UPDATE runs SET code_commit = '0ld' WHERE id = '" + spec.id + "'");
  ASSERT_TRUE(store.acquire_lease(spec.id, runner, kLease, rerun).acquired);
  fs::remove_all(run_dir / "snapshots");
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end()).ingested);
  EXPECT_EQ(count("grain_snapshot_sets"), 0);
  EXPECT_EQ(count("fluid_snapshot_grids"), 0);
}

TEST_F(Ingest, MalformedSnapshotFailsTheRunNamingFileAndLine) {
  write_run_files(run_dir);
  write_text(run_dir / "snapshots" / "fluid_t001.000.csv",
             "t_tau_c,x_m,y_m,ux_m_s,uy_m_s,fluid_fraction\n1,0.1,0.1,0,0,1.5\n");
  expect_failed_without_rows("fluid_t001.000.csv line 2 column fluid_fraction");
}

// One row per run and time: two files with blocks of one time would be two rows of one key.
TEST_F(Ingest, TwoFluidSnapshotFilesOfOneTimeFailTheRun) {
  write_run_files(run_dir);
  const std::string blocks = "t_tau_c,x_m,y_m,ux_m_s,uy_m_s,fluid_fraction\n1,0.1,0.1,0,0,1\n";
  write_text(run_dir / "snapshots" / "fluid_t001.000.csv", blocks);
  write_text(run_dir / "snapshots" / "fluid_t1.csv", blocks);
  expect_failed_without_rows("fluid_t1.csv: a second fluid snapshot at t_tau_c 1");
}

TEST_F(Ingest, SnapshotGrainTwiceAtOneTimeFailsTheRun) {
  write_run_files(run_dir);
  write_text(run_dir / "snapshots" / "grains_t001.000.csv",
             "t_tau_c,grain,x_m,y_m,r_m,speed_m_s\n1,4,0.1,0.1,0.001,0\n1,4,0.2,0.1,0.001,0\n");
  expect_failed_without_rows("grains_t001.000.csv line 3: grain 4 appears twice");
}

TEST_F(Ingest, OnlyTheLeaseHolderCompletes) {
  write_run_files(run_dir);
  const CompleteResult r = store.complete(spec.id, "intruder:1:1", run_dir, run_end());
  EXPECT_FALSE(r.ingested);
  EXPECT_EQ(store.run(spec.id)->status, "running");
  EXPECT_EQ(count("metrics"), 0);
}

TEST_F(Ingest, MalformedMetricsJsonFailsTheRunWithoutPartialRows) {
  write_run_files(run_dir);
  write_text(run_dir / "metrics.json", R"({"runout_norm": {"value": 1.2, "unit": "1", "descr)");
  expect_failed_without_rows("metrics.json: not valid JSON");
}

TEST_F(Ingest, MetricWithoutUnitFailsTheRunNamingTheKey) {
  write_run_files(run_dir);
  write_text(run_dir / "metrics.json", R"({"runout_norm": {"value": 1.2, "description": "d"}})");
  expect_failed_without_rows("\"runout_norm\".unit: missing");
}

TEST_F(Ingest, BadSeriesNumberFailsTheRunNamingLineAndColumn) {
  write_run_files(run_dir);
  write_text(run_dir / "series.csv", "t_tau_c,ke_norm\n0,0.1\n0.1,fast\n");
  expect_failed_without_rows("series.csv line 3 column ke_norm: \"fast\" is not a number");
}

TEST_F(Ingest, NonFiniteSeriesValueFailsTheRun) {
  write_run_files(run_dir);
  write_text(run_dir / "series.csv", "t_tau_c,ke_norm\n0,nan\n");
  expect_failed_without_rows("is not a finite number");
}

TEST_F(Ingest, RaggedProfilesFailTheRun) {
  write_run_files(run_dir);
  write_text(run_dir / "profiles.csv", "t_tau_c,from_final_state,x_m,h_m\n3,0,0.1\n");
  expect_failed_without_rows("profiles.csv line 2: 3 fields, the header has 4");
}

TEST_F(Ingest, MissingFileFailsTheRun) {
  write_run_files(run_dir);
  fs::remove(run_dir / "provenance.json");
  expect_failed_without_rows("provenance.json: missing");
}

TEST_F(Ingest, RunDirectoryDeletedUnderTheRunnerFailsTheRun) {
  write_run_files(run_dir);
  fs::remove_all(run_dir);
  expect_failed_without_rows("run directory " + run_dir.string() + " does not exist");
}

TEST_F(Ingest, MalformedFilesOfAStaleRerunKeepNoHalfOfTheNewResult) {
  write_run_files(run_dir, 20);
  ASSERT_TRUE(store.complete(spec.id, runner, run_dir, run_end("0ld")).ingested);
  LeasePolicy rerun = policy;
  rerun.rerun_stale = true;
  ASSERT_TRUE(store.acquire_lease(spec.id, runner, kLease, rerun).acquired);
  write_run_files(run_dir, 5);
  write_text(run_dir / "profiles.csv", "t_tau_c,x_m\n");
  EXPECT_FALSE(store.complete(spec.id, runner, run_dir, run_end()).ingested);
  // The earlier result stays whole (20 samples), not mixed with the new one (5).
  EXPECT_EQ(count("series"), 20 * kSeriesColumns);
  EXPECT_EQ(store.run(spec.id)->status, "failed");
}

}  // namespace
}  // namespace runout::db::testing
