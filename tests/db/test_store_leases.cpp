// Studies and leases: registration is idempotent, and each state of a run can be leased exactly when the
// contract says (db/SCHEMA.md "Status"), with the recorded reason.
#include <gtest/gtest.h>

#include "db_test_support.hpp"

namespace runout::db::testing {
namespace {

constexpr double kLease = 600.0;

class Leases : public ::testing::Test {
 protected:
  Leases() : store(dir / "r.db", OpenMode::create, clock.clock()) {
    for (int i = 0; i < 3; ++i) runs.push_back(run_spec(i));
    store.register_study(study_record("s"), runs);
    policy.current_commit = "c0ffee";
  }
  std::string id(int i) const { return runs.at(i).id; }
  std::string runner(int n) const {
    return this_host() + ":" + std::to_string(::getpid()) + ":" + std::to_string(n);
  }
  void finish(int i, const std::string& commit = "c0ffee") {
    ASSERT_TRUE(store.acquire_lease(id(i), runner(9), kLease, policy).acquired);
    write_run_files(dir / id(i));
    ASSERT_TRUE(store.complete(id(i), runner(9), dir / id(i), run_end(commit)).ingested);
  }
  std::string status(int i) const {
    return effective_status(*store.run(id(i)), policy.current_commit, store.now(), store.host());
  }

  TempDir dir;
  ManualClock clock;
  Store store;
  std::vector<RunSpec> runs;
  LeasePolicy policy;
};

TEST_F(Leases, RegisterStudyIsIdempotent) {
  EXPECT_EQ(store.register_study(study_record("s"), runs), 0);  // the ids are known: nothing new
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM runs"), 3);
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM study_runs"), 3);
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM studies"), 1);
  // A run's status survives re-registration; a second study shares the run rather than copying it.
  finish(0);
  store.register_study(study_record("s"), runs);
  EXPECT_EQ(store.run(id(0))->status, "done");
  EXPECT_EQ(store.register_study(study_record("t"), {runs[0], run_spec(7)}), 1);
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM runs"), 4);
  EXPECT_EQ(store.memberships(id(0)).size(), 2u);
  // Registering a smaller expansion replaces the study's membership, keeps the runs.
  store.register_study(study_record("s"), {runs[1]});
  EXPECT_EQ(store.runs_of_study("s").size(), 1u);
  EXPECT_EQ(store.connection().query_int64("SELECT count(*) FROM runs"), 4);
}

TEST_F(Leases, RegisterStudyRejectsBadRunListsAtomically) {
  EXPECT_THROW(store.register_study(study_record("dup"), {run_spec(5), run_spec(5)}), DbError);
  RunSpec clash = runs[0];
  clash.case_json = R"({"fluid":"water"})";
  EXPECT_THROW(store.register_study(study_record("clash"), {run_spec(6), clash}), DbError);
  EXPECT_FALSE(store.study("dup").has_value());
  EXPECT_FALSE(store.study("clash").has_value());
  EXPECT_FALSE(store.run(run_spec(6).id).has_value()) << "the failed registration must roll back";
}

TEST_F(Leases, RunsOfStudyAreInExpansionOrderWithLabels) {
  const auto rows = store.runs_of_study("s");
  ASSERT_EQ(rows.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rows[i].id, id(i));
    EXPECT_EQ(rows[i].position.value(), i);
    EXPECT_EQ(rows[i].labels_json.value(), runs[i].labels_json);
    EXPECT_EQ(rows[i].status, "pending");
  }
  EXPECT_TRUE(store.runs_of_study("unknown").empty());
}

TEST_F(Leases, PendingIsLeasedOnceAsNew) {
  const LeaseResult first = store.acquire_lease(id(0), runner(1), kLease, policy);
  EXPECT_TRUE(first.acquired);
  EXPECT_EQ(first.decision.reason, "new");
  EXPECT_EQ(first.attempt, 1);
  const LeaseResult second = store.acquire_lease(id(0), runner(2), kLease, policy);
  EXPECT_FALSE(second.acquired);
  EXPECT_EQ(second.decision.action, Action::wait);
  const RunRow row = *store.run(id(0));
  EXPECT_EQ(row.status, "running");
  EXPECT_EQ(row.lease_holder.value(), runner(1));
  EXPECT_DOUBLE_EQ(row.lease_expires.value(), store.now() + kLease);
  const auto attempts = store.attempts(id(0));
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].reason, "new");
  EXPECT_FALSE(attempts[0].outcome.has_value());
}

