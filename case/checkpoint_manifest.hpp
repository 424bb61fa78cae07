// The on-disk side of the collapse's checkpoints (OUT/checkpoint/, collapse/checkpoint.hpp): the file
// names, what a checkpoint must agree with to be continued, finding a complete one, and replacing or
// removing it. Plain C++ (filesystem and JSON): the campaign runner decides from it whether a child can
// resume, without linking LAMMPS. Writing and restoring a checkpoint of a live instance stays in
// collapse/checkpoint.cpp.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/run_layout.hpp"

namespace runout {

// The names are the run directory's (common/run_layout.hpp).
using run_layout::kCheckpointCoupling;
using run_layout::kCheckpointDir;
using run_layout::kCheckpointLattice;
using run_layout::kCheckpointManifest;
using run_layout::kCheckpointRestart;
using run_layout::kCheckpointState;

/// The manifest's "format": a checkpoint of another format is not continued.
inline constexpr const char* kCheckpointFormat = "runout collapse checkpoint 1";

/// What a checkpoint must agree with to continue a run bit-identically.
struct CheckpointIdentity {
  std::string case_id;       // run_id(resolved case): SHA-256 of its canonical JSON
  std::string code_version;  // code_key(simulation-code fingerprint) (case/case_identity.hpp)
  int mpi_ranks = 1;
  int omp_threads = 1;  // lbmcore sums the per-thread particle loads: the sum depends on the thread count
};

/// OpenMP threads a fluid step of this process would use (1 without OpenMP).
int omp_threads_here();

/// A complete checkpoint of an output directory.
struct CheckpointInfo {
  std::filesystem::path dir;  // OUT/checkpoint
  nlohmann::json manifest;
  double t_tau_c = 0.0;  // the sample it was taken at
};

/// OUT/checkpoint when it is there and complete: the manifest parses and every file it lists is there with
/// its size. First completes a replacement that a kill interrupted (OUT/.checkpoint-old back into place).
/// std::nullopt otherwise; *why (when given) then says what was wrong with a directory that was there.
std::optional<CheckpointInfo> find_checkpoint(const std::filesystem::path& out_dir,
                                              std::string* why = nullptr);

/// Empty when `ckpt` continues a run of `id`; otherwise one line naming what differs, with both values.
/// `other_decomposition`: a checkpoint of another MPI rank or OpenMP thread count continues the run too (the
/// files are those of one rank, gathered, whatever count wrote them), but not bit for bit: the resumed run
/// sums loads and forces in another order from there on (`runout simulate --resume --other-ranks`).
std::string checkpoint_mismatch(const CheckpointInfo& ckpt, const CheckpointIdentity& id,
                                bool other_decomposition = false);

/// Removes OUT/checkpoint and the temporaries of an interrupted write.
void remove_checkpoint(const std::filesystem::path& out_dir);

/// A fresh, empty directory beside OUT/checkpoint to write the next checkpoint into (after removing those
/// that a killed process left). Throws SimulationError when it cannot be made.
std::filesystem::path new_checkpoint_dir(const std::filesystem::path& out_dir);

/// Replaces OUT/checkpoint by `fresh` (a complete checkpoint directory made by new_checkpoint_dir) so that
/// at every instant a complete checkpoint is in place or beside it (find_checkpoint puts it back).
void publish_checkpoint(const std::filesystem::path& fresh, const std::filesystem::path& out_dir);

/// Reads a JSON file of a checkpoint; std::runtime_error naming the file when it cannot be read or parsed.
nlohmann::json read_checkpoint_json(const std::filesystem::path& path);

}  // namespace runout
