// `runout status --db DB [--study NAME]` and `runout show RUN_ID --db DB [--json]`: what a results database
// holds (db/SCHEMA.md). Both open the database read-only and never create it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "apps/commands.hpp"
#include "campaigns/slurm.hpp"
#include "db/migrate.hpp"
#include "db/store.hpp"
#include "runout_git_version.hpp"  // RUNOUT_GIT_COMMIT, RUNOUT_SIMULATION_CODE: what makes a done run stale

namespace runout::cli {
namespace {

using nlohmann::json;

const char* kStatusOrder[] = {"done",        "stale",   "failed",       "running",
                              "interrupted", "pending", "not_available"};

/// Opens DB read-only; prints the error and returns nullopt when it is missing or unusable (bad input).
std::optional<db::Store> open_store(const std::string& db_path) {
  std::error_code ec;
  if (!std::filesystem::exists(db_path, ec)) {
    std::cerr << "runout: error: --db: no results database at " << db_path << "\n";
    return std::nullopt;
  }
  try {
    return std::optional<db::Store>(std::in_place, db_path, db::OpenMode::readonly);
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: --db: " << e.what() << "\n";
    return std::nullopt;
  }
}

std::string first_line(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

/// The labels object as "key=value key=value" (keys sorted).
std::string labels_text(const std::optional<std::string>& labels_json) {
  if (!labels_json) return "";
  const json labels = json::parse(*labels_json, nullptr, false);
  if (!labels.is_object()) return *labels_json;
  std::string text;
  for (const auto& [key, value] : labels.items())
    text +=
        (text.empty() ? "" : " ") + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  return text;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

/// Why a run needs attention, or "" when it does not.
std::string attention(const db::RunRow& run, const std::string& status, double now) {
  if (status == "failed")
    return "failed (exit " + (run.exit_status ? std::to_string(*run.exit_status) : std::string("?")) +
           "): " + first_line(run.error.value_or("no error recorded"));
  if (status == "interrupted") {
    const double ago = now - run.lease_expires.value_or(now);
    return "interrupted: leased to " + run.lease_holder.value_or("?") +
           (ago > 0 ? ", lease expired " + number_text(std::round(ago)) + " s ago"
                    : ", owner process is gone") +
           "; `runout run` reruns it";
  }
  return "";
}

/// squeue's view, asked once and only when some run is held by a Slurm task.
struct LazyQueue {
  std::optional<campaigns::QueueSnapshot> snapshot;
  const campaigns::QueueSnapshot& get() {
    if (!snapshot) snapshot = campaigns::query_queue();
    return *snapshot;
  }
};

/// The study's runs submitted to Slurm and not yet ingested (docs/CLUSTER.md): queued or running as squeue
/// lists them; ended ones as sacct records them (where accounting is on), for `runout collect` to ingest.
void print_slurm_runs(const std::vector<db::RunRow>& runs, LazyQueue& queue, double now,
                      const std::string& host) {
  std::vector<std::pair<const db::RunRow*, std::string>> held;
  for (const db::RunRow& run : runs)
    if (run.status == "running" && !db::lease_expired(run, now, host))  // a released one is interrupted
      if (auto task = campaigns::slurm_task_of(run.lease_holder)) held.emplace_back(&run, *task);
  if (held.empty()) return;
  const campaigns::QueueSnapshot& q = queue.get();
  std::vector<std::string> ended;
  for (const auto& [run, task] : held)
    if (q.available && !q.state_by_task.count(task)) ended.push_back(task);
  std::string accounting_why;
  const auto accounting = campaigns::query_accounting(ended, accounting_why);
  std::map<std::string, int> counts;
  std::vector<std::string> lines;
  for (const auto& [run, task] : held) {
    std::string state;
    if (!q.available) {
      state = "unknown";
    } else if (auto it = q.state_by_task.find(task); it != q.state_by_task.end()) {
      state = it->second == "PENDING" ? "queued" : it->second == "RUNNING" ? "running" : it->second;
    } else {
      const auto a = accounting.find(task);
      const bool failed = a != accounting.end() && a->second.rfind("COMPLETED", 0) != 0;
      state = failed ? "failed (sacct: " + a->second + ")" : "ended";
    }
    ++counts[state.substr(0, state.find(' '))];
    lines.push_back(run->id.substr(0, 12) + "  " + labels_text(run->labels_json) + "  Slurm task " + task +
                    ": " + state);
  }
  std::cout << "  in Slurm, not yet ingested (" << held.size() << "):";
  bool first = true;
  for (const auto& [state, n] : counts) {
    std::cout << (first ? " " : ", ") << state << " " << n;
    first = false;
  }
  std::cout << "\n";
  if (!q.available)
    std::cout << "    " << q.why << ": the database view only (runs held by Slurm tasks show as running)\n";
  else if (!ended.empty())
    std::cout << "    ended tasks: `runout collect --db DB` ingests them or releases them for resubmission"
              << (accounting_why.empty() ? "" : " (" + accounting_why + ")") << "\n";
  for (const std::string& line : lines) std::cout << "    " << line << "\n";
}

int print_status(const db::Store& store, const std::string& study_name) {
  LazyQueue queue;
  std::vector<db::StudyRow> studies = store.studies();
  if (!study_name.empty()) {
    const auto it =
        std::find_if(studies.begin(), studies.end(), [&](const auto& s) { return s.name == study_name; });
    if (it == studies.end()) {
      std::string names;
      for (const auto& s : studies) names += (names.empty() ? "" : ", ") + s.name;
      std::cerr << "runout: error: --study = \"" << study_name << "\": no such study in "
                << store.connection().path() << " (studies: " << (names.empty() ? "none" : names) << ")\n";
      return kExitBadInput;
    }
    studies = {*it};
  }
  std::cout << "results database " << store.connection().path() << " (schema version " << db::kSchemaVersion
            << "), code " << RUNOUT_GIT_COMMIT << ", simulation code " << RUNOUT_SIMULATION_CODE << "\n";
  if (studies.empty()) std::cout << "no studies registered\n";
  const double now = store.now();
  for (const db::StudyRow& study : studies) {
    const std::vector<db::RunRow> runs = store.runs_of_study(study.name);
    std::map<std::string, int> counts;
    std::vector<std::string> lines;
    std::map<std::string, int> not_available;  // reason -> runs
    std::map<std::string, int> stale;          // what made them -> runs (db::is_stale)
    for (const db::RunRow& run : runs) {
      const std::string status =
          db::effective_status(run, RUNOUT_GIT_COMMIT, now, store.host(), RUNOUT_SIMULATION_CODE);
      ++counts[status];
      if (status == "not_available")
        ++not_available[first_line(run.error.value_or("not available in this build"))];
      if (status == "stale") {
        const auto made_by = db::simulation_code_of(run);
        ++stale[made_by ? "simulation code " + *made_by : "commit " + run.code_commit.value_or("unknown")];
      }
      const std::string why = attention(run, status, now);
      if (!why.empty())
        lines.push_back(run.id.substr(0, 12) + "  " + labels_text(run.labels_json) + "  " + why);
    }
    std::cout << "\nstudy " << study.name << ": " << runs.size() << " runs (updated " << study.updated_at
              << ")\n  ";
    bool first = true;
    for (const char* status : kStatusOrder) {
      std::cout << (first ? "" : ", ") << status << " " << counts[status];
      first = false;
    }
    std::cout << "\n";
    const auto runs_text = [](int n) { return std::to_string(n) + (n == 1 ? " run" : " runs"); };
    for (const auto& [reason, n] : not_available)
      std::cout << "  not available (" << runs_text(n) << "): " << reason << "\n";
    for (const auto& [made_by, n] : stale)
      std::cout << "  stale (" << runs_text(n) << "): done by " << made_by << ", this build is commit "
                << RUNOUT_GIT_COMMIT << ", simulation code " << RUNOUT_SIMULATION_CODE
                << "; kept (`runout run --rerun-stale` reruns them)\n";
    print_slurm_runs(runs, queue, now, store.host());
    if (!lines.empty()) {
      std::cout << "  needs attention:\n";
      for (const std::string& line : lines) std::cout << "    " << line << "\n";
    }
  }
  return kExitOk;
}

json optional_json(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }

json show_json(const db::Store& store, const db::RunRow& run) {
  json out;
  out["id"] = run.id;
  out["status"] = run.status;
  out["effective_status"] =
      db::effective_status(run, RUNOUT_GIT_COMMIT, store.now(), store.host(), RUNOUT_SIMULATION_CODE);
  out["case"] = json::parse(run.case_json);
  out["studies"] = json::array();
  for (const auto& m : store.memberships(run.id))
    out["studies"].push_back(
        {{"study", m.study}, {"position", m.position}, {"labels", json::parse(m.labels_json)}});
  out["claimed_by"] = optional_json(run.lease_holder);  // the column's name (db/SCHEMA.md)
  out["lease_expires"] = run.lease_expires ? json(*run.lease_expires) : json(nullptr);
  out["attempts"] = json::array();
  for (const auto& a : store.attempts(run.id))
    out["attempts"].push_back({{"attempt", a.attempt},
                               {"runner", a.runner},
                               {"reason", a.reason},
                               {"started_at", a.started_at},
                               {"finished_at", optional_json(a.finished_at)},
                               {"outcome", optional_json(a.outcome)}});
  out["code_commit"] = optional_json(run.code_commit);
  out["code_dirty"] = run.code_dirty ? json(*run.code_dirty) : json(nullptr);
  out["runout_version"] = optional_json(run.runout_version);
  out["exit_status"] = run.exit_status ? json(*run.exit_status) : json(nullptr);
  out["error"] = optional_json(run.error);
  out["started_at"] = optional_json(run.started_at);
  out["finished_at"] = optional_json(run.finished_at);
  out["wall_s"] = run.wall_s ? json(*run.wall_s) : json(nullptr);
  out["run_dir"] = optional_json(run.run_dir);
  out["provenance"] = run.provenance_json ? json::parse(*run.provenance_json) : json(nullptr);
  out["metrics"] = json::object();
  for (const auto& m : store.metrics(run.id))
    out["metrics"][m.name] = {{"value", m.value ? json(*m.value) : optional_json(m.text_value)},
                              {"unit", m.unit},
                              {"description", m.description}};
  out["series_rows"] = store.series_rows(run.id);
  out["profile_points"] = store.profile_rows(run.id);
  return out;
}

void print_show(const db::Store& store, const db::RunRow& run) {
  const std::string status =
      db::effective_status(run, RUNOUT_GIT_COMMIT, store.now(), store.host(), RUNOUT_SIMULATION_CODE);
  std::cout << "run " << run.id << "\n  status: " << status;
  if (status != run.status) std::cout << " (stored: " << run.status << ")";
  std::cout << "\n";
  if (run.lease_holder)
    std::cout << "  leased to: " << *run.lease_holder << ", lease ends "
              << db::utc_iso8601(run.lease_expires.value_or(0)) << "\n";
  if (run.code_commit)
    std::cout << "  code: commit " << *run.code_commit << (run.code_dirty.value_or(false) ? " (dirty)" : "")
              << ", runout " << run.runout_version.value_or("?") << "\n";
  if (run.exit_status) std::cout << "  exit status: " << *run.exit_status << "\n";
  if (run.started_at) std::cout << "  started: " << *run.started_at << "\n";
  if (run.finished_at) std::cout << "  finished: " << *run.finished_at << "\n";
  if (run.wall_s) std::cout << "  wall time: " << number_text(*run.wall_s) << " s\n";
  if (run.run_dir) std::cout << "  run directory: " << *run.run_dir << "\n";
  if (run.error) {
    std::cout << "  error:\n";
    std::istringstream lines(*run.error);
    for (std::string line; std::getline(lines, line);) std::cout << "    " << line << "\n";
  }
  std::cout << "studies:\n";
  for (const auto& m : store.memberships(run.id))
    std::cout << "  " << m.study << " #" << m.position << ": " << labels_text(m.labels_json) << "\n";
  std::cout << "case:\n";
  std::istringstream case_lines(json::parse(run.case_json).dump(2));
  for (std::string line; std::getline(case_lines, line);) std::cout << "  " << line << "\n";
  std::cout << "attempts:\n";
  for (const auto& a : store.attempts(run.id))
    std::cout << "  #" << a.attempt << " " << a.reason << " by " << a.runner << ", " << a.started_at << " -> "
              << a.finished_at.value_or("...") << ": " << a.outcome.value_or("running") << "\n";
  if (run.provenance_json) {
    std::cout << "provenance:\n";
    const json provenance = json::parse(*run.provenance_json);  // named: items() refers to it
    for (const auto& [key, value] : provenance.items())
      std::cout << "  " << key << " = " << (value.is_string() ? value.get<std::string>() : value.dump())
                << "\n";
  }
  const auto metrics = store.metrics(run.id);
  if (!metrics.empty()) {
    std::size_t width = 4;
    for (const auto& m : metrics) width = std::max(width, m.name.size());
    std::cout << "metrics:\n";
    for (const auto& m : metrics) {
      const std::string value = m.value ? number_text(*m.value) : m.text_value.value_or("null");
      std::cout << "  " << std::left << std::setw(static_cast<int>(width)) << m.name << "  " << std::setw(14)
                << value << " " << m.unit << "\n";
    }
    std::cout << "series: " << store.series_rows(run.id) << " rows, profiles: " << store.profile_rows(run.id)
              << " points\n";
  }
}

int show(const db::Store& store, const std::string& id, bool as_json) {
  const db::Store::Lookup found = store.find_run(id);
  if (!found.run) {
    if (found.matches > 1)
      std::cerr << "runout: error: run id prefix \"" << id << "\" matches " << found.matches << " runs in "
                << store.connection().path() << ": give more digits\n";
    else
      std::cerr << "runout: error: no run with id \"" << id << "\" in " << store.connection().path() << "\n";
    return kExitBadInput;
  }
  if (as_json)
    std::cout << show_json(store, *found.run).dump(2) << "\n";
  else
    print_show(store, *found.run);
  return kExitOk;
}

/// Runs a command body; a database failure after a successful open is a failure (exit 1), not bad input.
template <typename Body>
int guarded(Body body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitFailed;
  }
}

struct DbArgs {
  std::string db_path, study, run_id;
  bool as_json = false;
};

}  // namespace

std::vector<Command> add_db_commands(CLI::App& app) {
  auto args = std::make_shared<DbArgs>();
  std::vector<Command> commands;

  auto* status =
      app.add_subcommand("status", "Counts of runs by status per study, and the runs that need attention");
  status->add_option("--db", args->db_path, "results database (SQLite)")->required();
  status->add_option("--study", args->study, "only this study");
  commands.push_back({status,
                      [args] {
                        auto store = open_store(args->db_path);
                        if (!store) return kExitBadInput;
                        return guarded([&] { return print_status(*store, args->study); });
                      },
                      false});

  auto* show_cmd = app.add_subcommand("show", "One run: case, labels, status, attempts, provenance, metrics");
  show_cmd->add_option("run_id", args->run_id, "run id or a unique prefix of it")->required();
  show_cmd->add_option("--db", args->db_path, "results database (SQLite)")->required();
  show_cmd->add_flag("--json", args->as_json, "one JSON object");
  commands.push_back({show_cmd,
                      [args] {
                        auto store = open_store(args->db_path);
                        if (!store) return kExitBadInput;
                        return guarded([&] { return show(*store, args->run_id, args->as_json); });
                      },
                      false});
  auto* migrate_cmd = app.add_subcommand(
      "migrate", "Bring a results database written by an older runout up to this runout's schema version");
  migrate_cmd->add_option("--db", args->db_path, "results database (SQLite)")->required();
  commands.push_back({migrate_cmd,
                      [args] {
                        std::error_code ec;
                        if (!std::filesystem::exists(args->db_path, ec)) {
                          std::cerr << "runout: error: --db: no results database at " << args->db_path
                                    << "\n";
                          return kExitBadInput;
                        }
                        try {
                          db::Connection connection(args->db_path, db::OpenMode::existing);
                          const int before = db::schema_version(connection);
                          const int steps = db::migrate(connection);
                          std::cout << "results database " << args->db_path << ": schema version " << before
                                    << (steps ? " -> " + std::to_string(db::kSchemaVersion) : " (current)")
                                    << "\n";
                          // Version 3 stores the fluid snapshots as float32 grids (db/fluid_grid.hpp): the
                          // version 2 rows' pages are free then, and only VACUUM gives them back to the disk.
                          if (steps > 0 && before < 3) {
                            try {
                              connection.exec("VACUUM", "vacuum");
                              std::cout << "results database " << args->db_path << ": vacuumed\n";
                            } catch (const db::DbError& e) {
                              std::cout << "results database " << args->db_path << ": not vacuumed ("
                                        << e.what() << "): its free pages are reused by later runs; `sqlite3 "
                                        << args->db_path << " VACUUM` once no runner writes shrinks it\n";
                            }
                          }
                          return kExitOk;
                        } catch (const db::DbError& e) {
                          std::cerr << "runout: error: --db: " << e.what() << "\n";
                          return kExitBadInput;
                        }
                      },
                      false});
  return commands;
}

}  // namespace runout::cli
