#include "campaigns/runner.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "campaigns/blocked_signals.hpp"
#include "campaigns/child_process.hpp"
#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "case/checkpoint_manifest.hpp"
#include "case/estimate.hpp"
#include "common/run_layout.hpp"

namespace runout::campaigns {
namespace fs = std::filesystem;

fs::path default_work_dir(const fs::path& db_path) {
  const fs::path parent = db_path.has_parent_path() ? db_path.parent_path() : fs::path(".");
  return parent / (db_path.stem().string() + run_layout::kWorkDirSuffix);
}

// ---- Capabilities
// ------------------------------------------------------------------------------------------

std::optional<std::string> CapabilityProbe::missing(const nlohmann::json& resolved_case) {
  const std::string fluid = resolved_case.value("fluid", std::string("none"));
  if (auto it = by_fluid_.find(fluid); it != by_fluid_.end()) return it->second;
  // Ask the build: `runout resolve` applies the same checks as `runout simulate` before any work.
  char path_template[] = "/tmp/runout-probe-case-XXXXXX";
  const int fd = mkstemp(path_template);
  std::optional<std::string> why;
  if (fd < 0) {
    why = "cannot write a probe case to /tmp";
  } else {
    const std::string text = resolved_case.dump();
    const bool written = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    close(fd);
    const Captured c = written ? run_captured({executable_.string(), "resolve", path_template}) : Captured{};
    std::remove(path_template);
    if (c.status != 0) {
      std::string reason = c.err.empty() ? "the build refuses the case" : c.err;
      while (!reason.empty() && reason.back() == '\n') reason.pop_back();
      const auto marker = reason.find("not available");
      if (c.status == 2 && marker != std::string::npos) {
        const auto field = reason.find("fluid = ");
        why = field != std::string::npos ? reason.substr(field) : reason;
      } else {
        why = "the build refuses the case (exit " + std::to_string(c.status) + "): " + reason;
      }
    }
  }
  by_fluid_[fluid] = why;
  return why;
}

// ---- Plan
// ----------------------------------------------------------------------------------------------------

std::vector<PlanEntry> plan_study(const Study& study, const fs::path& db_path, const db::CodeVersion& code,
                                  bool rerun_stale, CapabilityProbe& probe) {
  std::map<std::string, db::RunRow> rows;
  double now = db::unix_now();
  std::string host = db::this_host();
  std::error_code ec;
  if (fs::exists(db_path, ec)) {
    const db::Store store(db_path, db::OpenMode::readonly);
    now = store.now();
    for (const auto& spec : study.runs)
      if (auto row = store.run(spec.id)) rows.emplace(spec.id, std::move(*row));
  }
  std::vector<PlanEntry> plan;
  for (const auto& spec : study.runs) {
    PlanEntry e;
    e.run = &spec;
    db::LeasePolicy policy{code.commit, rerun_stale, true, code.simulation_code};
    const auto missing = probe.missing(spec.resolved_case);
    policy.available = !missing.has_value();
    auto it = rows.find(spec.id);
    if (it == rows.end()) {
      db::RunRow fresh;
      fresh.id = spec.id;
      fresh.status = "pending";
      const db::Decision d = db::decide(fresh, policy, now, host);
      e.status = "new";
      e.action = d.action;
      e.reason = d.action == db::Action::not_available ? missing.value_or(d.reason) : "new";
    } else {
      const db::Decision d = db::decide(it->second, policy, now, host);
      e.status = d.status;
      e.action = d.action;
      e.reason = d.action == db::Action::not_available ? missing.value_or(d.reason) : d.reason;
    }
    plan.push_back(std::move(e));
  }
  return plan;
}

std::string labels_text(const nlohmann::json& labels, const std::vector<std::string>& order) {
  std::string s;
  for (const auto& key : order) {
    if (!labels.contains(key)) continue;
    const auto& v = labels.at(key);
    s += (s.empty() ? "" : " ") + key + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
  }
  return s.empty() ? "(base)" : s;
}

namespace {

const char* action_text(db::Action a) {
  switch (a) {
    case db::Action::run:
      return "run";
    case db::Action::skip:
      return "skip";
    case db::Action::wait:
      return "wait";
    case db::Action::not_available:
      return "n/a";
  }
  return "?";
}

std::string duration_text(double s) {
  std::ostringstream o;
  if (s < 90) {
    o << std::fixed << std::setprecision(1) << s << " s";
  } else if (s < 5400) {
    o << std::fixed << std::setprecision(1) << s / 60 << " min";
  } else {
    o << std::fixed << std::setprecision(1) << s / 3600 << " h";
  }
  return o.str();
}

}  // namespace

namespace {
constexpr double kMiB = 1024.0 * 1024.0;
std::string estimate_number(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}
}  // namespace

void print_plan(const Study& study, const std::vector<PlanEntry>& plan, std::ostream& out,
                int ranks_per_run) {
  std::map<std::string, int> counts;
  out << "study " << study.name << ": " << plan.size() << " runs\n";
  out << "  #   run id        status         action  labels  -- why\n";
  for (const auto& e : plan) {
    ++counts[action_text(e.action)];
    out << "  " << std::setw(3) << std::left << e.run->position << " " << e.run->id.substr(0, 12) << "  "
        << std::setw(14) << e.status << " " << std::setw(7) << action_text(e.action) << " "
        << labels_text(e.run->labels, study.dimensions) << "  -- " << e.reason << "\n";
  }
  out << "summary:";
  for (const auto& [k, v] : counts) out << " " << k << " " << v << ";";
  out << "\n";
  // The cost model of case/estimate.cpp (docs/PERFORMANCE.md's one-core rates), per run and in total.
  double total_core_hours = 0.0, total_memory = 0.0, run_core_hours = 0.0, peak_memory = 0.0;
  const double ranks = ranks_per_run > 0 ? ranks_per_run : 1.0;
  if (ranks_per_run > 0)
    out << "estimate (" << ranks_per_run
        << " rank(s) per run: core-h = ranks x the one-core estimate, no parallel speed-up assumed):\n";
  else
    out << "estimate (one core per run):\n";
  for (const auto& e : plan) {
    const RunEstimate& x = e.run->estimate;
    const double core_hours = ranks * x.core_hours;
    total_core_hours += core_hours;
    total_memory += x.memory_bytes;
    peak_memory = std::max(peak_memory, x.memory_bytes);
    if (e.action == db::Action::run) run_core_hours += core_hours;
    out << "  " << std::setw(3) << std::left << e.run->position << " " << e.run->id.substr(0, 12) << "  "
        << estimate_number(x.grains) << " grains, " << estimate_number(x.lattice_cells) << " cells, "
        << estimate_number(core_hours) << " core-h, " << estimate_number(x.memory_bytes / kMiB) << " MiB\n";
  }
  out << "estimate total: " << estimate_number(total_core_hours) << " core-h ("
      << estimate_number(run_core_hours) << " in the runs to do), memory "
      << estimate_number(total_memory / kMiB) << " MiB summed, " << estimate_number(peak_memory / kMiB)
      << " MiB the largest run\n";
}

// ---- Runner
// -------------------------------------------------------------------------------------------------

namespace {

/// The checkpoint an earlier attempt left in `dir`, when this attempt can continue from it: complete, its
/// input.json byte-identical to `input_text`, and written for this case, code, rank count and thread count
/// (a child refuses any other with exit 2; then the attempt starts afresh instead).
std::optional<CheckpointInfo> resumable_checkpoint(const fs::path& dir, const PlannedRun& spec,
                                                   const std::string& input_text,
                                                   const std::string& simulation_code, int mpi_ranks) {
  std::ifstream in(dir / run_layout::kInputFile, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream have;
  have << in.rdbuf();
  if (have.str() != input_text) return std::nullopt;
  std::optional<CheckpointInfo> ckpt = find_checkpoint(dir);
  if (!ckpt) return std::nullopt;
  const CheckpointIdentity id{spec.id, code_key(simulation_code), mpi_ranks, child_omp_threads()};
  if (!checkpoint_mismatch(*ckpt, id).empty()) return std::nullopt;
  return ckpt;
}

}  // namespace

int child_omp_threads() {
  const char* omp = std::getenv("OMP_NUM_THREADS");
  return omp && std::atoi(omp) > 0 ? std::atoi(omp) : 1;
}

std::optional<CheckpointInfo> prepare_run_directory(const fs::path& dir, const PlannedRun& spec,
                                                    const std::string& simulation_code, int mpi_ranks) {
  std::error_code ec;
  const fs::path input = dir / run_layout::kInputFile;
  const std::string input_text = spec.resolved_case.dump(2) + "\n";
  std::optional<CheckpointInfo> resume =
      resumable_checkpoint(dir, spec, input_text, simulation_code, mpi_ranks);
  if (resume) {
    // Outputs of an earlier attempt must not be ingested: all go but the checkpoint, the input, and the
    // fluid fields and flow snapshots written before the checkpoint (the resumed run does not write those
    // again; it rewrites, identically, any of a later time, one file per time).
    std::vector<fs::path> stale;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const bool fields = name.rfind(run_layout::kFluidFieldPrefix, 0) == 0 &&
                          e.path().extension() == run_layout::kFluidFieldExtension;
      const bool snapshots = name == run_layout::kSnapshotsDir && e.is_directory();
      if (name != run_layout::kCheckpointDir && name != run_layout::kInputFile && !fields && !snapshots)
        stale.push_back(e.path());
    }
    for (const auto& p : stale) fs::remove_all(p, ec);
  } else {
    fs::remove_all(dir, ec);  // outputs of an earlier attempt must not be ingested
    fs::create_directories(dir);
    std::ofstream out(input);
    out << input_text;
    if (!out) throw std::runtime_error("cannot write " + input.string());
  }
  return resume;
}

std::vector<std::string> simulate_arguments(const RunnerOptions& options, const fs::path& dir, bool resume) {
  std::vector<std::string> argv = {options.executable.string(),
                                   "simulate",
                                   (dir / run_layout::kInputFile).string(),
                                   "--out",
                                   dir.string(),
                                   "--quiet"};
  if (options.share_columns) {
    argv.push_back("--column-dir");
    argv.push_back((options.work_dir / run_layout::kWorkColumnsDir).string());
  }
  if (resume) argv.push_back("--resume");
  return argv;
}

std::string failure_text(const fs::path& dir, std::string why, bool diagnose) {
  // The first line is what `runout status` shows: the diagnosis and the file it is in; the stderr tail
  // follows for `runout show`.
  std::error_code ec;
  std::string tail;
  if (fs::exists(dir, ec)) {
    const FailureDiagnosis d = diagnose ? diagnose_failure(dir) : FailureDiagnosis{};
    if (!d.line.empty()) why = d.line + " (" + why + "; log " + d.log.string() + ")";
    tail = tail_of_file(dir / run_layout::kStderrLog);
  } else {
    tail = "(run directory " + dir.string() + " is gone)";
  }
  if (!tail.empty()) why += "\n" + tail;
  return why;
}

void register_study_runs(db::Store& store, const Study& study, bool replace_study, const std::string& runner,
                         const std::string& executor, std::ostream& log) {
  db::StudyRecord rec{study.name, study.description, canonical_json(study.definition),
                      study.definition_sha256};
  std::vector<db::RunSpec> specs;
  for (const auto& r : study.runs)
    specs.push_back({r.id, canonical_json(r.resolved_case), canonical_json(r.labels)});
  std::int64_t left = 0;
  const int added = store.register_study(rec, specs, replace_study, &left);
  log << "runout run: study " << study.name << ", " << study.runs.size() << " runs (" << added
      << " new to the database), runner " << runner << ", " << executor << "\n";
  if (left > 0)
    log << "runout run: " << left << " run(s) left study " << study.name
        << " (no longer in its definition; their results stay in the database)\n";
}

namespace {

struct ActiveRun {
  const PlannedRun* run = nullptr;
  std::unique_ptr<ChildProcess> child;
  fs::path dir;
  double started = 0.0;
  std::optional<double> deadline;
  double last_renew = 0.0;
  double term_sent_at = -1.0;
  bool timed_out = false;
  bool resumed = false;  // started with --resume from the checkpoint an earlier attempt left
};

class Runner {
 public:
  Runner(const Study& study, const RunnerOptions& opt, std::ostream& log)
      : study_(study),
        opt_(opt),
        log_(log),
        store_(opt.db_path, db::OpenMode::create),
        runner_id_(db::make_runner_id(store_.now())),
        probe_(opt.executable) {}

