// The Slurm executor of `runout run --executor slurm` and `runout collect`: a study's pending runs as ONE job
// array whose tasks run `runout simulate` into their run directories under the shared results root, and never
// open the SQLite database (its locking is not safe on network filesystems, and WAL needs one host). The
// submitting process, or `runout collect`, ingests each finished run directory once, through the same
// Store::complete the local runner uses. docs/CLUSTER.md.
//
// A run submitted to Slurm is leased in the database to "slurm:JOB_INDEX" (the attempt's runner column: its
// job id and array index are the attempt's provenance) for kSlurmLease_s, so that no local runner takes it
// while the task is queued; whoever collects releases the lease of a task that Slurm no longer lists and that
// left no exit status (cancelled, preempted, timed out): the run is then interrupted, its checkpoint kept,
// and the next submission resumes it.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "campaigns/runner.hpp"
#include "db/store.hpp"

namespace runout::campaigns {

inline constexpr const char* kSlurmHolderPrefix = "slurm:";
/// A week: longer than a task may queue and run on most clusters; a task that Slurm no longer lists is
/// released by the next `runout collect` or submission well before.
inline constexpr double kSlurmLease_s = 7 * 24 * 3600.0;
/// Files in a run directory: the task's exit status and wall time (written by the task when `runout simulate`
/// returns), and the task that runs it (written by the submitter: "JOB_INDEX resume|fresh").
inline constexpr const char* kTaskExitFile = "task_exit_status";
inline constexpr const char* kSlurmTaskFile = "slurm_task";
/// Under the work directory: one folder per submission, with the sbatch script and the index file.
inline constexpr const char* kSlurmDir = "slurm";

struct SlurmOptions {
  int ranks_per_run = 0;   // MPI ranks per run (srun -n N when > 1); 0: the study's run.mpi_ranks
  int array_limit = 0;     // at most this many tasks at once (--array=...%K); 0: no throttle
  std::string partition;   // sbatch --partition, when given
  std::string time_limit;  // sbatch --time, when given (Slurm's formats, e.g. 02:00:00)
  double poll_s = 2.0;     // seconds between looks at squeue and the run directories
  bool wait = true;        // wait for the tasks and ingest them (false: submit and return)
};

/// What squeue lists of this user's jobs now, one entry per array task ("123_4" -> "RUNNING"); `available`
/// is false (with why) when squeue is not on PATH or failed.
struct QueueSnapshot {
  bool available = false;
  std::string why;
  std::map<std::string, std::string> state_by_task;
};
QueueSnapshot query_queue();

/// sacct's state of ended tasks ("123_4" -> "CANCELLED by 0"), where accounting is configured; empty
/// otherwise (why says so).
std::map<std::string, std::string> query_accounting(const std::vector<std::string>& tasks, std::string& why);

/// "123_4" for a lease holder "slurm:123_4", nullopt for any other holder.
std::optional<std::string> slurm_task_of(const std::optional<std::string>& lease_holder);

/// Submits the study's runs that `runout run` would run now as one job array, then (options.wait) waits and
/// ingests each finished run. Throws std::runtime_error when sbatch is missing or refuses the job (no lease
/// is kept then), db::StudyConflict / db::DbError as run_study does.
RunSummary run_study_on_slurm(const Study& study, const RunnerOptions& options, const SlurmOptions& slurm,
                              std::ostream& log);

struct CollectSummary {
  int done = 0;                 // ingested now
  int failed = 0;               // the task's `runout simulate` failed (or its files did not ingest)
  int interrupted = 0;          // the task ended without an exit status: lease released, checkpoint kept
  int waiting = 0;              // still queued or running (or squeue unavailable: nothing can be said)
  int queued = 0, running = 0;  // of those waiting, as squeue lists them
  std::string queue_note;       // why squeue could not be asked (empty when it was)
};

/// `runout collect`: ingests every finished run held by a Slurm task (those of `study` only, when given),
/// once, without waiting; releases those whose task Slurm no longer lists. Run directories are
/// work_dir/runs/<id>/.
CollectSummary collect_slurm_runs(db::Store& store, const std::filesystem::path& work_dir,
                                  const db::CodeVersion& code, const std::string& study, std::ostream& log);

}  // namespace runout::campaigns
