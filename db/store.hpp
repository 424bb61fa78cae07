// The results database as the runner, `runout status|show` and the tests use it (schema and semantics:
// db/SCHEMA.md). A runner holds each run it executes by a lease in the database (renewed while the run goes
// on, lapsing when the runner dies), so several runners may share one database: every state change is a
// compare-and-set inside a BEGIN IMMEDIATE transaction, and a finished run is ingested in one transaction
// only while its lease is still held.
//
// Time is the store's clock (unix seconds, double), injectable so that tests control lease expiry. Leases are
// compared with the wall clock of whoever reads them, so runners on several hosts need synchronised clocks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/run_files.hpp"
#include "db/sqlite.hpp"

namespace runout::db {

using Clock = std::function<double()>;  // unix seconds
double unix_now();
/// UTC ISO 8601 to the second, e.g. 2026-12-13T21:55:43Z.
std::string utc_iso8601(double unix_seconds);
std::string this_host();
/// "host:pid:start_unix": the id a runner process records as a run's lease holder (column runs.claimed_by).
std::string make_runner_id(double start_unix);

struct StudyRecord {
  std::string name;
  std::string description;
  std::string definition_json;  // the study file as read (canonical JSON)
  std::string definition_sha256;
};

struct RunSpec {
  std::string id;           // SHA-256 hex of the canonical resolved case
  std::string case_json;    // the canonical resolved case
  std::string labels_json;  // the varied values of this run within the study
};

/// A study name that the database holds with another definition (definition_sha256), registered again
/// without asking to replace it: the message names both hashes and the ways out (exit 2 in the CLI).
class StudyConflict : public DbError {
 public:
  using DbError::DbError;
};

struct StudyRow {
  std::string name, description, definition_json, definition_sha256, registered_at, updated_at;
  std::int64_t runs = 0;
};

struct RunRow {
  std::string id, case_json, status;
  std::optional<std::string> lease_holder;  // runner id while running (column claimed_by)
  std::optional<double> lease_expires;
  std::int64_t attempts = 0;
  std::optional<std::string> code_commit;
  std::optional<bool> code_dirty;
  std::optional<std::string> runout_version;
  std::optional<std::int64_t> exit_status;
  std::optional<std::string> error, started_at, finished_at;
  std::optional<double> wall_s;
  std::optional<std::string> provenance_json, run_dir;
  // Set when the row was read through a study (runs_of_study):
  std::optional<std::int64_t> position;
  std::optional<std::string> labels_json;
};

struct AttemptRow {
  std::int64_t attempt = 0;
  std::string runner, reason, started_at;
  std::optional<std::string> finished_at, outcome;
};

struct MetricRow {
  std::string name;
  std::optional<double> value;
  std::optional<std::string> text_value;
  std::string unit, description;
};

struct Membership {
  std::string study;
  std::int64_t position = 0;
  std::string labels_json;
};

/// What the caller (a runner, or `runout plan`) brings to the decision whether a run is leased and run.
struct LeasePolicy {
  std::string current_commit;  // the code that would run it (see is_stale)
  bool rerun_stale = false;    // --rerun-stale
  bool available = true;       // this build can run the case (false: it needs a capability the build lacks)
  std::string current_simulation_code;  // this build's simulation-code fingerprint ("" = unknown)
};

/// The simulation-code fingerprint a done run was made by: its provenance's "simulation_code", if any (runs
/// done before fingerprints existed have none).
std::optional<std::string> simulation_code_of(const RunRow& run);

/// A done run is stale when other simulation code made it: its fingerprint differs from this build's. A run
/// without a fingerprint, or a build without one, is compared by commit (a done run by another commit is
/// stale). An empty current commit and fingerprint mean "unknown": nothing is stale.
bool is_stale(const RunRow& run, const std::string& current_commit,
              const std::string& current_simulation_code);

/// What the database holds for a run, as shown to people: the stored status refined by time and code.
/// done | stale | failed | running | interrupted | pending | not_available.
std::string effective_status(const RunRow& run, const std::string& current_commit, double now,
                             const std::string& host, const std::string& current_simulation_code = "");

/// Whether a 'running' row's lease has lapsed: it expired, or its holder is a process on this host that no
/// longer exists (kill(pid, 0) fails with ESRCH; the lease counts as expired at once). A pid reused by
/// another process only delays the takeover until the lease expires.
bool lease_expired(const RunRow& run, double now, const std::string& host);

enum class Action { run, skip, wait, not_available };
struct Decision {
  Action action = Action::skip;
  /// For Action::run, the attempt reason: new | failed-rerun | interrupted-rerun | stale-rerun |
  /// available-now. Otherwise why not, in words (e.g. "done", "stale (commit abc), kept: --rerun-stale reruns
  /// it").
  std::string reason;
  std::string status;  // effective_status()
};
/// The one rule of what happens to a run (used by acquire_lease and by `runout plan`).
Decision decide(const RunRow& run, const LeasePolicy& policy, double now, const std::string& host);

struct CodeVersion {
  std::string commit;
  bool dirty = false;
  std::string runout_version;
  std::string simulation_code;  // the simulation-code fingerprint (cmake/git_version.cmake)
};

/// What the runner measured about a finished child.
struct RunEnd {
  CodeVersion code;
  int exit_status = 0;  // the child's exit code, or 128 + signal
  double wall_s = 0.0;
};

struct LeaseResult {
  bool acquired = false;  // the caller holds the run's lease now
  Decision decision;      // why (the attempt reason when acquired)
  std::int64_t attempt = 0;
};

struct CompleteResult {
  bool ingested = false;
  std::string error;  // why not: the files were malformed (the run is now failed) or the lease was lost
};

class Store {
 public:
  /// OpenMode::create creates and migrates; existing migrates an existing file; readonly requires the
  /// current schema. An unusable path is a DbError and nothing is created.
  Store(const std::filesystem::path& path, OpenMode mode, Clock clock = unix_now);

