// The prepared column of a collapse: ballistic deposition, frictionless compaction, trim to H_i and
// relaxation with friction, shared through the column cache; the submerged set-up (the tank, the coupling
// and the coupled rest); and the instance rebuilt from a checkpoint, which repeats the column's commands.
#pragma once

#include <mpi.h>

#include <memory>
#include <string>
#include <vector>

#include "case/case_spec.hpp"
#include "case/dem_setup.hpp"
#include "collapse/checkpoint.hpp"
#include "collapse/collapse_state.hpp"
#include "collapse/lammps_session.hpp"
#include "collapse/submerged.hpp"

namespace runout {

/// Outcome of a relaxation under gravity.
struct RelaxResult {
  double time_s = 0.0;
  long long steps = 0;
  bool converged = false;       // KE / E_pot stayed below the threshold for the hold time before the limit
  double final_ke_ratio = 0.0;  // KE / E_pot at the end
};

/// How a column was obtained: prepared here without a cache, loaded from the cache, or prepared here and
/// stored in the cache.
enum class ColumnCache { off, hit, miss };
const char* to_string(ColumnCache c);

/// What the preparation found, stored beside the column's restart file (column.json) so that a run from the
/// cache reports the same preparation metrics as the run that prepared it.
struct ColumnRecord {
  std::size_t deposited = 0;        // discs deposited (with overfill)
  long long compaction_steps = 0;   // frictionless compaction of the overfilled deposit (fixed duration)
  RelaxResult relaxation;           // relaxation of the trimmed column with friction
  double preparation_wall_s = 0.0;  // wall time of the preparation where it was done (provenance only)
  std::string lammps_version;
  int mpi_ranks = 1;  // ranks that prepared it (the DEM state depends on the rank count)
};

/// A deposited, compacted, trimmed and relaxed column in a live LAMMPS instance: gate closed, grains at
/// rest, gravity on. The collapse removes fix `gate`; tests use it to check the column at rest.
///
/// Every column reaches the instance through its files (a LAMMPS restart with the contact histories of the
/// pair and of the wall fixes, and column.json): prepared -> saved -> loaded, whether it was just prepared or
/// found in the cache, so a cache hit and a miss give bit-identical runs.
struct PreparedColumn {
  std::unique_ptr<LammpsSession> lmp;
  std::size_t deposited = 0;       // discs deposited (with overfill)
  long long compaction_steps = 0;  // frictionless compaction of the overfilled deposit (fixed duration)
  RelaxResult relaxation;          // relaxation of the trimmed column with friction
  double wall_s = 0.0;             // wall time spent obtaining the column in this process
  bool next_run_needs_setup = false;
  ColumnCache cache = ColumnCache::off;
  std::string cache_key;    // empty when the cache is off
  std::string cache_entry;  // the cache directory used (empty when off)
};

/// Fix IDs of the walls: base (y = 0), left wall (x = 0), gate (x = L_i), end wall.
inline constexpr const char* kBaseFix = "base";
inline constexpr const char* kLeftWallFix = "left";
inline constexpr const char* kGateFix = "gate";
/// Fix ID of fix runout/psm_cuts (submerged runs on several ranks: the cuts re-set during the run).
inline constexpr const char* kPsmCutsFix = "cuts";

/// A deposited column stands behind a gate at L_i until the collapse; a column from a file has none.
inline bool has_gate(const CaseSpec& spec) { return !spec.column.from_file; }

/// Builds the column of `spec` (ballistic deposition, frictionless compaction, trim to H_i, relaxation with
/// friction). LAMMPS logs go to log_dir (none when empty).
/// Without a cache: prepares, saves into a private temporary directory, loads, removes it.
PreparedColumn prepare_column(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir);

/// Where prepared columns are shared: cache_dir/<key>/ (with several MPI ranks <key>-np<N>/, the DEM state
/// depends on the rank count). An empty cache_dir means no cache.
struct ColumnCacheOptions {
  std::string cache_dir;
  std::string key;  // preparation_key(resolved case, simulation-code fingerprint) (case/case_identity.hpp)
};

/// The column of `spec` from the cache when an entry for the key is there and complete, else prepared and
/// stored there atomically (written into a temporary directory, then renamed; when a concurrent run wins
/// the race, its entry is used). Without cache_dir, prepare_column.
PreparedColumn obtain_column(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir,
                             const ColumnCacheOptions& cache);

/// Prepares the column and writes dir/column.restart and dir/column.json (dir exists). Collective. A column
/// from a file (column.from_file) is placed as listed, at rest, without deposition, relaxation or gate.
ColumnRecord prepare_column_files(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir,
                                  const std::string& dir);

/// A live instance from dir/column.restart and dir/column.json. LAMMPS log to log_path (none if empty).
PreparedColumn load_column(const CaseSpec& spec, MPI_Comm comm, const std::string& dir,
                           const std::string& log_path);

/// Packing and dimensions of a column at rest (rank 0's gathered state).
struct ColumnStats {
  double packing_box = 0.0;   // disc area / (L_i H_i): the bounding box, as the authors measure it
  double packing_bulk = 0.0;  // disc area fraction inside 3 d_max of the walls and the top (NaN: too small)
  double height = 0.0;        // highest grain top [m]
  double length = 0.0;        // furthest grain edge [m]
};
ColumnStats column_stats(const GrainState& s, const CaseGeometry& geo);

/// Runs `steps` DEM steps of a continuing run (LAMMPS setup only when `needs_setup`, which it clears).
void run_steps(LammpsSession& lmp, long long steps, bool& needs_setup);

/// Submerged case (fluid water), over a prepared column in `lmp` (gate closed): widens the box to the tank,
/// moves the end wall to the tank's, sets the DEM step from the fluid step, adds the coupling fix and runs
/// the coupled rest (water.rest_tau_c) so that column and water settle together under the grains' weight
/// in water (buoyant unless water.buoyancy is false; no rest for a column from a file).
/// Returns the fluid plan; the rest's DEM steps in *rest_steps when given. One MPI rank.
FluidPlan submerge_column(const CaseSpec& spec, LammpsSession& lmp, bool& needs_setup,
                          long long* rest_steps = nullptr);

/// Kinetic energy of discs per metre of depth: 1/2 m v^2 + 1/2 (1/2 m r^2) omega^2 (disc inertia; LAMMPS's
/// compute erotate/sphere would use the sphere's 2/5). Potential m g y above the base. Only the discs of
/// `mask` when given.
Energies energies(const GrainState& s, const std::vector<bool>* mask, double g);

/// The collapse's LAMMPS instance as it was when `ckpt` was written (the gate removed; submerged, with the
/// coupling and its saved lattice and state, `plan` given). Checked against the checkpoint's fix list.
std::unique_ptr<LammpsSession> resume_instance(const CaseSpec& spec, MPI_Comm comm,
                                               const CheckpointInfo& ckpt, const std::string& lammps_log,
                                               const FluidPlan* plan);

}  // namespace runout
