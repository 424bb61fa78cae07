// `runout simulate CASE.json --out DIR`: one collapse case (collapse/collapse_run.hpp does the run); this
// file checks the input and the output directory before anything is written, finds a checkpoint to resume
// from and writes case.json (resolved) and provenance.json. Exit codes: 0 ok, 1 simulation failed, 2 bad
// input. The simulation-code fingerprint (cmake/git_version.cmake) covers this file.
#include <mpi.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/case_input.hpp"
#include "apps/commands.hpp"
#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "collapse/checkpoint.hpp"
#include "collapse/collapse_run.hpp"
#include "common/errors.hpp"
#include "common/run_layout.hpp"

#ifndef RUNOUT_VERSION
#define RUNOUT_VERSION "unknown"
#endif
#include "runout_git_version.hpp"  // RUNOUT_GIT_COMMIT, _DIRTY, RUNOUT_SIMULATION_CODE (generated at build time)
#ifndef RUNOUT_CXX_FLAGS
#define RUNOUT_CXX_FLAGS ""
#endif

namespace runout::cli {
namespace {

struct SimulateOptions {
  std::string case_path;
  std::string out_dir;
  std::string column_dir;
  bool dump = false;
  bool quiet = false;
  bool resume = false;
  bool other_ranks = false;  // --resume: accept a checkpoint of another rank or thread count
  bool force = false;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string hostname() {
  char buf[256] = {0};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw SimulationError("cannot write " + path.string());
}

/// The entries of `dir` that a run writes (common/run_layout.hpp): the outputs, logs, dumps, snapshots, fluid
/// fields and checkpoints. Other files (a campaign runner's input.json, progress and stream logs, or anything
/// the user keeps there) are not a run's and are never reported or removed.
std::vector<std::filesystem::path> run_outputs_in(const std::filesystem::path& dir) {
  using namespace run_layout;
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return found;
  const auto starts = [](const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; };
  const auto ends = [](const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const bool output = n == kCaseFile || n == kMetricsFile || n == kSeriesFile || n == kProfilesFile ||
                        n == kProvenanceFile || n == kDepositionLog || n == kRelaxationLog ||
                        n == kLammpsLog || n == kDumpDir || n == kSnapshotsDir ||
                        n == kFluidFieldSeriesFile ||
                        (starts(n, kFluidFieldPrefix) && ends(n, kFluidFieldExtension)) ||
                        n == kCheckpointDir || n == kCheckpointOldDir || starts(n, kCheckpointNewPrefix);
    if (output) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

/// Everything that can be wrong with the input, the output directory and a checkpoint to resume from is
/// found here, before anything is written (throws InputError). Fills `resolved`, `identity`, `checkpoint`.
CaseSpec check_simulate_input(const SimulateOptions& o, int ranks, nlohmann::json& resolved,
                              CheckpointIdentity& identity, std::optional<CheckpointInfo>& checkpoint) {
  const int rank = rank_of_world();
  CaseSpec spec = load_case(o.case_path, resolved);
  const std::filesystem::path out(o.out_dir);
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
    throw InputError("--out", "\"" + o.out_dir + "\"", "exists and is not a directory");
  if (rank == 0) std::filesystem::create_directories(out, ec);
  if (ec) throw InputError("--out", "\"" + o.out_dir + "\"", "cannot be created: " + ec.message());
  if (!o.column_dir.empty()) {
    const std::filesystem::path cdir(o.column_dir);
    if (std::filesystem::exists(cdir, ec) && !std::filesystem::is_directory(cdir, ec))
      throw InputError("--column-dir", "\"" + o.column_dir + "\"", "exists and is not a directory");
  }
  std::string no_checkpoint;  // --resume: why there is no checkpoint to continue
  identity = {run_id(resolved), code_version_for_keys(), ranks, omp_threads_here()};
  if (o.resume) {
    // A dry run's checkpoints are written on one rank only, a submerged run's on any number
    // (collapse_run.cpp; every rank refuses alike: no rank waits for another).
    if (ranks > 1 && spec.fluid != Fluid::water)
      throw InputError("--resume", std::to_string(ranks) + " MPI ranks",
                       "a dry run resumes on one MPI rank only (its checkpoints are written on one rank)");
    // A checkpoint of another case or code would continue another run: refused as bad input. Without one
    // (or with an incomplete one) the run starts from the beginning.
    checkpoint = find_checkpoint(out, &no_checkpoint);
    if (checkpoint) {
      const std::string mismatch = checkpoint_mismatch(*checkpoint, identity, o.other_ranks);
      if (!mismatch.empty()) throw InputError("--resume", "\"" + o.out_dir + "\"", mismatch);
    }
  }
  // Another run's outputs in --out would be overwritten in part and mixed with this run's (an old dump/
  // beside new metrics): refused unless this run resumes them (a matching checkpoint) or --force clears them.
  if (!checkpoint && !o.force) {
    const auto existing = run_outputs_in(out);
    if (!existing.empty()) {
      std::string names;
      for (std::size_t i = 0; i < existing.size() && i < 4; ++i)
        names += (i ? ", " : "") + existing[i].filename().string();
      if (existing.size() > 4) names += ", ...";
      throw InputError("--out", "\"" + o.out_dir + "\"",
                       "holds the outputs of another run (" + names + "): choose another directory, " +
                           (o.resume ? "--resume has no checkpoint to continue (" + no_checkpoint + ")"
                                     : std::string("pass --resume to continue its checkpoint")) +
                           ", or --force to replace them");
    }
  }
  if (o.resume && !checkpoint)
    std::cerr << "runout: --resume: " << no_checkpoint << "; starting from the beginning\n";
  return spec;
}

/// Where and how the run happens, written to provenance.json (completed by the run and at its end).
nlohmann::json start_provenance(int ranks, const nlohmann::json& resolved) {
  nlohmann::json provenance = {{"runout_version", RUNOUT_VERSION},
                               {"git_commit", RUNOUT_GIT_COMMIT},
                               {"git_dirty", RUNOUT_GIT_DIRTY},
                               {"simulation_code", RUNOUT_SIMULATION_CODE},
                               {"compiler", std::string("g++ ") + __VERSION__},
                               {"cxx_flags", RUNOUT_CXX_FLAGS},
                               {"host", hostname()},
                               {"start_utc", utc_now()}};
  provenance["mpi_ranks"] = ranks;
  provenance["threads"] = 1;  // LAMMPS runs one thread per rank (the package has no OPENMP styles)
  provenance["omp_num_threads_env"] = std::getenv("OMP_NUM_THREADS") ? std::getenv("OMP_NUM_THREADS") : "";
  provenance["seed"] = resolved["seed"];
  if (struct utsname os{}; uname(&os) == 0)
    provenance["os"] = std::string(os.sysname) + " " + os.release + " " + os.version + " " + os.machine;
  return provenance;
}

int simulate(const SimulateOptions& o) {
  const int rank = rank_of_world();
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  nlohmann::json resolved;
  CaseSpec spec{};
  CheckpointIdentity identity;
  std::optional<CheckpointInfo> checkpoint;
  try {
    spec = check_simulate_input(o, ranks, resolved, identity, checkpoint);
  } catch (const InputError& e) {
    if (rank == 0) std::cerr << "runout: error: " << o.case_path << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::filesystem::path out(o.out_dir);
  // --force: what an earlier run wrote goes before this one writes anything (nothing else in --out).
  if (o.force && rank == 0)
    for (const auto& p : run_outputs_in(out)) {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
      if (ec) {
        std::cerr << "runout: error: --force: cannot remove " << p.string() << ": " << ec.message() << "\n";
        if (ranks > 1) MPI_Abort(MPI_COMM_WORLD, kExitFailed);
        return kExitFailed;
      }
    }
  MPI_Barrier(MPI_COMM_WORLD);

  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json provenance = start_provenance(ranks, resolved);
  try {
    if (rank == 0) write_json(out / run_layout::kCaseFile, resolved);
    RunOptions options;
    options.out_dir = o.out_dir;
    options.dump = o.dump;
    options.progress = !o.quiet && isatty(STDERR_FILENO);
    // The campaign runner asks its children for a progress file (its live line shows t/tau_c).
    if (const char* progress_file = std::getenv("RUNOUT_PROGRESS_FILE"); progress_file && rank == 0)
      options.progress_file = progress_file;
    if (!o.column_dir.empty())
      options.column_cache = {o.column_dir, preparation_key(resolved, code_version_for_keys())};
    options.provenance = &provenance;
    options.identity = identity;
    options.resume = checkpoint ? &*checkpoint : nullptr;
    if (options.resume && !o.quiet && rank == 0)
      std::cerr << "runout: resuming from " << checkpoint->dir.string() << " at t = " << checkpoint->t_tau_c
                << " tau_c\n";
    const nlohmann::json metrics = run_collapse(spec, options);
    if (rank == 0) {
      provenance["end_utc"] = utc_now();
      provenance["wall_time_s"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      provenance["exit_status"] = kExitOk;
      write_json(out / run_layout::kProvenanceFile, provenance);
      if (!o.quiet) {
        for (const char* key :
             {"n_discs", "packing_fraction", "L_i", "H_i", "tau_c", "runout_norm", "height_norm",
              "ke_peak_norm", "t_ke_peak_tau_c", "ke_total_norm", "aoa_min_deg", "aoa_max_deg", "stop_reason",
              "t_end_tau_c_reached", "wall_time_s"})
          std::cout << "  " << key << " = " << metrics[key]["value"].dump() << " "
                    << metrics[key]["unit"].get<std::string>() << "\n";
        std::cout << "runout: wrote " << (out / run_layout::kMetricsFile).string() << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "runout: simulation failed: " << e.what() << "\n";
    if (ranks > 1) MPI_Abort(MPI_COMM_WORLD, kExitFailed);
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

Command add_simulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  Command c;
  c.app = app.add_subcommand("simulate",
                             "Run one collapse case; writes metrics.json, series.csv, "
                             "profiles.csv, case.json (resolved) and provenance.json to --out");
  CLI::App* sim = c.app;
  sim->add_option("case", o->case_path, "case JSON (see `runout case-doc`)")->required();
  sim->add_option("--out", o->out_dir,
                  "output directory (created if absent); one that holds another run's outputs is refused "
                  "unless --resume continues its checkpoint or --force is given")
      ->required();
  sim->add_option("--column-dir", o->column_dir,
                  "share prepared columns: load CDIR/<key>/ when there, else prepare and store it (the key "
                  "hashes every input of the preparation and the code version)");
  sim->add_flag(
      "--dump", o->dump,
      "also write grain frames (LAMMPS text dumps with ITEM: TIME) to OUT/dump/grains_t<t>.txt at "
      "t = 0 and every output.dump_interval_tau_c, and a submerged run's fluid fields at the profile "
      "times too");
  sim->add_flag("--quiet", o->quiet, "print nothing on success");
  sim->add_flag(
      "--resume", o->resume,
      "continue from OUT/checkpoint (output.checkpoint_interval_tau_c) when it is there and belongs to "
      "this case and code (else exit 2); without one, start from the beginning");
  sim->add_flag("--other-ranks", o->other_ranks,
                "with --resume, a submerged run: continue a checkpoint written on another MPI rank count or "
                "OpenMP thread count (the checkpoint holds the whole state in one rank's format; the "
                "continuation sums forces in another order, so it is not bit-identical to an uninterrupted "
                "run on either count; provenance.json records the checkpoint's counts)")
      ->needs("--resume");
  CLI::Option* force = sim->add_flag(
      "--force", o->force,
      "replace another run's outputs in OUT: removes what a run writes there (outputs, logs, dump/, "
      "snapshots/, fluid fields, checkpoints) before starting; other files stay");
  force->excludes("--resume");
  c.needs_mpi = true;  // drives LAMMPS; may run under mpirun
  c.run = [o] { return simulate(*o); };
  return c;
}

}  // namespace runout::cli