  RunSummary run() {
    register_study();
    fs::create_directories(opt_.work_dir / run_layout::kWorkRunsDir);
    if (opt_.share_columns) fs::create_directories(opt_.work_dir / run_layout::kWorkColumnsDir);
    const std::size_t jobs = static_cast<std::size_t>(std::max(1, opt_.jobs));
    double last_line = 0.0;
    double last_progress = store_.now();
    for (;;) {
      if (const int sig = signals_.pending()) {
        interrupt(sig);
        break;
      }
      bool waiting = false;
      while (active_.size() < jobs) {
        if (!start_next(waiting)) break;
      }
      poll_children();
      // Finished children may have freed the last slots: done only when nothing can start and nothing is
      // leased by another live runner (whose lease may still expire and fall to us).
      if (active_.empty() && !start_next(waiting) && !waiting) break;
      const double now = store_.now();
      if (opt_.progress_line && now - last_line >= 1.0) {
        progress_line(now);
        last_line = now;
      }
      // Lines in the log too, where no live line is seen (nohup, a scheduler's output file).
      if (!active_.empty() && now - last_progress >= opt_.progress_interval_s) {
        progress_lines(now);
        last_progress = now;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(active_.empty() ? 500 : 100));
    }
    if (opt_.progress_line) std::cerr << "\r\033[K" << std::flush;
    return summary_;
  }

