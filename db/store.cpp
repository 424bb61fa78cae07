#include "db/store.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"
#include "db/migrate.hpp"
#include "db/study_name.hpp"

namespace runout::db {

namespace fs = std::filesystem;

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string utc_iso8601(double unix_seconds) {
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_seconds));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string this_host() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown-host";
  return buf;
}

std::string make_runner_id(double start_unix) {
  return this_host() + ":" + std::to_string(::getpid()) + ":" +
         std::to_string(static_cast<long long>(std::floor(start_unix)));
}

// ---- The lease rule ------------------------------------------------------------------------------------

namespace {

/// The (host, pid) of a runner id "host:pid:start_unix"; pid 0 when it does not parse.
std::pair<std::string, long> owner_of(const std::string& runner_id) {
  const auto last = runner_id.rfind(':');
  if (last == std::string::npos || last == 0) return {"", 0};
  const auto middle = runner_id.rfind(':', last - 1);
  if (middle == std::string::npos) return {"", 0};
  const std::string pid_text = runner_id.substr(middle + 1, last - middle - 1);
  char* end = nullptr;
  const long pid = std::strtol(pid_text.c_str(), &end, 10);
  if (pid_text.empty() || *end != '\0' || pid <= 0) return {"", 0};
  return {runner_id.substr(0, middle), pid};
}

std::string seconds_text(double s) { return std::to_string(static_cast<long long>(std::llround(s))) + " s"; }

}  // namespace

bool lease_expired(const RunRow& run, double now, const std::string& host) {
  if (run.status != "running") return false;
  if (!run.lease_expires || *run.lease_expires <= now) return true;
  const auto [owner_host, pid] = owner_of(run.lease_holder.value_or(""));
  return pid > 0 && owner_host == host && ::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH;
}

std::optional<std::string> simulation_code_of(const RunRow& run) {
  if (!run.provenance_json) return std::nullopt;
  const nlohmann::json provenance = nlohmann::json::parse(*run.provenance_json, nullptr, false);
  if (!provenance.is_object()) return std::nullopt;
  const auto it = provenance.find("simulation_code");
  if (it == provenance.end() || !it->is_string() || it->get<std::string>().empty()) return std::nullopt;
  return it->get<std::string>();
}

bool is_stale(const RunRow& run, const std::string& current_commit,
              const std::string& current_simulation_code) {
  if (run.status != "done") return false;
  if (!current_simulation_code.empty())
    if (const auto made_by = simulation_code_of(run)) return *made_by != current_simulation_code;
  return !current_commit.empty() && run.code_commit.value_or("") != current_commit;
}

std::string effective_status(const RunRow& run, const std::string& current_commit, double now,
                             const std::string& host, const std::string& current_simulation_code) {
  if (run.status == "running" && lease_expired(run, now, host)) return "interrupted";
  if (is_stale(run, current_commit, current_simulation_code)) return "stale";
  return run.status;
}

Decision decide(const RunRow& run, const LeasePolicy& policy, double now, const std::string& host) {
  Decision d;
  d.status = effective_status(run, policy.current_commit, now, host, policy.current_simulation_code);
  const auto run_it = [&](const char* reason) {
    if (policy.available) {
      d.action = Action::run;
      d.reason = reason;
    } else {
      d.action = Action::not_available;
      d.reason = "needs a capability this build lacks";
    }
    return d;
  };
  if (d.status == "pending") return run_it("new");
  if (d.status == "failed") return run_it("failed-rerun");
  if (d.status == "interrupted") return run_it("interrupted-rerun");
  if (d.status == "not_available") {
    if (policy.available) return run_it("available-now");
    d.action = Action::not_available;
    d.reason = run.error.value_or("needs a capability this build lacks");
    return d;
  }
  if (d.status == "running") {
    d.action = Action::wait;
    d.reason = "running on " + run.lease_holder.value_or("?") + ", lease ends in " +
               seconds_text(run.lease_expires.value_or(now) - now);
    return d;
  }
  if (d.status == "stale") {
    if (policy.rerun_stale) return run_it("stale-rerun");
    d.action = Action::skip;
    const auto made_by = simulation_code_of(run);
    d.reason = made_by && !policy.current_simulation_code.empty()
                   ? "stale (done by simulation code " + *made_by + " at commit " +
                         run.code_commit.value_or("unknown") + ", this build's is " +
                         policy.current_simulation_code + "), kept: --rerun-stale reruns it"
                   : "stale (done by commit " + run.code_commit.value_or("unknown") + ", this code is " +
                         policy.current_commit + "), kept: --rerun-stale reruns it";
    return d;
  }
  d.action = Action::skip;
  d.reason = "done";
  return d;
}

