// One granular column collapse, end to end: ballistic deposition, relaxation, gate removal, the run, and
// the paper's measurements (front, height, kinetic energy, free surface, angle of attack).
#pragma once

#include <mpi.h>

#include <nlohmann/json.hpp>
#include <string>

#include "collapse/case_spec.hpp"
#include "collapse/dem_setup.hpp"
#include "collapse/lammps_session.hpp"

namespace runout {

/// Outcome of a relaxation under gravity.
struct RelaxResult {
  double time_s = 0.0;
  long long steps = 0;
  bool converged = false;       // KE / E_pot stayed below the threshold for the hold time before the limit
  double final_ke_ratio = 0.0;  // KE / E_pot at the end
};

/// A deposited, compacted, trimmed and relaxed column in a live LAMMPS instance: gate closed, grains at
/// rest, gravity on. The collapse removes fix `gate`; tests use it to check the column at rest.
struct PreparedColumn {
  std::unique_ptr<LammpsSession> lmp;
  std::size_t deposited = 0;       // discs deposited (with overfill)
  long long compaction_steps = 0;  // frictionless compaction of the overfilled deposit (fixed duration)
  RelaxResult relaxation;          // relaxation of the trimmed column with friction
  double wall_s = 0.0;
  bool next_run_needs_setup = false;
};

/// Fix IDs of the walls: base (y = 0), left wall (x = 0), gate (x = L_i), end wall.
inline constexpr const char* kBaseFix = "base";
inline constexpr const char* kLeftWallFix = "left";
inline constexpr const char* kGateFix = "gate";

/// Builds the column of `spec` (ballistic deposition, frictionless compaction, trim to H_i, relaxation with
/// friction). LAMMPS logs go to log_dir (none when empty).
PreparedColumn prepare_column(const CaseSpec& spec, MPI_Comm comm, const std::string& log_dir);

/// Packing and dimensions of a column at rest (rank 0's gathered state).
struct ColumnStats {
  double packing_box = 0.0;   // disc area / (L_i H_i): the bounding box, as the authors measure it
  double packing_bulk = 0.0;  // disc area fraction 3 d_max (by centre) away from the walls and the top
  double height = 0.0;        // highest grain top [m]
  double length = 0.0;        // furthest grain edge [m]
};
ColumnStats column_stats(const GrainState& s, const CaseGeometry& geo);

/// Runs `steps` DEM steps of a continuing run (LAMMPS setup only when `needs_setup`, which it clears).
void run_steps(LammpsSession& lmp, long long steps, bool& needs_setup);

struct RunOptions {
  std::string out_dir;    // exists and is writable (the CLI checks it before anything is computed)
  bool dump = false;      // LAMMPS dumps for visualisation in out_dir/dump/
  bool progress = false;  // a progress line on stderr
  MPI_Comm comm = MPI_COMM_WORLD;
};

/// Runs the case and writes out_dir/{metrics.json, series.csv, profiles.csv, lammps.log}. The resolved case
/// (out_dir/case.json) is the caller's to write. Returns the metrics (rank 0; empty elsewhere).
/// Throws SimulationError when the run cannot produce trustworthy numbers.
nlohmann::json run_collapse(const CaseSpec& spec, const RunOptions& options);

}  // namespace runout