 private:
  void register_study() {
    for (const auto& r : study_.runs) by_id_[r.id] = &r;
    register_study_runs(store_, study_, opt_.replace_study, runner_id_, std::to_string(opt_.jobs) + " job(s)",
                        log_);
  }

  /// Leases and starts the next run in study order; false when none can be leased now (waiting is set when
  /// some run is leased by another live runner).
  bool start_next(bool& waiting) {
    waiting = false;
    for (const auto& row : store_.runs_of_study(study_.name)) {
      if (attempted_.count(row.id)) {
        continue;
      }
      const auto spec_it = by_id_.find(row.id);
      if (spec_it == by_id_.end()) continue;
      const PlannedRun& spec = *spec_it->second;
      const auto missing = probe_.missing(spec.resolved_case);
      const db::LeasePolicy policy{opt_.code.commit, opt_.rerun_stale, !missing.has_value(),
                                   opt_.code.simulation_code};
      const db::Decision d = db::decide(row, policy, store_.now(), store_.host());
      if (d.action == db::Action::wait) {
        waiting = true;
        continue;
      }
      if (d.action == db::Action::not_available) {
        attempted_.insert(row.id);
        if (row.status != "not_available" || row.error.value_or("") != *missing) {
          store_.set_not_available(row.id, *missing);
        }
        ++summary_.not_available;
        say("n/a ", spec, *missing);
        continue;
      }
      if (d.action != db::Action::run) continue;
      const db::LeaseResult lease = store_.acquire_lease(row.id, runner_id_, opt_.lease_s, policy);
      if (!lease.acquired) continue;  // another runner was faster: it holds the run now
      attempted_.insert(row.id);
      start(spec, lease);
      return true;
    }
    return false;
  }

