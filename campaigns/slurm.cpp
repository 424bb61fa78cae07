#include "campaigns/slurm.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "campaigns/blocked_signals.hpp"
#include "campaigns/child_process.hpp"
#include "common/run_layout.hpp"

namespace runout::campaigns {
namespace fs = std::filesystem;

namespace {

/// Whether `name` is an executable file in a PATH directory.
bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
  return false;
}

/// One word for bash: single-quoted, a quote inside written '\''.
std::string shell_quoted(const std::string& word) {
  std::string q = "'";
  for (const char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string first_line(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

fs::path run_dir_of(const fs::path& work_dir, const std::string& run_id) {
  return work_dir / run_layout::kWorkRunsDir / run_id;
}

/// The task's exit status and wall time, once it wrote them (kTaskExitFile, written by rename: complete).
struct TaskExit {
  int status = 0;
  double wall_s = 0.0;
};
std::optional<TaskExit> task_exit(const fs::path& dir) {
  std::ifstream in(dir / kTaskExitFile);
  TaskExit e;
  if (in >> e.status >> e.wall_s) return e;
  return std::nullopt;
}

/// Whether the attempt in `dir` was started with --resume (the submitter's kSlurmTaskFile says so).
bool task_resumed(const fs::path& dir) {
  std::ifstream in(dir / kSlurmTaskFile);
  std::string task, mode;
  return in >> task >> mode && mode == "resume";
}

/// The sbatch script of one submission: each array task reads its line of the index file ("DIR<TAB>the
/// quoted `runout simulate` command"), runs it (through srun when ranks > 1) with its output in DIR, and
/// writes DIR/task_exit_status when it returns. It never touches the database.
std::string batch_script(const Study& study, const fs::path& submission, const fs::path& index, int ranks,
                         int threads, const SlurmOptions& slurm) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `runout run --executor slurm` for study " << study.name
    << ": one array task per run, its line of the index file\n"
    << "# (the run directory, a tab, the `runout simulate` command). The task never opens the results\n"
    << "# database: the submitting process or `runout collect` ingests the run directory (docs/CLUSTER.md).\n"
    << "#SBATCH --job-name=runout-" << study.name << "\n"
    << "#SBATCH --ntasks=" << ranks << "\n"
    << "#SBATCH --cpus-per-task=" << threads << "\n"
    << "#SBATCH --output=" << (submission / "task-%A_%a.out").string() << "\n";
  if (!slurm.partition.empty()) s << "#SBATCH --partition=" << slurm.partition << "\n";
  if (!slurm.time_limit.empty()) s << "#SBATCH --time=" << slurm.time_limit << "\n";
  s << "set -u\n"
    << "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " << shell_quoted(index.string()) << ")\n"
    << "dir=${line%%$'\\t'*}\n"
    << "eval \"set -- ${line#*$'\\t'}\"\n"
    << "export OMP_NUM_THREADS=" << threads << "\n"
    << "export RUNOUT_PROGRESS_FILE=\"$dir/" << run_layout::kProgressFile << "\"\n"
    << "start=$(date +%s%N)\n"
    // Open MPI started by srun needs Slurm's PMIx plugin (Debian's Open MPI and Slurm: --mpi=pmix; a cluster
    // whose MPI wants another sets SLURM_MPI_TYPE).
    << (ranks > 1 ? "srun --mpi=\"${SLURM_MPI_TYPE:-pmix}\" -n " + std::to_string(ranks) + " "
                  : std::string())
    << "\"$@\" >\"$dir/" << run_layout::kStdoutLog << "\" 2>\"$dir/" << run_layout::kStderrLog << "\"\n"
    << "status=$?\n"
    << "ns=$(($(date +%s%N) - start))\n"
    << "printf '%d %d.%03d\\n' \"$status\" $((ns / 1000000000)) $(((ns / 1000000) % 1000)) >\"$dir/"
    << kTaskExitFile << ".tmp\"\n"
    << "mv \"$dir/" << kTaskExitFile << ".tmp\" \"$dir/" << kTaskExitFile << "\"\n"
    << "exit \"$status\"\n";
  return s.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

/// Collects the runs `held` (each leased to a Slurm task): ingests those whose task wrote its exit status,
/// releases those Slurm no longer lists without one; one log line says what happened to each.
CollectSummary collect_held(db::Store& store, const std::vector<db::RunRow>& held, const fs::path& work_dir,
                            const db::CodeVersion& code, std::ostream& log) {
  CollectSummary summary;
  if (held.empty()) return summary;
  // The queue first, the files after: a task absent from the queue had ended before its files were read,
  // so an exit status it wrote is seen.
  const QueueSnapshot queue = query_queue();
  std::vector<std::string> gone;
  for (const db::RunRow& run : held) {
    const std::string holder = run.lease_holder.value_or("");
    const std::string task = slurm_task_of(run.lease_holder).value_or("?");
    const fs::path dir = run_dir_of(work_dir, run.id);
    const std::string who = run.id.substr(0, 12) + " (Slurm task " + task + ")";
    const std::optional<TaskExit> ended = task_exit(dir);
    if (ended && ended->status <= 128) {
      const db::RunEnd end{code, ended->status, ended->wall_s};
      if (ended->status == 0) {
        const db::CompleteResult r = store.complete(run.id, holder, dir, end);
        if (r.ingested) {
          ++summary.done;
          log << "done " << who << "  " << ended->wall_s << " s\n";
        } else {
          ++summary.failed;
          log << "FAIL " << who << "  finished but not ingested: " << r.error << "\n";
        }
        continue;
      }
      // As the local runner: a resumed attempt that failed (1) or was refused (2) starts afresh next time.
      if (task_resumed(dir) && (ended->status == 1 || ended->status == 2)) remove_checkpoint(dir);
      const std::string why = failure_text(
          dir, "exit status " + std::to_string(ended->status) + " (Slurm task " + task + ")", true);
      store.fail(run.id, holder, end, why, dir.string());
      ++summary.failed;
      log << "FAIL " << who << "  " << first_line(why) << "\n";
      continue;
    }
    const bool listed = queue.state_by_task.count(task) > 0;
    if (ended || (queue.available && !listed)) {
      gone.push_back(task);
      // Cancelled, preempted, timed out or its node failed: an interruption; its checkpoint stays.
      store.release(run.id, holder);
      ++summary.interrupted;
      log << "stop " << who << "  ended in Slurm without finishing ("
          << (ended ? "killed by signal " + std::to_string(ended->status - 128) : "no exit status")
          << "); its checkpoint, if any, is kept: `runout run --executor slurm` resubmits it\n";
      continue;
    }
    ++summary.waiting;
    if (listed) ++(queue.state_by_task.at(task) == "PENDING" ? summary.queued : summary.running);
  }
  summary.queue_note = queue.why;
  if (!gone.empty()) {
    std::string why;
    for (const auto& [task, state] : query_accounting(gone, why))
      log << "     sacct: " << task << " " << state << "\n";
  }
  return summary;
}

}  // namespace

QueueSnapshot query_queue() {
  QueueSnapshot q;
  if (!on_path("squeue")) {
    q.why = "squeue is not on PATH (no Slurm client here)";
    return q;
  }
  // --me: this user's jobs; -r: one line per array task, pending ones included.
  const Captured c = run_captured({"squeue", "--me", "-h", "-r", "-o", "%i %T"});
  if (c.status != 0) {
    q.why = "squeue failed (exit " + std::to_string(c.status) + "): " + first_line(c.err);
    return q;
  }
  std::istringstream lines(c.out);
  std::string task, state;
  while (lines >> task >> state) q.state_by_task[task] = state;
  q.available = true;
  return q;
}

std::map<std::string, std::string> query_accounting(const std::vector<std::string>& tasks, std::string& why) {
  std::map<std::string, std::string> states;
  if (tasks.empty()) return states;
  if (!on_path("sacct")) {
    why = "sacct is not on PATH";
    return states;
  }
  std::string list;
  for (const auto& t : tasks) list += (list.empty() ? "" : ",") + t;
  const Captured c = run_captured({"sacct", "-n", "-X", "-P", "-j", list, "-o", "JobID,State"});
  if (c.status != 0) {
    why = "sacct failed (exit " + std::to_string(c.status) + "): " + first_line(c.err);
    return states;
  }
  std::istringstream lines(c.out);
  std::string line;
  const std::set<std::string> wanted(tasks.begin(), tasks.end());
  while (std::getline(lines, line)) {
    const auto bar = line.find('|');
    if (bar == std::string::npos) continue;
    const std::string task = line.substr(0, bar);
    if (wanted.count(task)) states[task] = line.substr(bar + 1);
  }
  if (states.empty()) why = "sacct knows none of them (accounting off or purged)";
  return states;
}

std::optional<std::string> slurm_task_of(const std::optional<std::string>& lease_holder) {
  const std::string prefix = kSlurmHolderPrefix;
  if (!lease_holder || lease_holder->rfind(prefix, 0) != 0) return std::nullopt;
  return lease_holder->substr(prefix.size());
}

CollectSummary collect_slurm_runs(db::Store& store, const fs::path& work_dir, const db::CodeVersion& code,
                                  const std::string& study, std::ostream& log) {
  std::vector<db::RunRow> held = store.runs_leased_to(kSlurmHolderPrefix);
  if (!study.empty()) {
    std::set<std::string> members;
    for (const auto& r : store.runs_of_study(study)) members.insert(r.id);
    std::vector<db::RunRow> of_study;
    for (auto& r : held)
      if (members.count(r.id)) of_study.push_back(std::move(r));
    held = std::move(of_study);
  }
  return collect_held(store, held, work_dir, code, log);
}

RunSummary run_study_on_slurm(const Study& study, const RunnerOptions& opt, const SlurmOptions& slurm,
                              std::ostream& log) {
  if (!on_path("sbatch"))
    throw std::runtime_error("sbatch is not on PATH: --executor slurm needs a Slurm client on this host");
  BlockedSignals signals;
  db::Store store(opt.db_path, db::OpenMode::create);
  const std::string runner_id = db::make_runner_id(store.now());
  const int ranks = slurm.ranks_per_run > 0 ? slurm.ranks_per_run : study.settings.mpi_ranks;
  const int threads = child_omp_threads();
  register_study_runs(store, study, opt.replace_study, runner_id,
                      "Slurm executor, " + std::to_string(ranks) + " rank(s) per run", log);
  fs::create_directories(opt.work_dir / run_layout::kWorkRunsDir);
  if (opt.share_columns) fs::create_directories(opt.work_dir / run_layout::kWorkColumnsDir);
  RunSummary summary;

  // Tasks of an earlier submission that have ended since: ingested or released first, so that a cancelled
  // run is resubmitted now.
  const CollectSummary before = collect_slurm_runs(store, opt.work_dir, opt.code, study.name, log);
  summary.done += before.done;
  summary.failed += before.failed;

  // Lease what `runout run` would run now (a run held by a live Slurm task waits), and prepare its directory.
  struct Submitted {
    const PlannedRun* run;
    fs::path dir;
    bool resume;
  };
  std::vector<Submitted> submitted;
  std::map<std::string, const PlannedRun*> by_id;
  for (const auto& r : study.runs) by_id[r.id] = &r;
  CapabilityProbe probe(opt.executable);
  constexpr double kSubmitLease_s = 600.0;  // held by this process until the array exists
  for (const auto& row : store.runs_of_study(study.name)) {
    const auto it = by_id.find(row.id);
    if (it == by_id.end()) continue;
    const PlannedRun& spec = *it->second;
    const auto missing = probe.missing(spec.resolved_case);
    const db::LeasePolicy policy{opt.code.commit, opt.rerun_stale, !missing.has_value(),
                                 opt.code.simulation_code};
    const db::Decision d = db::decide(row, policy, store.now(), store.host());
    if (d.action == db::Action::not_available) {
      if (row.status != "not_available" || row.error.value_or("") != *missing)
        store.set_not_available(row.id, *missing);
      ++summary.not_available;
      continue;
    }
    if (d.action != db::Action::run) continue;
    const db::LeaseResult lease = store.acquire_lease(row.id, runner_id, kSubmitLease_s, policy);
    if (!lease.acquired) continue;
    const fs::path dir = run_dir_of(opt.work_dir, row.id);
    try {
      const std::optional<CheckpointInfo> resume =
          prepare_run_directory(dir, spec, opt.code.simulation_code, ranks);
      submitted.push_back({&spec, dir, resume.has_value()});
      std::ostringstream how;
      how << "attempt " << lease.attempt << " (" << lease.decision.reason;
      if (resume) how << ", resumed from its checkpoint at t = " << resume->t_tau_c << " tau_c";
      how << ")";
      log << "[" << spec.position + 1 << "/" << study.runs.size() << "] submit " << spec.id.substr(0, 12)
          << " " << labels_text(spec.labels, study.dimensions) << "  " << how.str() << "\n";
    } catch (const std::exception& e) {
      store.fail(row.id, runner_id, db::RunEnd{opt.code, 127, 0.0},
                 std::string("could not start: ") + e.what(), dir.string());
      ++summary.failed;
    }
  }
  // The costliest runs first (array tasks start in index order): with fewer slots than runs, the longest
  // runs do not start last, and the wall time approaches its bound, max(longest run, work / slots) (longest
  // processing time first; docs/CLUSTER.md).
  std::stable_sort(submitted.begin(), submitted.end(), [](const Submitted& a, const Submitted& b) {
    return a.run->estimate.core_hours > b.run->estimate.core_hours;
  });
  if (submitted.empty()) {
    log << "runout run: nothing to submit\n";
  } else {
    // One folder per submission: the index file (one line per array task) and the script.
    const fs::path submission =
        opt.work_dir / kSlurmDir /
        (std::to_string(static_cast<long long>(store.now())) + "-" + std::to_string(getpid()));
    fs::create_directories(submission);
    std::ostringstream index;
    for (const Submitted& s : submitted) {
      // On one rank every task runs with --resume: a task that Slurm itself requeues (preemption with
      // PreemptMode=REQUEUE, a node failure) then continues from the checkpoint its first start wrote, and a
      // task without one starts from the beginning (prepare_run_directory left no other checkpoint there).
      // More ranks cannot resume (runout simulate refuses --resume on them).
      const bool resume = s.resume || ranks == 1;
      std::string command;
      for (const std::string& word : simulate_arguments(opt, s.dir, resume))
        command += (command.empty() ? "" : " ") + shell_quoted(word);
      index << s.dir.string() << "\t" << command << "\n";
    }
    const fs::path index_file = submission / "runs.txt", script = submission / "job.sh";
    write_file(index_file, index.str());
    write_file(script, batch_script(study, submission, index_file, ranks, threads, slurm));
    std::string array = "--array=0-" + std::to_string(submitted.size() - 1);
    if (slurm.array_limit > 0) array += "%" + std::to_string(slurm.array_limit);
    const Captured c = run_captured({"sbatch", "--parsable", array, script.string()});
    const std::string job_id = first_line(c.out).substr(0, first_line(c.out).find(';'));
    if (c.status != 0 || job_id.empty()) {
      for (const Submitted& s : submitted) store.release(s.run->id, runner_id);
      throw std::runtime_error("sbatch refused the job array (exit " + std::to_string(c.status) +
                               "): " + first_line(c.err) + " (script " + script.string() + ")");
    }
    for (std::size_t i = 0; i < submitted.size(); ++i) {
      const std::string task = job_id + "_" + std::to_string(i);
      write_file(submitted[i].dir / kSlurmTaskFile, task + (submitted[i].resume ? " resume\n" : " fresh\n"));
      store.hand_over(submitted[i].run->id, runner_id, kSlurmHolderPrefix + task, kSlurmLease_s);
    }
    summary.executed = static_cast<int>(submitted.size());
    log << "runout run: submitted " << submitted.size() << " run(s) as Slurm job " << job_id << " (" << array
        << ", " << ranks << " rank(s) per run; script " << script.string() << ")\n"
        << std::flush;
  }
  if (!slurm.wait) return summary;

  // Wait: every poll, the study's runs held by Slurm tasks (this submission's and any earlier one's).
  double last_line = store.now();
  for (;;) {
    if (const int sig = signals.pending()) {
      summary.interrupted = true;
      const CollectSummary left = collect_slurm_runs(store, opt.work_dir, opt.code, study.name, log);
      summary.still_queued = left.waiting;
      log << "runout run: " << strsignal(sig) << ": stopped waiting; " << left.waiting
          << " run(s) stay queued or running in Slurm: `runout collect --db " << opt.db_path.string()
          << "` ingests them once they end\n";
      break;
    }
    const CollectSummary c = collect_slurm_runs(store, opt.work_dir, opt.code, study.name, log);
    summary.done += c.done;
    summary.failed += c.failed;
    summary.unfinished += c.interrupted;
    if (c.waiting == 0) break;
    // A line now and then for a wait of hours (nohup, tmux): what Slurm holds, or why it cannot be asked.
    if (store.now() - last_line >= opt.progress_interval_s) {
      last_line = store.now();
      log << "runout run: waiting on " << c.waiting << " run(s) in Slurm: " << c.queued << " queued, "
          << c.running << " running" << (c.queue_note.empty() ? "" : " (" + c.queue_note + ")") << "\n";
    }
    log << std::flush;
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(slurm.poll_s * 1000)));
  }
  return summary;
}

}  // namespace runout::campaigns