TEST_F(Leases, FailedIsLeasedAgainAsFailedRerun) {
  ASSERT_TRUE(store.acquire_lease(id(0), runner(1), kLease, policy).acquired);
  ASSERT_TRUE(store.fail(id(0), runner(1), {{"c0ffee", false, "0.1.0", ""}, 1, 3.0}, "boom\nstderr tail"));
  EXPECT_EQ(store.run(id(0))->status, "failed");
  EXPECT_EQ(store.run(id(0))->exit_status.value(), 1);
  const LeaseResult again = store.acquire_lease(id(0), runner(2), kLease, policy);
  EXPECT_TRUE(again.acquired);
  EXPECT_EQ(again.decision.reason, "failed-rerun");
  EXPECT_EQ(again.attempt, 2);
  EXPECT_EQ(store.attempts(id(0))[0].outcome.value(), "failed");
}

TEST_F(Leases, ExpiredLeaseIsInterruptedAndTheOldHolderLosesIt) {
  ASSERT_TRUE(store.acquire_lease(id(0), runner(1), kLease, policy).acquired);
  clock.advance(kLease / 2);
  EXPECT_TRUE(store.renew_lease(id(0), runner(1), kLease));
  clock.advance(kLease * 0.9);  // still inside the renewed lease
  EXPECT_EQ(status(0), "running");
  EXPECT_FALSE(store.acquire_lease(id(0), runner(2), kLease, policy).acquired);
  clock.advance(kLease);  // the holder stopped renewing
  EXPECT_EQ(status(0), "interrupted");
  const LeaseResult taken = store.acquire_lease(id(0), runner(2), kLease, policy);
  EXPECT_TRUE(taken.acquired);
  EXPECT_EQ(taken.decision.reason, "interrupted-rerun");
  EXPECT_EQ(store.attempts(id(0))[0].outcome.value(), "interrupted");
  // The old holder comes back: its renewal and its results are refused, nothing changes.
  EXPECT_FALSE(store.renew_lease(id(0), runner(1), kLease));
  write_run_files(dir / "late");
  const CompleteResult late = store.complete(id(0), runner(1), dir / "late", run_end());
  EXPECT_FALSE(late.ingested);
  EXPECT_NE(late.error.find("lease"), std::string::npos) << late.error;
  EXPECT_EQ(store.metrics(id(0)).size(), 0u);
  EXPECT_FALSE(store.fail(id(0), runner(1), run_end(), "late failure"));
  EXPECT_EQ(store.run(id(0))->lease_holder.value(), runner(2));
}

TEST_F(Leases, DeadOwnerOnThisHostIsInterruptedBeforeItsLeaseEnds) {
  const std::string dead_runner = this_host() + ":" + std::to_string(dead_pid()) + ":0";
  ASSERT_TRUE(store.acquire_lease(id(0), dead_runner, 1e6, policy).acquired);
  EXPECT_EQ(status(0), "interrupted");
  const LeaseResult taken = store.acquire_lease(id(0), runner(2), kLease, policy);
  EXPECT_TRUE(taken.acquired);
  EXPECT_EQ(taken.decision.reason, "interrupted-rerun");
}

TEST_F(Leases, LiveOwnerOrAnotherHostsOwnerKeepsItsLease) {
  ASSERT_TRUE(store.acquire_lease(id(0), runner(1), 1e6, policy).acquired);  // this process: alive
  EXPECT_EQ(status(0), "running");
  EXPECT_FALSE(store.acquire_lease(id(0), runner(2), kLease, policy).acquired);
  // A dead pid on another host proves nothing here: only the lease decides.
  const std::string elsewhere = "another-host.example:" + std::to_string(dead_pid()) + ":0";
  ASSERT_TRUE(store.acquire_lease(id(1), elsewhere, kLease, policy).acquired);
  EXPECT_FALSE(store.acquire_lease(id(1), runner(2), kLease, policy).acquired);
  clock.advance(kLease + 1);
  EXPECT_TRUE(store.acquire_lease(id(1), runner(2), kLease, policy).acquired);
}

