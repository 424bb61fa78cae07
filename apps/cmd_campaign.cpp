// `runout validate|plan|run|collect`: studies, their plan against the results database, the runner (local
// child processes, or a Slurm job array: campaigns/slurm.hpp), and the ingest of finished Slurm tasks.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "campaigns/runner.hpp"
#include "campaigns/slurm.hpp"
#include "campaigns/study.hpp"
#include "common/errors.hpp"
#include "db/store.hpp"

#ifndef RUNOUT_VERSION
#define RUNOUT_VERSION "unknown"
#endif
#include "runout_git_version.hpp"  // RUNOUT_GIT_COMMIT, RUNOUT_GIT_DIRTY

namespace runout::cli {
namespace {

namespace fs = std::filesystem;

db::CodeVersion this_code() {
  return {RUNOUT_GIT_COMMIT, RUNOUT_GIT_DIRTY != 0, RUNOUT_VERSION, RUNOUT_SIMULATION_CODE};
}

fs::path this_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("runout") : p;
}

struct StudyArgs {
  std::string study_path;
  std::string db_path;
  std::string work_dir;
  int jobs = 1;
  double timeout_s = 0.0;
  double lease_s = 60.0;
  bool rerun_stale = false;
  bool no_column_cache = false;
  bool replace_study = false;
  double progress_interval_s = 300.0;
  // The executor (docs/CLUSTER.md): "local" (child processes here) or "slurm" (one job array).
  std::string executor = "local";
  int ranks_per_run = 0;  // 0: not given (the study's run.mpi_ranks)
  int array_limit = 0;    // 0: not given (no throttle)
  std::string partition, time_limit;
  bool no_wait = false;
  std::string study_name;  // collect --study
};

/// The executor flags, checked: an InputError naming the flag and its value (exit 2), before anything runs.
void check_executor_flags(const StudyArgs& a, bool given_ranks, bool given_limit) {
  if (a.executor != "local" && a.executor != "slurm")
    throw InputError("--executor", a.executor, "local or slurm");
  if (given_ranks && a.ranks_per_run < 1)
    throw InputError("--ranks-per-run", std::to_string(a.ranks_per_run), "at least 1");
  if (given_limit && a.array_limit < 1)
    throw InputError("--array-limit", std::to_string(a.array_limit), "at least 1 (tasks at once)");
  if (a.executor == "local") {
    struct Given {
      bool given;
      const char* flag;
      std::string value;
    };
    const Given slurm_only[] = {{given_limit, "--array-limit", std::to_string(a.array_limit)},
                                {!a.partition.empty(), "--partition", a.partition},
                                {!a.time_limit.empty(), "--time", a.time_limit},
                                {a.no_wait, "--no-wait", "true"},
                                {given_ranks, "--ranks-per-run", std::to_string(a.ranks_per_run)}};
    for (const Given& g : slurm_only)
      if (g.given) throw InputError(g.flag, g.value, "only with --executor slurm (the executor is local)");
  }
}

/// Loads the study; prints the error and returns nullptr on bad input.
std::unique_ptr<campaigns::Study> load(const std::string& path) {
  try {
    return std::make_unique<campaigns::Study>(campaigns::load_study(path, campaigns::default_schema_path()));
  } catch (const InputError& e) {
    std::cerr << "runout: error: " << path << ": " << e.what() << "\n";
    return nullptr;
  }
}

/// The database path must name a file in an existing directory (nothing is created to make it so).
bool check_db_path(const std::string& db_path) {
  try {
    db::check_database_path(db_path, db::OpenMode::create);
    return true;
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: --db = \"" << db_path << "\": " << e.what() << "\n";
    return false;
  }
}

int validate(const StudyArgs& a) {
  const auto study = load(a.study_path);
  if (!study) return kExitBadInput;
  std::cout << "study " << study->name << ": valid, " << study->runs.size() << " runs";
  if (!study->dimensions.empty()) {
    std::cout << " (";
    for (std::size_t k = 0; k < study->dimensions.size(); ++k)
      std::cout << (k ? " x " : "") << study->dimensions[k];
    std::cout << ")";
  }
  std::cout << "\n";
  return kExitOk;
}

int plan(const StudyArgs& a, bool given_ranks) {
  if (given_ranks && a.ranks_per_run < 1) {
    std::cerr << "runout: error: "
              << InputError("--ranks-per-run", std::to_string(a.ranks_per_run), "at least 1").what() << "\n";
    return kExitBadInput;
  }
  const auto study = load(a.study_path);
  if (!study) return kExitBadInput;
  if (!check_db_path(a.db_path)) return kExitBadInput;
  try {
    campaigns::CapabilityProbe probe(this_executable());
    const auto entries = campaigns::plan_study(*study, a.db_path, this_code(), a.rerun_stale, probe);
    campaigns::print_plan(*study, entries, std::cout, a.ranks_per_run);
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

int run(const StudyArgs& a, bool given_ranks, bool given_limit) {
  try {
    check_executor_flags(a, given_ranks, given_limit);
  } catch (const InputError& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const auto study = load(a.study_path);
  if (!study) return kExitBadInput;
  if (!check_db_path(a.db_path)) return kExitBadInput;
  campaigns::RunnerOptions opt;
  opt.db_path = a.db_path;
  opt.work_dir = a.work_dir.empty() ? campaigns::default_work_dir(a.db_path) : fs::path(a.work_dir);
  opt.executable = this_executable();
  opt.code = this_code();
  opt.jobs = a.jobs;
  if (a.timeout_s > 0) opt.timeout_s = a.timeout_s;
  opt.rerun_stale = a.rerun_stale;
  opt.lease_s = a.lease_s;
  opt.heartbeat_s = std::max(0.2, a.lease_s / 6.0);
  opt.progress_line = isatty(STDERR_FILENO) != 0;
  opt.share_columns = !a.no_column_cache;
  opt.replace_study = a.replace_study;
  opt.progress_interval_s = a.progress_interval_s;
  std::error_code ec;
  if (fs::exists(opt.work_dir, ec) && !fs::is_directory(opt.work_dir, ec)) {
    std::cerr << "runout: error: --work = \"" << opt.work_dir.string()
              << "\": exists and is not a directory\n";
    return kExitBadInput;
  }
  try {
    // An unusable database is bad input (exit 2), found before any run starts.
    db::Store check(opt.db_path, db::OpenMode::create);
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: --db = \"" << a.db_path << "\": " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    if (a.executor == "slurm") {
      campaigns::SlurmOptions slurm;
      slurm.ranks_per_run = a.ranks_per_run;
      slurm.array_limit = a.array_limit;
      slurm.partition = a.partition;
      slurm.time_limit = a.time_limit;
      slurm.wait = !a.no_wait;
      const campaigns::RunSummary s = campaigns::run_study_on_slurm(*study, opt, slurm, std::cout);
      std::cout << "runout run: " << s.executed << " run(s) submitted to Slurm: " << s.done << " done, "
                << s.failed << " failed, " << s.unfinished
                << " ended unfinished (cancelled or preempted: run again to resubmit, resuming); "
                << s.not_available << " not available in this build\n";
      if (s.interrupted) return 130;
      return s.failed > 0 || s.unfinished > 0 ? kExitFailed : kExitOk;
    }
    const campaigns::RunSummary s = campaigns::run_study(*study, opt, std::cout);
    std::cout << "runout run: " << s.executed << " run(s) executed: " << s.done << " done, " << s.failed
              << " failed; " << s.not_available << " not available in this build\n";
    if (s.interrupted) return 130;
    return s.failed > 0 ? kExitFailed : kExitOk;
  } catch (const db::StudyConflict& e) {
    // Refused before any run: the study file names a study the database holds with another definition.
    std::cerr << "runout: error: " << a.study_path << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitFailed;
  } catch (const fs::filesystem_error& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitFailed;
  } catch (const std::runtime_error& e) {  // the Slurm executor: sbatch missing or refusing the job
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitFailed;
  }
}

int collect(const StudyArgs& a) {
  std::error_code ec;
  if (!fs::exists(a.db_path, ec)) {
    std::cerr << "runout: error: --db: no results database at " << a.db_path << "\n";
    return kExitBadInput;
  }
  const fs::path work = a.work_dir.empty() ? campaigns::default_work_dir(a.db_path) : fs::path(a.work_dir);
  try {
    db::Store store(a.db_path, db::OpenMode::existing);
    if (!a.study_name.empty() && !store.study(a.study_name)) {
      std::cerr << "runout: error: --study = \"" << a.study_name << "\": no such study in " << a.db_path
                << "\n";
      return kExitBadInput;
    }
    const campaigns::CollectSummary c =
        campaigns::collect_slurm_runs(store, work, this_code(), a.study_name, std::cout);
    std::cout << "runout collect: " << c.done << " ingested, " << c.failed << " failed, " << c.interrupted
              << " ended unfinished (released: `runout run --executor slurm` resubmits them), " << c.waiting
              << " still queued or running in Slurm\n";
    return c.failed > 0 ? kExitFailed : kExitOk;
  } catch (const db::DbError& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace

std::vector<Command> add_campaign_commands(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  std::vector<Command> commands;

  Command v;
  v.app = app.add_subcommand("validate",
                             "Check a study file against campaigns/study.schema.json and the case model");
  v.app->add_option("study", args->study_path, "study JSON")->required();
  v.run = [args] { return validate(*args); };
  commands.push_back(v);

  Command p;
  p.app = app.add_subcommand("plan", "List each run of a study with what `runout run` would do and why");
  p.app->add_option("study", args->study_path, "study JSON")->required();
  p.app->add_option("--db", args->db_path, "results database (read if it exists; never created)")->required();
  p.app->add_flag("--rerun-stale", args->rerun_stale, "plan to rerun runs done by another code version");
  auto* plan_ranks =
      p.app->add_option("--ranks-per-run", args->ranks_per_run,
                        "MPI ranks per run: core-hours charged = ranks x the one-core estimate");
  p.run = [args, plan_ranks] { return plan(*args, plan_ranks->count() > 0); };
  commands.push_back(p);

  Command r;
  r.app = app.add_subcommand(
      "run",
      "Run a study: each run a child process in WORK/runs/<id>/, recorded in the database; "
      "resumes (done runs skipped, interrupted and failed ones rerun)");
  r.app->add_option("study", args->study_path, "study JSON")->required();
  r.app->add_option("--db", args->db_path, "results database (created if absent)")->required();
  r.app->add_option("--work", args->work_dir, "work directory (default: next to the database, <stem>.runs/)");
  r.app->add_option("--jobs,-j", args->jobs, "runs at once")->check(CLI::Range(1, 256));
  r.app
      ->add_option("--timeout", args->timeout_s,
                   "wall-time limit per run in seconds (overrides the study; default: the study's "
                   "run.timeout_s, else 10x the run's estimated cost, at least 3600)")
      ->default_str("")  // 0 here means unset
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  r.app->add_option("--lease", args->lease_s, "lease on a run, in seconds (renewed every lease/6)")
      ->check(finite_number())
      ->check(CLI::Range(1.0, 86400.0));
  r.app->add_flag("--rerun-stale", args->rerun_stale, "rerun runs done by another code version");
  r.app->add_flag("--no-column-cache", args->no_column_cache,
                  "prepare every run's column itself (default: shared between a volume and seed's runs)");
  r.app
      ->add_option("--progress-interval", args->progress_interval_s,
                   "seconds between progress lines in the output (each running run's t/tau_c, an ETA)")
      ->capture_default_str()
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  r.app->add_flag("--replace-study", args->replace_study,
                  "replace a study of the same name registered with another definition (default: refuse, "
                  "exit 2); runs no longer in it leave the study, their results stay");
  r.app->add_option("--executor", args->executor,
                    "local (default: child processes here) or slurm (one job array; docs/CLUSTER.md)");
  auto* ranks =
      r.app->add_option("--ranks-per-run", args->ranks_per_run,
                        "slurm: MPI ranks per run, through srun (default: the study's run.mpi_ranks)");
  auto* limit = r.app->add_option("--array-limit", args->array_limit,
                                  "slurm: at most this many tasks at once (--array=...%K)");
  r.app->add_option("--partition", args->partition, "slurm: sbatch --partition");
  r.app->add_option("--time", args->time_limit,
                    "slurm: sbatch --time per task (Slurm's format, e.g. 04:00:00)");
  r.app->add_flag("--no-wait", args->no_wait,
                  "slurm: submit and return; `runout collect` ingests the runs once their tasks end");
  r.run = [args, ranks, limit] { return run(*args, ranks->count() > 0, limit->count() > 0); };
  commands.push_back(r);

  Command c;
  c.app =
      app.add_subcommand("collect",
                         "Ingest the run directories of finished Slurm tasks (each once), without waiting; "
                         "release those Slurm no longer lists");
  c.app->add_option("--db", args->db_path, "results database")->required();
  c.app->add_option("--study", args->study_name, "only this study's runs");
  c.app->add_option("--work", args->work_dir, "work directory (default: next to the database, <stem>.runs/)");
  c.run = [args] { return collect(*args); };
  commands.push_back(c);
  return commands;
}

}  // namespace runout::cli