// ---- Store ---------------------------------------------------------------------------------------------

namespace {

const char* kRunColumns =
    "r.id, r.case_json, r.status, r.claimed_by, r.lease_expires, r.attempts, r.code_commit, r.code_dirty, "
    "r.runout_version, r.exit_status, r.error, r.started_at, r.finished_at, r.wall_s, r.provenance_json, "
    "r.run_dir";
constexpr int kRunColumnCount = 16;

RunRow run_from(const Statement& s) {
  RunRow r;
  r.id = s.column_text(0);
  r.case_json = s.column_text(1);
  r.status = s.column_text(2);
  r.lease_holder = s.optional_text(3);
  r.lease_expires = s.optional_double(4);
  r.attempts = s.column_int64(5);
  r.code_commit = s.optional_text(6);
  if (const auto dirty = s.optional_int64(7)) r.code_dirty = *dirty != 0;
  r.runout_version = s.optional_text(8);
  r.exit_status = s.optional_int64(9);
  r.error = s.optional_text(10);
  r.started_at = s.optional_text(11);
  r.finished_at = s.optional_text(12);
  r.wall_s = s.optional_double(13);
  r.provenance_json = s.optional_text(14);
  r.run_dir = s.optional_text(15);
  return r;
}

/// The lease is held: the row is running and owned by `runner_id` (expired or not: nobody took it over).
const char* kHeldBy = "id = ? AND status = 'running' AND claimed_by = ?";

}  // namespace

Store::Store(const fs::path& path, OpenMode mode, Clock clock)
    : connection_(path, mode), clock_(std::move(clock)), host_(this_host()) {
  if (mode == OpenMode::readonly)
    require_current_schema(connection_);
  else
    migrate(connection_);
}

int Store::register_study(const StudyRecord& study, const std::vector<RunSpec>& runs, bool replace_definition,
                          std::int64_t* runs_left) {
  const std::string op = "register study \"" + study.name + "\"";
  if (study.name.empty()) throw DbError(connection_.path(), op, "the study name is empty");
  if (!is_valid_study_name(study.name)) throw DbError(connection_.path(), op, kStudyNameRule);
  std::set<std::string> ids;
  for (const RunSpec& r : runs) {
    if (r.id.empty()) throw DbError(connection_.path(), op, "a run has an empty id");
    if (!ids.insert(r.id).second) throw DbError(connection_.path(), op, "run " + r.id + " appears twice");
    if (!nlohmann::json::accept(r.case_json))
      throw DbError(connection_.path(), op, "run " + r.id + ": case_json is not valid JSON");
    if (!nlohmann::json::accept(r.labels_json))
      throw DbError(connection_.path(), op, "run " + r.id + ": labels_json is not valid JSON");
  }
  if (!nlohmann::json::accept(study.definition_json))
    throw DbError(connection_.path(), op, "definition_json is not valid JSON");

  const std::string stamp = utc_iso8601(now());
  Transaction tx(connection_);
  // Members that the new expansion drops: counted before the membership is replaced, so that no run leaves a
  // study unannounced (issue 19 row 5).
  std::int64_t leaving = 0;
  {
    Statement members = connection_.prepare("SELECT run_id FROM study_runs WHERE study = ?");
    members.bind(1, study.name);
    while (members.step())
      if (!ids.count(members.column_text(0))) ++leaving;
  }
  {
    Statement stored =
        connection_.prepare("SELECT definition_sha256, registered_at FROM studies WHERE name = ?");
    stored.bind(1, study.name);
    if (stored.step() && stored.column_text(0) != study.definition_sha256 && !replace_definition) {
      throw StudyConflict(connection_.path(), op,
                          "this database already holds a study of that name with another definition (stored "
                          "definition_sha256 " +
                              stored.column_text(0) + ", registered " + stored.column_text(1) +
                              "; this one " + study.definition_sha256 +
                              "). Give this study another \"name\" to keep both, or replace the stored "
                              "definition explicitly (runout run --replace-study): " +
                              std::to_string(leaving) +
                              " of its runs would leave the study (their results stay in the database)");
    }
  }
  connection_
      .prepare(
          "INSERT INTO studies (name, description, definition_json, definition_sha256, registered_at, "
          "updated_at) VALUES (?1, ?2, ?3, ?4, ?5, ?5) ON CONFLICT (name) DO UPDATE SET "
          "description = excluded.description, definition_json = excluded.definition_json, "
          "definition_sha256 = excluded.definition_sha256, updated_at = excluded.updated_at")
      .bind(1, study.name)
      .bind(2, study.description)
      .bind(3, study.definition_json)
      .bind(4, study.definition_sha256)
      .bind(5, stamp)
      .run();
  connection_.prepare("DELETE FROM study_runs WHERE study = ?").bind(1, study.name).run();

  Statement insert_run = connection_.prepare(
      "INSERT INTO runs (id, case_json, status) VALUES (?, ?, 'pending') ON CONFLICT (id) DO NOTHING");
  Statement case_of = connection_.prepare("SELECT case_json FROM runs WHERE id = ?");
  Statement insert_member = connection_.prepare(
      "INSERT INTO study_runs (study, run_id, position, labels_json) VALUES (?, ?, ?, ?)");
  int added = 0;
  std::int64_t position = 0;
  for (const RunSpec& r : runs) {
    insert_run.bind(1, r.id).bind(2, r.case_json).run();
    insert_run.reset();
    if (connection_.changes() == 1) {
      ++added;
    } else {
      // The id is the hash of the case: an existing id with another case is a hashing bug, not a new run.
      case_of.bind(1, r.id);
      const bool found = case_of.step();
      const std::string stored = found ? case_of.column_text(0) : "";
      case_of.reset();
      if (nlohmann::json::parse(stored) != nlohmann::json::parse(r.case_json))
        throw DbError(connection_.path(), op, "run " + r.id + " is already registered with a different case");
    }
    insert_member.bind(1, study.name).bind(2, r.id).bind(3, position++).bind(4, r.labels_json).run();
    insert_member.reset();
  }
  tx.commit();
  if (runs_left) *runs_left = leaving;
  return added;
}

