#include "db/grain_set.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "db/blob_codec.hpp"
#include "db/run_files.hpp"

namespace runout::db {

std::vector<GrainSnapshotSet> grain_sets_from_points(const std::vector<GrainSnapshotPoint>& points,
                                                     const std::string& shown) {
  std::map<double, std::map<long long, const GrainSnapshotPoint*>> by_time;
  for (const GrainSnapshotPoint& p : points) {
    if (p.grain < 0 || p.grain > std::numeric_limits<std::int32_t>::max())
      throw IngestError(shown + ": grain " + std::to_string(p.grain) + " is not a 32-bit atom id");
    if (!by_time[p.t_tau_c].emplace(p.grain, &p).second)
      throw IngestError(shown + ": grain " + std::to_string(p.grain) + " appears twice at t_tau_c " +
                        std::to_string(p.t_tau_c));
  }
  std::vector<GrainSnapshotSet> sets;
  for (const auto& [t, grains] : by_time) {
    GrainSnapshotSet set;
    set.t_tau_c = t;
    for (const auto& [id, p] : grains) {
      set.grain.push_back(static_cast<std::int32_t>(id));
      // Round to nearest (IEEE 754): relative error <= 2^-24 of each value.
      set.x_m.push_back(static_cast<float>(p->x_m));
      set.y_m.push_back(static_cast<float>(p->y_m));
      set.r_m.push_back(static_cast<float>(p->r_m));
      set.speed_m_s.push_back(static_cast<float>(p->speed_m_s));
    }
    sets.push_back(std::move(set));
  }
  return sets;
}

void insert_grain_snapshot(const Connection& connection, const std::string& run_id,
                           const GrainSnapshotSet& set) {
  connection
      .prepare(
          "INSERT INTO grain_snapshot_sets (run_id, t_tau_c, n, grain, x_m, y_m, r_m, speed_m_s) VALUES (?, "
          "?, ?, "
          "?, ?, ?, ?, ?)")
      .bind(1, run_id)
      .bind(2, set.t_tau_c)
      .bind(3, set.grain.size())
      .bind_blob(4, encode_int32(set.grain))
      .bind_blob(5, encode_float32(set.x_m))
      .bind_blob(6, encode_float32(set.y_m))
      .bind_blob(7, encode_float32(set.r_m))
      .bind_blob(8, encode_float32(set.speed_m_s))
      .run();
}

std::vector<GrainSnapshotSet> load_grain_snapshots(const Connection& connection, const std::string& run_id) {
  Statement s = connection.prepare(
      "SELECT t_tau_c, n, grain, x_m, y_m, r_m, speed_m_s FROM grain_snapshot_sets WHERE run_id = ? ORDER BY "
      "t_tau_c");
  s.bind(1, run_id);
  std::vector<GrainSnapshotSet> sets;
  while (s.step()) {
    GrainSnapshotSet set;
    set.t_tau_c = s.column_double(0);
    const auto n = static_cast<std::size_t>(s.column_int64(1));
    const std::string where =
        connection.path() + " grain_snapshot_sets run " + run_id + " t_tau_c " + std::to_string(set.t_tau_c);
    set.grain = decode_int32(s.column_blob(2), where);
    set.x_m = decode_float32(s.column_blob(3), where);
    set.y_m = decode_float32(s.column_blob(4), where);
    set.r_m = decode_float32(s.column_blob(5), where);
    set.speed_m_s = decode_float32(s.column_blob(6), where);
    for (const std::size_t size :
         {set.grain.size(), set.x_m.size(), set.y_m.size(), set.r_m.size(), set.speed_m_s.size()})
      if (size != n) throw DbError(where, "read", "an array's length differs from n = " + std::to_string(n));
    sets.push_back(std::move(set));
  }
  return sets;
}

}  // namespace runout::db