  void start(const PlannedRun& spec, const db::LeaseResult& lease) {
    ActiveRun a;
    a.run = &spec;
    a.dir = opt_.work_dir / run_layout::kWorkRunsDir / spec.id;
    a.started = store_.now();
    // Neither --timeout nor the study's run.timeout_s: 10x the run's estimated cost, at least 1 h
    // (case/estimate.hpp), so that a run far beyond its estimate ends instead of running without end.
    const double timeout = opt_.timeout_s              ? *opt_.timeout_s
                           : study_.settings.timeout_s ? *study_.settings.timeout_s
                                                       : default_timeout_s(spec.estimate);
    a.deadline = a.started + timeout;
    a.last_renew = a.started;
    ++summary_.executed;
    std::optional<CheckpointInfo> resume;
    try {
      resume = prepare_run_directory(a.dir, spec, opt_.code.simulation_code, study_.settings.mpi_ranks);
      SpawnSpec s;
      if (study_.settings.mpi_ranks > 1) {
        s.argv = {"mpirun", "-np", std::to_string(study_.settings.mpi_ranks)};
        s.env = {{"OMPI_ALLOW_RUN_AS_ROOT", "1"}, {"OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"}};
      }
      for (std::string& arg : simulate_arguments(opt_, a.dir, resume.has_value()))
        s.argv.push_back(std::move(arg));
      a.resumed = resume.has_value();
      s.env_defaults = {{"OMP_NUM_THREADS", "1"}};
      s.env.emplace_back("RUNOUT_PROGRESS_FILE", (a.dir / run_layout::kProgressFile).string());
      s.stdout_path = a.dir / run_layout::kStdoutLog;
      s.stderr_path = a.dir / run_layout::kStderrLog;
      a.child = std::make_unique<ChildProcess>(s);
    } catch (const std::exception& e) {
      db::RunEnd end{opt_.code, 127, 0.0};
      store_.fail(spec.id, runner_id_, end, std::string("could not start: ") + e.what(), a.dir.string());
      ++summary_.failed;
      say("FAIL", spec, std::string("could not start: ") + e.what());
      return;
    }
    std::ostringstream resumed;
    if (resume) resumed << ", resumed from its checkpoint at t = " << resume->t_tau_c << " tau_c";
    say("run ", spec,
        "attempt " + std::to_string(lease.attempt) + " (" + lease.decision.reason + resumed.str() + ")");
    active_.push_back(std::move(a));
  }