std::vector<StudyRow> Store::studies() const {
  Statement s = connection_.prepare(
      "SELECT s.name, s.description, s.definition_json, s.definition_sha256, s.registered_at, s.updated_at, "
      "(SELECT count(*) FROM study_runs sr WHERE sr.study = s.name) FROM studies s ORDER BY s.name");
  std::vector<StudyRow> rows;
  while (s.step())
    rows.push_back({s.column_text(0), s.column_text(1), s.column_text(2), s.column_text(3), s.column_text(4),
                    s.column_text(5), s.column_int64(6)});
  return rows;
}

std::optional<StudyRow> Store::study(const std::string& name) const {
  for (StudyRow& row : studies())
    if (row.name == name) return std::move(row);
  return std::nullopt;
}

std::vector<RunRow> Store::runs_of_study(const std::string& name) const {
  Statement s = connection_.prepare(std::string("SELECT ") + kRunColumns +
                                    ", sr.position, sr.labels_json FROM study_runs sr JOIN runs r ON r.id = "
                                    "sr.run_id WHERE sr.study = ? ORDER BY sr.position");
  s.bind(1, name);
  std::vector<RunRow> rows;
  while (s.step()) {
    RunRow r = run_from(s);
    r.position = s.column_int64(kRunColumnCount);
    r.labels_json = s.column_text(kRunColumnCount + 1);
    rows.push_back(std::move(r));
  }
  return rows;
}

