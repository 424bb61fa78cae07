// The files a finished `runout simulate CASE --out DIR` leaves in DIR, parsed completely and checked before
// anything is written to the database (db/SCHEMA.md, "Ingest"): a malformed file is an IngestError naming
// the file, the line or key and the value, and the run is then recorded as failed, never half-ingested.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"

namespace runout::db {

class IngestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Metric {
  std::string name;
  std::optional<double> value;            // numbers; booleans as 0/1; nullopt for text (and JSON null)
  std::optional<std::string> text_value;  // text metrics (stop_reason)
  std::string unit;
  std::string description;
};

struct SeriesPoint {
  std::string name;  // a series.csv column other than t_tau_c
  double t_tau_c;
  double value;
};

struct ProfilePoint {
  double t_tau_c;
  bool from_final_state;
  double x_m;
  double h_m;
};

/// A grain at a snapshot time (OUT/snapshots/grains_t*.csv).
struct GrainSnapshotPoint {
  double t_tau_c;
  long long grain;  // the LAMMPS atom id
  double x_m, y_m, r_m, speed_m_s;
};

/// A block of the coarse fluid grid at a snapshot time (OUT/snapshots/fluid_t*.csv, submerged runs).
struct FluidSnapshotPoint {
  double t_tau_c, x_m, y_m, ux_m_s, uy_m_s, fluid_fraction;
};

struct RunFiles {
  std::vector<Metric> metrics;
  std::vector<SeriesPoint> series;
  std::vector<ProfilePoint> profiles;
  std::vector<GrainSnapshotSet> grain_snapshots;   // optional files: empty for runs without them
  std::vector<FluidSnapshotGrid> fluid_snapshots;  // one grid per snapshot time, ascending
  std::string provenance_json;                     // the provenance object, compact
};

/// Reads metrics.json, series.csv, profiles.csv and provenance.json from `run_dir` (all four must exist),
/// and the snapshot files in `run_dir`/snapshots/ where there are any.
RunFiles read_run_files(const std::filesystem::path& run_dir);

std::vector<Metric> parse_metrics_json(const std::string& text, const std::string& shown_name);
std::vector<SeriesPoint> parse_series_csv(const std::string& text, const std::string& shown_name);
std::vector<ProfilePoint> parse_profiles_csv(const std::string& text, const std::string& shown_name);
std::vector<GrainSnapshotPoint> parse_grain_snapshot_csv(const std::string& text,
                                                         const std::string& shown_name);
std::vector<FluidSnapshotPoint> parse_fluid_snapshot_csv(const std::string& text,
                                                         const std::string& shown_name);

}  // namespace runout::db