  // ---- Studies ----
  /// Upserts the study and its runs in one transaction: new run ids are inserted as pending, existing runs
  /// keep their status and results; the study's study_runs rows are replaced by `runs` (in this order).
  /// Returns how many run ids were new. A study of this name with another definition_sha256 is a
  /// StudyConflict (nothing changed) unless `replace_definition`; `runs_left`, when given, receives how many
  /// runs were members before and are not now (their rows and results stay).
  int register_study(const StudyRecord& study, const std::vector<RunSpec>& runs,
                     bool replace_definition = false, std::int64_t* runs_left = nullptr);
  std::vector<StudyRow> studies() const;
  std::optional<StudyRow> study(const std::string& name) const;
  /// The study's runs in expansion order (position and labels set); empty for an unknown study.
  std::vector<RunRow> runs_of_study(const std::string& name) const;

  // ---- Runs ----
  std::optional<RunRow> run(const std::string& id) const;
  /// A run by its full id or a unique prefix; `matches` counts the candidates (0: none, >1: ambiguous).
  struct Lookup {
    std::optional<RunRow> run;
    int matches = 0;
  };
  Lookup find_run(const std::string& id_or_prefix) const;
  std::vector<AttemptRow> attempts(const std::string& run_id) const;
  std::vector<MetricRow> metrics(const std::string& run_id) const;
  std::vector<Membership> memberships(const std::string& run_id) const;
  std::int64_t series_rows(const std::string& run_id) const;
  std::int64_t profile_rows(const std::string& run_id) const;

  // ---- Leases (compare-and-set) ----
  /// Leases the run to `runner_id` for `lease_s` seconds if decide() says run; records an attempt with the
  /// reason. An open attempt of a dead previous owner is closed as interrupted.
  LeaseResult acquire_lease(const std::string& run_id, const std::string& runner_id, double lease_s,
                            const LeasePolicy& policy);
  /// Extends the lease; false when the lease was lost (the run was taken over or finished by another).
  bool renew_lease(const std::string& run_id, const std::string& runner_id, double lease_s);
  /// Parses the run directory's files, then in ONE transaction, only while `runner_id` holds the lease,
  /// replaces the run's metrics, series and profiles and sets it done with its provenance. Malformed or
  /// missing files: the run is marked failed with the reason instead. A lost lease changes nothing.
  CompleteResult complete(const std::string& run_id, const std::string& runner_id,
                          const std::filesystem::path& run_dir, const RunEnd& end);
  /// Marks the leased run failed; false (nothing changed) when the lease was lost. Results of an earlier
  /// successful attempt, if any, are kept (their commit is in provenance_json).
  bool fail(const std::string& run_id, const std::string& runner_id, const RunEnd& end,
            const std::string& error, const std::string& run_dir = "");
  /// Passes the lease from `from_runner` to `to_runner` for `lease_s` seconds, and names the new holder in
  /// the open attempt's runner column (a Slurm task, "slurm:JOB_INDEX": its job id and array index are the
  /// attempt's provenance). False (nothing changed) when `from_runner` does not hold the lease.
  bool hand_over(const std::string& run_id, const std::string& from_runner, const std::string& to_runner,
                 double lease_s);
  /// The runs whose unexpired lease is held by a holder starting with `prefix` (e.g. every run held by a
  /// Slurm task), by id; a released lease (expired at its release) is not held.
  std::vector<RunRow> runs_leased_to(const std::string& prefix) const;
  /// A graceful interrupt: the lease ends now, so the run is interrupted and can be leased again; the
  /// attempt's outcome is interrupted. False when the lease was lost.
  bool release(const std::string& run_id, const std::string& runner_id);
  /// The case needs something this build lacks: status not_available with the reason (from pending, failed
  /// or not_available; a running or done run is left alone). False when nothing changed.
  bool set_not_available(const std::string& run_id, const std::string& reason);

  /// "ok", or SQLite's integrity_check and foreign_key_check messages joined by newlines.
  std::string integrity_check() const;

  double now() const { return clock_(); }
  const std::string& host() const { return host_; }
  Connection& connection() { return connection_; }
  const Connection& connection() const { return connection_; }

  /// Replaces the run's metrics, series and profiles by `files`. Only inside the caller's transaction
  /// (complete() and db/exchange.cpp's import hold one); it changes nothing else about the run.
  void ingest(const std::string& run_id, const RunFiles& files);

 private:
  std::optional<RunRow> read_run(const std::string& id) const;
  Connection connection_;
  Clock clock_;
  std::string host_;
};

}  // namespace runout::db