  void poll_children() {
    const double now = store_.now();
    for (auto it = active_.begin(); it != active_.end();) {
      ActiveRun& a = *it;
      if (auto status = a.child->poll()) {
        finish(a, *status, now);
        it = active_.erase(it);
        continue;
      }
      if (a.deadline && now > *a.deadline && a.term_sent_at < 0) {
        a.timed_out = true;
        a.term_sent_at = now;
        a.child->signal_group(SIGTERM);
      } else if (a.term_sent_at >= 0 && now - a.term_sent_at > opt_.kill_grace_s) {
        a.child->signal_group(SIGKILL);
      }
      if (now - a.last_renew >= opt_.heartbeat_s) {
        a.last_renew = now;
        if (!store_.renew_lease(a.run->id, runner_id_, opt_.lease_s)) {
          // Another runner took the run over (our lease had expired): stop our copy.
          a.child->signal_group(SIGKILL);
          a.child->wait();
          say("lost", *a.run, "lease taken over by another runner; this copy stopped");
          it = active_.erase(it);
          continue;
        }
      }
      ++it;
    }
  }

  void finish(ActiveRun& a, int status, double now) {
    const db::RunEnd end{opt_.code, status, now - a.started};
    // A whole run, done, calibrates its kind's cost (a resumed one ran only part of its collapse).
    if (status == 0 && !a.timed_out && !a.resumed) {
      Calibration& c = calibration_[cost_of(*a.run).submerged];
      c.wall_s += end.wall_s;
      c.estimate_s += cost_of(*a.run).seconds();
      ++c.runs;
    }
    // A resumed attempt that the child refused (2) or that failed (1) does not resume again: the next
    // attempt starts afresh. One ended by a signal (interrupted, killed) keeps its checkpoint.
    if (a.resumed && (status == 1 || status == 2)) remove_checkpoint(a.dir);
    if (status == 0 && !a.timed_out) {
      const db::CompleteResult r = store_.complete(a.run->id, runner_id_, a.dir, end);
      if (r.ingested) {
        ++summary_.done;
        say("done", *a.run, duration_text(end.wall_s));
      } else {
        ++summary_.failed;
        say("FAIL", *a.run, "finished but not ingested: " + r.error);
      }
      return;
    }
    std::string why;
    if (a.timed_out) {
      why = "timed out after " + duration_text(end.wall_s) + " (timeout " +
            duration_text(*a.deadline - a.started) + ")";
    } else if (status > 128) {
      why = "killed by signal " + std::to_string(status - 128);
    } else {
      why = "exit status " + std::to_string(status);
    }
    why = failure_text(a.dir, why, !a.timed_out);
    store_.fail(a.run->id, runner_id_, end, why, a.dir.string());
    ++summary_.failed;
    say("FAIL", *a.run, why.substr(0, why.find('\n')));
  }