TEST_F(Leases, StaleIsKeptUnlessRerunStale) {
  finish(0, "0ld0ld");
  EXPECT_EQ(status(0), "stale");
  const LeaseResult kept = store.acquire_lease(id(0), runner(1), kLease, policy);
  EXPECT_FALSE(kept.acquired);
  EXPECT_EQ(kept.decision.action, Action::skip);
  EXPECT_NE(kept.decision.reason.find("--rerun-stale"), std::string::npos) << kept.decision.reason;
  LeasePolicy rerun = policy;
  rerun.rerun_stale = true;
  const LeaseResult taken = store.acquire_lease(id(0), runner(1), kLease, rerun);
  EXPECT_TRUE(taken.acquired);
  EXPECT_EQ(taken.decision.reason, "stale-rerun");
  EXPECT_EQ(store.metrics(id(0)).size(), static_cast<std::size_t>(kSampleMetrics)) << "kept while rerunning";
}

// A run that records its simulation-code fingerprint is stale only when the simulation code changed: a
// commit that touched docs or tests keeps it done (cmake/git_version.cmake says what the fingerprint covers).
TEST_F(Leases, StalenessFollowsTheSimulationCodeWhenTheRunRecordsOne) {
  finish(0, "0ld0ld");
  store.connection().exec(
      "UPDATE runs SET provenance_json = "
      "'{\"git_commit\":\"0ld0ld\",\"simulation_code\":\"5afe\"}' WHERE id = '" +
      id(0) + "'");
  const RunRow fingerprinted = *store.run(id(0));
  EXPECT_EQ(simulation_code_of(fingerprinted), std::optional<std::string>("5afe"));
  EXPECT_FALSE(is_stale(fingerprinted, "c0ffee", "5afe")) << "another commit, the same simulation code";
  EXPECT_TRUE(is_stale(fingerprinted, "c0ffee", "beef"));
  EXPECT_TRUE(is_stale(fingerprinted, "c0ffee", "")) << "a build without a fingerprint compares commits";
  EXPECT_FALSE(is_stale(fingerprinted, "0ld0ld", ""));

  LeasePolicy same = policy;
  same.current_simulation_code = "5afe";
  same.rerun_stale = true;
  const LeaseResult kept = store.acquire_lease(id(0), runner(1), kLease, same);
  EXPECT_FALSE(kept.acquired);
  EXPECT_EQ(kept.decision.reason, "done");

  LeasePolicy changed = policy;
  changed.current_simulation_code = "beef";
  const LeaseResult stale = store.acquire_lease(id(0), runner(1), kLease, changed);
  EXPECT_FALSE(stale.acquired);
  EXPECT_EQ(stale.decision.status, "stale");
  EXPECT_NE(stale.decision.reason.find("simulation code 5afe"), std::string::npos) << stale.decision.reason;

  // A run from before fingerprints (its provenance has none) keeps the commit rule.
  finish(1, "0ld0ld");
  EXPECT_EQ(simulation_code_of(*store.run(id(1))), std::nullopt);
  EXPECT_TRUE(is_stale(*store.run(id(1)), "c0ffee", "5afe"));
  finish(2);
  EXPECT_FALSE(is_stale(*store.run(id(2)), "c0ffee", "5afe"));
  EXPECT_FALSE(is_stale(*store.run(id(2)), "", "")) << "unknown code: nothing is stale";
}

TEST_F(Leases, DoneByTheCurrentCodeIsSkippedEvenWithRerunStale) {
  finish(0);
  LeasePolicy rerun = policy;
  rerun.rerun_stale = true;
  const LeaseResult skip = store.acquire_lease(id(0), runner(1), kLease, rerun);
  EXPECT_FALSE(skip.acquired);
  EXPECT_EQ(skip.decision.reason, "done");
}

TEST_F(Leases, NotAvailableCanBeLeasedWhenTheCapabilityExists) {
  LeasePolicy lacking = policy;
  lacking.available = false;
  const LeaseResult refused = store.acquire_lease(id(0), runner(1), kLease, lacking);
  EXPECT_FALSE(refused.acquired);
  EXPECT_EQ(refused.decision.action, Action::not_available);
  ASSERT_TRUE(store.set_not_available(id(0), "fluid \"water\": the LBM coupling is not in this build"));
  EXPECT_EQ(status(0), "not_available");
  EXPECT_EQ(store.acquire_lease(id(0), runner(1), kLease, lacking).decision.action, Action::not_available);
  const LeaseResult now_available = store.acquire_lease(id(0), runner(1), kLease, policy);
  EXPECT_TRUE(now_available.acquired);
  EXPECT_EQ(now_available.decision.reason, "available-now");
  // A running or done run is never turned into not_available.
  EXPECT_FALSE(store.set_not_available(id(0), "x"));
  finish(1);
  EXPECT_FALSE(store.set_not_available(id(1), "x"));
  EXPECT_EQ(store.run(id(1))->status, "done");
}