std::optional<RunRow> Store::read_run(const std::string& id) const {
  Statement s = connection_.prepare(std::string("SELECT ") + kRunColumns + " FROM runs r WHERE r.id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return run_from(s);
}

std::optional<RunRow> Store::run(const std::string& id) const { return read_run(id); }

Store::Lookup Store::find_run(const std::string& id_or_prefix) const {
  Lookup found;
  if (id_or_prefix.empty()) return found;
  if ((found.run = read_run(id_or_prefix))) {
    found.matches = 1;
    return found;
  }
  Statement s = connection_.prepare(std::string("SELECT ") + kRunColumns +
                                    " FROM runs r WHERE substr(r.id, 1, length(?1)) = ?1 ORDER BY r.id");
  s.bind(1, id_or_prefix);
  while (s.step()) {
    if (++found.matches == 1) found.run = run_from(s);
  }
  if (found.matches != 1) found.run.reset();
  return found;
}

std::vector<AttemptRow> Store::attempts(const std::string& run_id) const {
  Statement s = connection_.prepare(
      "SELECT attempt, runner, reason, started_at, finished_at, outcome FROM run_attempts WHERE run_id = ? "
      "ORDER BY attempt");
  s.bind(1, run_id);
  std::vector<AttemptRow> rows;
  while (s.step())
    rows.push_back({s.column_int64(0), s.column_text(1), s.column_text(2), s.column_text(3),
                    s.optional_text(4), s.optional_text(5)});
  return rows;
}

std::vector<MetricRow> Store::metrics(const std::string& run_id) const {
  Statement s = connection_.prepare(
      "SELECT name, value, text_value, unit, description FROM metrics WHERE run_id = ? ORDER BY name");
  s.bind(1, run_id);
  std::vector<MetricRow> rows;
  while (s.step())
    rows.push_back(
        {s.column_text(0), s.optional_double(1), s.optional_text(2), s.column_text(3), s.column_text(4)});
  return rows;
}

std::vector<Membership> Store::memberships(const std::string& run_id) const {
  Statement s = connection_.prepare(
      "SELECT study, position, labels_json FROM study_runs WHERE run_id = ? ORDER BY study");
  s.bind(1, run_id);
  std::vector<Membership> rows;
  while (s.step()) rows.push_back({s.column_text(0), s.column_int64(1), s.column_text(2)});
  return rows;
}

std::int64_t Store::series_rows(const std::string& run_id) const {
  Statement s = connection_.prepare("SELECT count(*) FROM series WHERE run_id = ?");
  s.bind(1, run_id).step();
  return s.column_int64(0);
}

std::int64_t Store::profile_rows(const std::string& run_id) const {
  Statement s = connection_.prepare("SELECT count(*) FROM profiles WHERE run_id = ?");
  s.bind(1, run_id).step();
  return s.column_int64(0);
}

LeaseResult Store::acquire_lease(const std::string& run_id, const std::string& runner_id, double lease_s,
                                 const LeasePolicy& policy) {
  Transaction tx(connection_);  // the read and the write below are one atomic compare-and-set
  const double t = now();
  const std::optional<RunRow> row = read_run(run_id);
  if (!row) throw DbError(connection_.path(), "lease", "no run " + run_id);
  LeaseResult result;
  result.decision = decide(*row, policy, t, host_);
  if (result.decision.action != Action::run) return result;
  const std::string stamp = utc_iso8601(t);
  connection_
      .prepare(
          "UPDATE run_attempts SET outcome = 'interrupted', finished_at = ? WHERE run_id = ? AND outcome IS "
          "NULL")
      .bind(1, stamp)
      .bind(2, run_id)
      .run();
  result.attempt = row->attempts + 1;
  connection_
      .prepare(
          "UPDATE runs SET status = 'running', claimed_by = ?, lease_expires = ?, attempts = ?, "
          "started_at = ?, finished_at = NULL WHERE id = ?")
      .bind(1, runner_id)
      .bind(2, t + lease_s)
      .bind(3, result.attempt)
      .bind(4, stamp)
      .bind(5, run_id)
      .run();
  connection_
      .prepare(
          "INSERT INTO run_attempts (run_id, attempt, runner, reason, started_at) VALUES (?, ?, ?, ?, ?)")
      .bind(1, run_id)
      .bind(2, result.attempt)
      .bind(3, runner_id)
      .bind(4, result.decision.reason)
      .bind(5, stamp)
      .run();
  tx.commit();
  result.acquired = true;
  return result;
}

bool Store::renew_lease(const std::string& run_id, const std::string& runner_id, double lease_s) {
  Transaction tx(connection_);
  connection_.prepare(std::string("UPDATE runs SET lease_expires = ? WHERE ") + kHeldBy)
      .bind(1, now() + lease_s)
      .bind(2, run_id)
      .bind(3, runner_id)
      .run();
  const bool held = connection_.changes() == 1;
  tx.commit();
  return held;
}

void Store::ingest(const std::string& run_id, const RunFiles& files) {
  for (const char* table : {"metrics", "series", "profiles", "grain_snapshot_sets", "fluid_snapshot_grids"})
    connection_.prepare(std::string("DELETE FROM ") + table + " WHERE run_id = ?").bind(1, run_id).run();
  Statement metric = connection_.prepare(
      "INSERT INTO metrics (run_id, name, value, text_value, unit, description) VALUES (?, ?, ?, ?, ?, ?)");
  for (const Metric& m : files.metrics) {
    metric.bind(1, run_id).bind(2, m.name).bind(3, m.value).bind(4, m.text_value).bind(5, m.unit);
    metric.bind(6, m.description).run();
    metric.reset();
  }
  Statement point =
      connection_.prepare("INSERT INTO series (run_id, name, t_tau_c, value) VALUES (?, ?, ?, ?)");
  for (const SeriesPoint& p : files.series) {
    point.bind(1, run_id).bind(2, p.name).bind(3, p.t_tau_c).bind(4, p.value).run();
    point.reset();
  }
  Statement profile = connection_.prepare(
      "INSERT INTO profiles (run_id, t_tau_c, from_final_state, x_m, h_m) VALUES (?, ?, ?, ?, ?)");
  for (const ProfilePoint& p : files.profiles) {
    profile.bind(1, run_id).bind(2, p.t_tau_c).bind(3, p.from_final_state ? 1 : 0).bind(4, p.x_m);
    profile.bind(5, p.h_m).run();
    profile.reset();
  }
  for (const GrainSnapshotSet& set : files.grain_snapshots) insert_grain_snapshot(connection_, run_id, set);
  for (const FluidSnapshotGrid& grid : files.fluid_snapshots)
    insert_fluid_snapshot(connection_, run_id, grid);
}

CompleteResult Store::complete(const std::string& run_id, const std::string& runner_id,
                               const fs::path& run_dir, const RunEnd& end) {
  CompleteResult result;
  RunFiles files;
  try {
    files = read_run_files(run_dir);  // everything parsed before the transaction
  } catch (const IngestError& e) {
    result.error = std::string("cannot ingest the run's files: ") + e.what();
    if (!fail(run_id, runner_id, end, result.error, run_dir.string()))
      result.error += "; and the lease on the run was lost";
    return result;
  }
  Transaction tx(connection_);
  const double t = now();
  Statement held = connection_.prepare(std::string("SELECT 1 FROM runs WHERE ") + kHeldBy);
  if (!held.bind(1, run_id).bind(2, runner_id).step()) {
    result.error = "the lease on run " + run_id + " was lost (another runner took it over or finished it)";
    return result;  // the transaction rolls back: nothing changed
  }
  ingest(run_id, files);
  const std::string stamp = utc_iso8601(t);
  connection_
      .prepare(
          "UPDATE runs SET status = 'done', claimed_by = NULL, lease_expires = NULL, code_commit = ?, "
          "code_dirty = ?, runout_version = ?, exit_status = ?, error = NULL, finished_at = ?, wall_s = ?, "
          "provenance_json = ?, run_dir = ? WHERE id = ?")
      .bind(1, end.code.commit)
      .bind(2, end.code.dirty ? 1 : 0)
      .bind(3, end.code.runout_version)
      .bind(4, end.exit_status)
      .bind(5, stamp)
      .bind(6, end.wall_s)
      .bind(7, files.provenance_json)
      .bind(8, run_dir.string())
      .bind(9, run_id)
      .run();
  connection_
      .prepare(
          "UPDATE run_attempts SET outcome = 'done', finished_at = ? WHERE run_id = ? AND outcome IS NULL")
      .bind(1, stamp)
      .bind(2, run_id)
      .run();
  tx.commit();
  result.ingested = true;
  return result;
}

bool Store::fail(const std::string& run_id, const std::string& runner_id, const RunEnd& end,
                 const std::string& error, const std::string& run_dir) {
  Transaction tx(connection_);
  const std::string stamp = utc_iso8601(now());
  connection_
      .prepare(std::string("UPDATE runs SET status = 'failed', claimed_by = NULL, lease_expires = NULL, "
                           "code_commit = ?, code_dirty = ?, runout_version = ?, exit_status = ?, error = ?, "
                           "finished_at = ?, wall_s = ?, run_dir = coalesce(?, run_dir) WHERE ") +
               kHeldBy)
      .bind(1, end.code.commit)
      .bind(2, end.code.dirty ? 1 : 0)
      .bind(3, end.code.runout_version)
      .bind(4, end.exit_status)
      .bind(5, error)
      .bind(6, stamp)
      .bind(7, end.wall_s)
      .bind(8, run_dir.empty() ? std::optional<std::string>() : std::optional<std::string>(run_dir))
      .bind(9, run_id)
      .bind(10, runner_id)
      .run();
  if (connection_.changes() != 1) return false;
  connection_
      .prepare(
          "UPDATE run_attempts SET outcome = 'failed', finished_at = ? WHERE run_id = ? AND outcome IS NULL")
      .bind(1, stamp)
      .bind(2, run_id)
      .run();
  tx.commit();
  return true;
}

bool Store::release(const std::string& run_id, const std::string& runner_id) {
  Transaction tx(connection_);
  const double t = now();
  connection_.prepare(std::string("UPDATE runs SET lease_expires = ? WHERE ") + kHeldBy)
      .bind(1, t)
      .bind(2, run_id)
      .bind(3, runner_id)
      .run();
  if (connection_.changes() != 1) return false;
  connection_
      .prepare(
          "UPDATE run_attempts SET outcome = 'interrupted', finished_at = ? WHERE run_id = ? AND outcome IS "
          "NULL")
      .bind(1, utc_iso8601(t))
      .bind(2, run_id)
      .run();
  tx.commit();
  return true;
}

bool Store::hand_over(const std::string& run_id, const std::string& from_runner, const std::string& to_runner,
                      double lease_s) {
  Transaction tx(connection_);
  connection_.prepare(std::string("UPDATE runs SET claimed_by = ?, lease_expires = ? WHERE ") + kHeldBy)
      .bind(1, to_runner)
      .bind(2, now() + lease_s)
      .bind(3, run_id)
      .bind(4, from_runner)
      .run();
  if (connection_.changes() != 1) return false;
  connection_.prepare("UPDATE run_attempts SET runner = ? WHERE run_id = ? AND outcome IS NULL")
      .bind(1, to_runner)
      .bind(2, run_id)
      .run();
  tx.commit();
  return true;
}

std::vector<RunRow> Store::runs_leased_to(const std::string& prefix) const {
  // substr, not LIKE: a prefix with '_' or '%' in it must match literally.
  Statement s = connection_.prepare(std::string("SELECT ") + kRunColumns +
                                    " FROM runs r WHERE r.status = 'running' AND r.lease_expires > ?2 AND "
                                    "substr(r.claimed_by, 1, length(?1)) = ?1 ORDER BY r.id");
  s.bind(1, prefix).bind(2, now());
  std::vector<RunRow> rows;
  while (s.step()) rows.push_back(run_from(s));
  return rows;
}

bool Store::set_not_available(const std::string& run_id, const std::string& reason) {
  Transaction tx(connection_);
  const double t = now();
  const std::optional<RunRow> row = read_run(run_id);
  if (!row) throw DbError(connection_.path(), "set not available", "no run " + run_id);
  const bool settable = row->status == "pending" || row->status == "failed" ||
                        row->status == "not_available" || lease_expired(*row, t, host_);
  if (!settable) return false;
  connection_
      .prepare(
          "UPDATE run_attempts SET outcome = 'interrupted', finished_at = ? WHERE run_id = ? AND outcome IS "
          "NULL")
      .bind(1, utc_iso8601(t))
      .bind(2, run_id)
      .run();
  connection_
      .prepare(
          "UPDATE runs SET status = 'not_available', claimed_by = NULL, lease_expires = NULL, error = ? "
          "WHERE id = ?")
      .bind(1, reason)
      .bind(2, run_id)
      .run();
  tx.commit();
  return true;
}

std::string Store::integrity_check() const {
  std::string problems;
  Statement check = connection_.prepare("PRAGMA integrity_check");
  while (check.step()) {
    const std::string line = check.column_text(0);
    if (line != "ok") problems += line + "\n";
  }
  Statement keys = connection_.prepare("PRAGMA foreign_key_check");
  while (keys.step())
    problems += "foreign key: " + keys.column_text(0) + " row " +
                (keys.is_null(1) ? std::string("?") : std::to_string(keys.column_int64(1))) +
                " references a missing " + keys.column_text(2) + " row\n";
  if (problems.empty()) return "ok";
  problems.pop_back();
  return problems;
}

}  // namespace runout::db