  void interrupt(int sig) {
    summary_.interrupted = true;
    log_ << "runout run: " << strsignal(sig) << ": stopping " << active_.size()
         << " run(s); their leases are released (interrupted)\n";
    for (auto& a : active_) a.child->signal_group(SIGTERM);
    const double t0 = store_.now();
    for (auto& a : active_) {
      while (!a.child->poll() && store_.now() - t0 < opt_.kill_grace_s)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      a.child->signal_group(SIGKILL);
      a.child->wait();
      store_.release(a.run->id, runner_id_);
    }
    active_.clear();
  }

  void say(const char* what, const PlannedRun& spec, const std::string& detail) {
    if (opt_.progress_line) std::cerr << "\r\033[K" << std::flush;
    log_ << "[" << std::setw(3) << std::right << spec.position + 1 << "/" << study_.runs.size() << "] "
         << what << " " << spec.id.substr(0, 12) << " " << labels_text(spec.labels, study_.dimensions) << "  "
         << detail << "\n"
         << std::flush;
  }

  /// A child's progress file ("t_tau_c t_end_tau_c"), written by `runout simulate` when RUNOUT_PROGRESS_FILE
  /// is set; nullopt while it prepares its column.
  static std::optional<std::pair<double, double>> child_progress(const ActiveRun& a) {
    std::ifstream in(a.dir / run_layout::kProgressFile);
    double t = 0, t_end = 0;
    if (in >> t >> t_end && t_end > 0) return std::make_pair(t, t_end);
    return std::nullopt;
  }

  static std::string progress_text(const ActiveRun& a) {
    const auto p = child_progress(a);
    if (!p) return "preparing";
    std::ostringstream o;
    o << "t/tau_c = " << std::fixed << std::setprecision(2) << p->first << "/" << p->second;
    return o.str();
  }

  const RunCost& cost_of(const PlannedRun& spec) {
    auto it = costs_.find(spec.id);
    if (it == costs_.end()) it = costs_.emplace(spec.id, estimate_cost(spec.resolved_case)).first;
    return it->second;
  }

  /// Seconds of wall time the estimate of `cost` stands for: its kind's finished runs of this invocation
  /// rescale it (dry and submerged apart: their costs scale differently), else the uncalibrated figure.
  double seconds_of(const RunCost& cost) const {
    const Calibration& c = calibration_[cost.submerged];
    return cost.seconds() * (c.runs > 0 && c.estimate_s > 0 ? c.wall_s / c.estimate_s : 1.0);
  }

