// The compact form of a grain snapshot in the results database (db/SCHEMA.md, `grain_snapshot_sets`, schema
// version 3): one row per run and snapshot time with the atom ids as int32 and the grains' centre, radius
// and speed as float32 BLOBs (20 bytes a grain), instead of one row per grain (~126 bytes with the run id in
// its key). float32 rounds each value to 2^-24 relative: 0.2 um at 3 m from the tank's wall, against grain
// radii of 0.7 mm and more, for drawing the paper's Figures 2, 8 and 9.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/sqlite.hpp"

namespace runout::db {

struct GrainSnapshotPoint;  // db/run_files.hpp, which holds the sets of a run's files

/// Every grain of one snapshot time, by ascending atom id.
struct GrainSnapshotSet {
  double t_tau_c = 0.0;
  std::vector<std::int32_t> grain;  // LAMMPS atom ids (32-bit tags), ascending
  std::vector<float> x_m, y_m, r_m, speed_m_s;
};

/// The points of several snapshot times, one set per time by ascending time, each by ascending id. Throws
/// IngestError (naming `shown`) for an atom id beyond int32 or one that appears twice at one time.
std::vector<GrainSnapshotSet> grain_sets_from_points(const std::vector<GrainSnapshotPoint>& points,
                                                     const std::string& shown);

/// Inserts one set as one row of grain_snapshot_sets (the caller holds the transaction).
void insert_grain_snapshot(const Connection& connection, const std::string& run_id,
                           const GrainSnapshotSet& set);
/// Every grain snapshot of a run, by ascending time; an array whose length is not n is a DbError.
std::vector<GrainSnapshotSet> load_grain_snapshots(const Connection& connection, const std::string& run_id);

}  // namespace runout::db
