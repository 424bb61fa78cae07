// The layout of a run directory: every file and folder name that `runout simulate --out DIR` and the
// campaign runner write there, and that the database ingest (db/run_files.cpp), the runner's clean-up of an
// earlier attempt (campaigns/runner.cpp) and the CLI read. One place, so a name changes everywhere at once.
// Plain constants and name formatting: no LAMMPS, no lattice, no database (db/ includes it).
//
//   DIR/case.json              the resolved case (rerunning it reproduces the run)
//   DIR/metrics.json           {name: {value, unit, description}} (docs/METRICS.md)
//   DIR/series.csv             one row per sample
//   DIR/profiles.csv           free-surface profiles at the profile times
//   DIR/provenance.json        code version, compiler, host, ranks, threads, times, the column's origin
//   DIR/lammps*.log            LAMMPS logs: deposition, relaxation, and the rest of the run
//   DIR/dump/grains_t<t>.txt   grain frames in the LAMMPS dump format (--dump)
//   DIR/snapshots/grains_t<t>.csv, fluid_t<t>.csv   flow snapshots at the profile times
//   DIR/fluid_t<t>.vti         submerged: fluid fields at water.vti_times_tau_c (and the profile times with
//   --dump) DIR/fluid.pvd              submerged: the ParaView time series of those .vti files
//   DIR/checkpoint/            the latest checkpoint (collapse/checkpoint.hpp), removed when the run ends
//   DIR/input.json, progress, stdout.log, stderr.log   a campaign runner's run directory only
#pragma once

#include <cstdio>
#include <string>

namespace runout::run_layout {

// The outputs of a run (runout simulate --out DIR).
inline constexpr const char* kCaseFile = "case.json";
inline constexpr const char* kMetricsFile = "metrics.json";
inline constexpr const char* kSeriesFile = "series.csv";
inline constexpr const char* kProfilesFile = "profiles.csv";
inline constexpr const char* kProvenanceFile = "provenance.json";

// LAMMPS logs: the deposition and compaction, the relaxation, and the rest of the run (the collapse; a
// resumed run appends to it).
inline constexpr const char* kDepositionLog = "lammps-deposition.log";
inline constexpr const char* kRelaxationLog = "lammps-relaxation.log";
inline constexpr const char* kLammpsLog = "lammps.log";

// Grain frames for visualisation (--dump), one file per frame in the LAMMPS text dump format:
// DIR/dump/grains_t000.250.txt (t/tau_c in the name, as the other timed files).
inline constexpr const char* kDumpDir = "dump";
inline constexpr const char* kDumpFramePrefix = "grains_t";
inline constexpr const char* kDumpFrameExtension = ".txt";

// Flow snapshots at the profile times, one file per time and kind: DIR/snapshots/grains_t012.500.csv.
inline constexpr const char* kSnapshotsDir = "snapshots";
inline constexpr const char* kGrainSnapshotPrefix = "grains_t";
inline constexpr const char* kFluidSnapshotPrefix = "fluid_t";
inline constexpr const char* kSnapshotExtension = ".csv";

// Per-grain states at output.grain_states_tau_c (runout crosscheck reads them): DIR/grain_states/
// state_t003.000.csv.
inline constexpr const char* kGrainStatesDir = "grain_states";
inline constexpr const char* kGrainStatePrefix = "state_t";

// Fluid fields of a submerged run: DIR/fluid_t003.000.vti.
inline constexpr const char* kFluidFieldPrefix = "fluid_t";
inline constexpr const char* kFluidFieldExtension = ".vti";
// Their ParaView time series ("Collection" file): each .vti with its t/tau_c.
inline constexpr const char* kFluidFieldSeriesFile = "fluid.pvd";

/// `prefix` + the time as %07.3f + `extension`: "grains_t012.500.csv" (the names sort by time).
inline std::string timed_file_name(const char* prefix, double t_tau_c, const char* extension) {
  char name[96];
  std::snprintf(name, sizeof name, "%s%07.3f%s", prefix, t_tau_c, extension);
  return name;
}
inline std::string grain_snapshot_name(double t_tau_c) {
  return timed_file_name(kGrainSnapshotPrefix, t_tau_c, kSnapshotExtension);
}
inline std::string grain_state_name(double t_tau_c) {
  return timed_file_name(kGrainStatePrefix, t_tau_c, kSnapshotExtension);
}
inline std::string fluid_snapshot_name(double t_tau_c) {
  return timed_file_name(kFluidSnapshotPrefix, t_tau_c, kSnapshotExtension);
}
inline std::string fluid_field_name(double t_tau_c) {
  return timed_file_name(kFluidFieldPrefix, t_tau_c, kFluidFieldExtension);
}
inline std::string dump_frame_name(double t_tau_c) {
  return timed_file_name(kDumpFramePrefix, t_tau_c, kDumpFrameExtension);
}

// The checkpoint of the collapse (collapse/checkpoint.hpp says what each file holds).
inline constexpr const char* kCheckpointDir = "checkpoint";
inline constexpr const char* kCheckpointRestart = "lammps.restart";
inline constexpr const char* kCheckpointLattice = "lattice.lbm";
inline constexpr const char* kCheckpointCoupling = "coupling.json";
inline constexpr const char* kCheckpointState = "state.json";
inline constexpr const char* kCheckpointManifest = "manifest.json";
inline constexpr const char* kCheckpointOldDir = ".checkpoint-old";  // the previous one during a replacement
inline constexpr const char* kCheckpointNewPrefix = ".checkpoint-new-";  // one being written

// A prepared column (a column-cache entry, or a private temporary directory without a cache).
inline constexpr const char* kColumnRestartFile = "column.restart";
inline constexpr const char* kColumnRecordFile = "column.json";

// What the campaign runner adds to a run directory: the case it hands the child, the child's progress
// ("t_tau_c t_end_tau_c", replaced atomically) and its standard streams.
inline constexpr const char* kInputFile = "input.json";
inline constexpr const char* kProgressFile = "progress";
inline constexpr const char* kStdoutLog = "stdout.log";
inline constexpr const char* kStderrLog = "stderr.log";

// The campaign runner's work directory (by default <database stem>.runs beside the database):
// WORK/runs/<run id>/ (run directories), WORK/columns/ (the shared column cache).
inline constexpr const char* kWorkDirSuffix = ".runs";
inline constexpr const char* kWorkRunsDir = "runs";
inline constexpr const char* kWorkColumnsDir = "columns";

}  // namespace runout::run_layout