  struct Eta {
    double seconds = 0.0;
    std::size_t finished = 0, to_go = 0;
  };
  /// Wall time left: the estimated cost of every run not yet attempted and not done, plus the untravelled
  /// fraction of each running run's, shared over the jobs.
  Eta eta() {
    Eta e;
    for (const auto& row : store_.runs_of_study(study_.name)) {
      const bool over = row.status == "done" || row.status == "not_available" ||
                        (attempted_.count(row.id) && row.status == "failed");
      if (over) {
        ++e.finished;
        continue;
      }
      if (attempted_.count(row.id)) continue;  // running here (below) or lost to another runner
      const auto spec = by_id_.find(row.id);
      if (spec == by_id_.end()) continue;
      ++e.to_go;
      e.seconds += seconds_of(cost_of(*spec->second));
    }
    for (const auto& a : active_) {
      const auto p = child_progress(a);
      const double left = p ? std::clamp(1.0 - p->first / p->second, 0.0, 1.0) : 1.0;
      e.seconds += left * seconds_of(cost_of(*a.run));
    }
    e.seconds /= std::max(1, opt_.jobs);
    return e;
  }

  std::string calibration_text() const {
    std::ostringstream o;
    const char* kinds[2] = {"dry", "submerged"};
    for (int k = 0; k < 2; ++k) {
      o << (k ? ", " : "") << kinds[k] << " ";
      if (calibration_[k].runs > 0)
        o << "calibrated on " << calibration_[k].runs << " run(s)";
      else
        o << "uncalibrated";
    }
    return o.str();
  }

  /// The log's progress: one line per running run (its t/tau_c), one with the ETA.
  void progress_lines(double now) {
    if (opt_.progress_line) std::cerr << "\r\033[K" << std::flush;
    for (const auto& a : active_)
      log_ << "[" << std::setw(3) << std::right << a.run->position + 1 << "/" << study_.runs.size()
           << "] progress " << a.run->id.substr(0, 12) << " " << labels_text(a.run->labels, study_.dimensions)
           << "  " << progress_text(a) << ", running " << duration_text(now - a.started) << "\n";
    const Eta e = eta();
    log_ << "runout run: " << e.finished << "/" << study_.runs.size() << " finished, " << active_.size()
         << " running, " << e.to_go << " to go; ETA " << duration_text(e.seconds)
         << " (weighted by estimated cost: " << calibration_text() << ")\n"
         << std::flush;
  }

  void progress_line(double now) {
    const Eta e = eta();
    std::ostringstream line;
    line << "runs " << e.finished << "/" << study_.runs.size() << " finished";
    for (const auto& a : active_)
      line << " | " << labels_text(a.run->labels, study_.dimensions) << " " << progress_text(a) << " "
           << duration_text(now - a.started);
    line << " | ETA " << duration_text(e.seconds);
    std::string text = line.str();
    if (text.size() > 160) text = text.substr(0, 157) + "...";
    std::cerr << "\r\033[K" << text << std::flush;
  }

  const Study& study_;
  const RunnerOptions& opt_;
  std::ostream& log_;
  BlockedSignals signals_;
  db::Store store_;
  std::string runner_id_;
  CapabilityProbe probe_;
  std::map<std::string, const PlannedRun*> by_id_;
  std::set<std::string> attempted_;
  std::vector<ActiveRun> active_;
  struct Calibration {
    double wall_s = 0.0, estimate_s = 0.0;
    int runs = 0;
  };
  Calibration calibration_[2];  // [dry, submerged]: runs done in this invocation
  std::map<std::string, RunCost> costs_;
  RunSummary summary_;
};

}  // namespace

RunSummary run_study(const Study& study, const RunnerOptions& options, std::ostream& log) {
  Runner runner(study, options, log);
  return runner.run();
}

}  // namespace runout::campaigns