TEST_F(Leases, ReleaseMakesTheRunInterruptedAndLeasableAgain) {
  ASSERT_TRUE(store.acquire_lease(id(0), runner(1), kLease, policy).acquired);
  EXPECT_FALSE(store.release(id(0), runner(2))) << "only the holder releases";
  ASSERT_TRUE(store.release(id(0), runner(1)));
  EXPECT_EQ(status(0), "interrupted");
  EXPECT_EQ(store.attempts(id(0))[0].outcome.value(), "interrupted");
  const LeaseResult again = store.acquire_lease(id(0), runner(2), kLease, policy);
  EXPECT_TRUE(again.acquired);
  EXPECT_EQ(again.decision.reason, "interrupted-rerun");
}

// The Slurm executor (campaigns/slurm.hpp): the submitter hands its lease to the array task, whose name then
// holds the lease and is the open attempt's runner; the task's lease is found by its prefix, completes the
// run in one attempt, and only its holder can hand a lease over.
TEST_F(Leases, HandOverPassesTheLeaseAndNamesTheNewHolderInTheAttempt) {
  ASSERT_TRUE(store.acquire_lease(id(0), runner(1), 60.0, policy).acquired);
  EXPECT_FALSE(store.hand_over(id(0), runner(2), "slurm:7_0", kLease)) << "not the holder";
  ASSERT_TRUE(store.hand_over(id(0), runner(1), "slurm:7_0", kLease));
  const RunRow row = *store.run(id(0));
  EXPECT_EQ(row.lease_holder.value_or(""), "slurm:7_0");
  EXPECT_DOUBLE_EQ(row.lease_expires.value_or(0.0), store.now() + kLease);
  EXPECT_EQ(row.attempts, 1);
  ASSERT_EQ(store.attempts(id(0)).size(), 1u);
  EXPECT_EQ(store.attempts(id(0))[0].runner, "slurm:7_0");
  EXPECT_FALSE(store.renew_lease(id(0), runner(1), 60.0)) << "the submitter no longer holds it";

  ASSERT_TRUE(store.acquire_lease(id(1), runner(1), 60.0, policy).acquired);  // not handed over
  const std::vector<RunRow> held = store.runs_leased_to("slurm:");
  ASSERT_EQ(held.size(), 1u);
  EXPECT_EQ(held[0].id, id(0));
  EXPECT_TRUE(store.runs_leased_to("slurm:7_1").empty());
  EXPECT_TRUE(store.runs_leased_to("slurm_").empty()) << "the prefix is literal (no LIKE wildcard)";

  // A released task's run (its lease ends at the release) is no longer held by it: collected once.
  ASSERT_TRUE(store.hand_over(id(1), runner(1), "slurm:7_1", kLease));
  ASSERT_TRUE(store.release(id(1), "slurm:7_1"));
  clock.advance(1.0);
  EXPECT_EQ(store.runs_leased_to("slurm:").size(), 1u);

  write_run_files(dir / id(0));
  ASSERT_TRUE(store.complete(id(0), "slurm:7_0", dir / id(0), run_end("c0ffee")).ingested);
  EXPECT_TRUE(store.runs_leased_to("slurm:").empty());
  EXPECT_EQ(store.attempts(id(0))[0].outcome.value_or(""), "done");
}

TEST_F(Leases, FindRunByUniquePrefix) {
  RunSpec a = run_spec(20), b = run_spec(21);
  a.id = "feed" + std::string(59, '0') + "a";
  b.id = "feed" + std::string(59, '0') + "b";
  store.register_study(study_record("p"), {a, b});
  EXPECT_EQ(store.find_run(id(1)).run->id, id(1));
  EXPECT_EQ(store.find_run(id(1).substr(0, 12)).run->id, id(1));
  const Store::Lookup both = store.find_run("feed");
  EXPECT_EQ(both.matches, 2);
  EXPECT_FALSE(both.run.has_value()) << "an ambiguous prefix names no run";
  EXPECT_EQ(store.find_run(a.id.substr(0, 63) + "b").run->id, b.id);
  EXPECT_EQ(store.find_run("zzz").matches, 0);
  EXPECT_EQ(store.find_run("%").matches, 0) << "a prefix is text, not a LIKE pattern";
}

}  // namespace
}  // namespace runout::db::testing
