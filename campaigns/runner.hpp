// The campaign runner: executes a study's runs as child processes (`runout simulate`), leases them through
// the results database, ingests each finished run in one transaction, and records failures with
// the tail of the child's stderr. Several runners may share a database; a killed runner's leases expire.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "campaigns/study.hpp"
#include "case/checkpoint_manifest.hpp"
#include "db/store.hpp"

namespace runout::campaigns {

struct RunnerOptions {
  std::filesystem::path db_path;
  std::filesystem::path work_dir;    // runs/<id>/ (one directory per run) and columns/ (prepared columns)
  std::filesystem::path executable;  // the runout binary the children run
  db::CodeVersion code;              // this build: a done run by another commit is stale
  int jobs = 1;
  std::optional<double> timeout_s;  // overrides the study's run.timeout_s
  bool rerun_stale = false;
  double lease_s = 60.0;       // a lease not renewed for this long expires
  double heartbeat_s = 10.0;   // lease renewal interval (< lease_s / 3)
  double kill_grace_s = 10.0;  // SIGTERM -> SIGKILL delay for a timed-out child
  bool progress_line = false;  // a live line on stderr (only on a terminal)
  bool share_columns = true;   // --column-dir for the children: a volume and seed's column is prepared once
  bool replace_study = false;  // a study of this name with another definition is replaced, not refused
  double progress_interval_s = 300.0;  // progress lines in the log (any output, a terminal or not)
};

/// The default work directory of a database: DB's directory / "<DB stem>.runs".
std::filesystem::path default_work_dir(const std::filesystem::path& db_path);

/// Which cases this build can run, asked of the executable itself (`runout resolve` on a case: a refusal
/// "not available" is a missing capability). One probe per distinct `fluid` value, cached.
class CapabilityProbe {
 public:
  explicit CapabilityProbe(std::filesystem::path executable) : executable_(std::move(executable)) {}
  /// nullopt when the build can run the case, else why not.
  std::optional<std::string> missing(const nlohmann::json& resolved_case);

 private:
  std::filesystem::path executable_;
  std::map<std::string, std::optional<std::string>> by_fluid_;
};

/// One line of `runout plan`.
struct PlanEntry {
  const PlannedRun* run = nullptr;
  std::string status;  // db::effective_status, or "new" when the database has no row
  db::Action action = db::Action::run;
  std::string reason;
};

/// What `runout run` would do now for each run of the study. Reads the database if it exists (never creates
/// or changes it).
std::vector<PlanEntry> plan_study(const Study& study, const std::filesystem::path& db_path,
                                  const db::CodeVersion& code, bool rerun_stale, CapabilityProbe& probe);
/// The plan, then the estimate per run and in total: core-hours (times `ranks_per_run` when > 0: what a
/// cluster charges for runs on that many ranks, no parallel speed-up assumed) and memory.
void print_plan(const Study& study, const std::vector<PlanEntry>& plan, std::ostream& out,
                int ranks_per_run = 0);

/// The estimated cost of a run (case/estimate.hpp, the estimate `runout plan` prints and the default timeout
/// is derived from): DEM atom-steps and, submerged, lattice node updates, preparation included, and the
/// seconds on one core they stand for at docs/PERFORMANCE.md's rates. The runner rescales each kind (dry,
/// submerged) by the runs it finished.
struct RunCost {
  bool submerged = false;
  double grain_steps = 0.0;
  double cell_updates = 0.0;
  double uncalibrated_s = 0.0;
  double seconds() const { return uncalibrated_s; }
};
/// From the resolved case alone (estimate_run); a case this build cannot plan costs next to nothing.
RunCost estimate_cost(const nlohmann::json& resolved_case);

/// Why a failed run failed, as `runout status` shows it: LAMMPS's "ERROR" line from the newest LAMMPS log of
/// the run directory (or from stderr), else runout's own diagnosis line on stderr ("runout: ..."), else the
/// last line of stderr that is not a banner rule; `log` is the file the line is in.
struct FailureDiagnosis {
  std::string line;  // empty when stderr is empty too
  std::filesystem::path log;
};
FailureDiagnosis diagnose_failure(const std::filesystem::path& run_dir);

/// "volume_cm3=10000 fluid=none seed=1": a run's varied values in the study's dimension order.
std::string labels_text(const nlohmann::json& labels, const std::vector<std::string>& order);

/// The OpenMP threads a child runs with: OMP_NUM_THREADS as the runner passes it on (1 when unset; a
/// checkpoint records its thread count, so a resume needs the same).
int child_omp_threads();

/// Makes `dir` ready for an attempt at `spec`: when an earlier attempt left a checkpoint this attempt can
/// continue from (its input.json byte-identical, written for this case, simulation code, `mpi_ranks` and
/// child_omp_threads()), the earlier outputs go but the checkpoint, the input and what was written before the
/// checkpoint, and the checkpoint is returned (the child is then run with --resume); otherwise the directory
/// is emptied and receives input.json. Throws std::runtime_error when input.json cannot be written.
std::optional<CheckpointInfo> prepare_run_directory(const std::filesystem::path& dir, const PlannedRun& spec,
                                                    const std::string& simulation_code, int mpi_ranks);

/// `runout simulate DIR/input.json --out DIR --quiet [--column-dir WORK/columns] [--resume]`, the executable
/// first: what a child runs, locally or as a Slurm task.
std::vector<std::string> simulate_arguments(const RunnerOptions& options, const std::filesystem::path& dir,
                                            bool resume);

/// A failed run's error text: `why` (exit status, signal, timeout), led by the diagnosis line of the run
/// directory when `diagnose`, then the tail of its stderr.
std::string failure_text(const std::filesystem::path& dir, std::string why, bool diagnose);

/// Registers the study and its runs in the store (db::StudyConflict when its name is held by another
/// definition and !replace_study) and says so in the log.
void register_study_runs(db::Store& store, const Study& study, bool replace_study, const std::string& runner,
                         const std::string& executor, std::ostream& log);

struct RunSummary {
  int executed = 0;  // children started by this runner
  int done = 0;      // of those, ingested
  int failed = 0;
  int not_available = 0;
  bool interrupted = false;  // SIGINT/SIGTERM: children stopped, leases released
  int unfinished = 0;        // Slurm executor: tasks that ended without an exit status (cancelled, preempted)
  int still_queued = 0;      // Slurm executor: tasks left in Slurm when the wait was interrupted
};

/// Registers the study, then runs every run it can lease (each at most once per invocation) with `jobs`
/// children at a time, until nothing is left to do or to wait for. Log lines go to `log`.
/// Throws db::StudyConflict (before any run) when the database holds the study's name with another
/// definition and !replace_study, db::DbError for an unusable database.
RunSummary run_study(const Study& study, const RunnerOptions& options, std::ostream& log);

}  // namespace runout::campaigns
