// The compact snapshots (db/blob_codec.hpp, db/fluid_grid.hpp, db/grain_set.hpp; schema version 3): the
// float32/int32 encoding round trip and its stated precision, the grid built from a snapshot file's blocks,
// the grain sets, and the migration of a version 2 database (generated here) whose grain_snapshots and
// fluid_snapshots rows become one row per run and time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "db/blob_codec.hpp"
#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"
#include "db/migrate.hpp"
#include "db_test_support.hpp"

namespace runout::db::testing {
namespace {

// Rounding a double to the nearest float32 (24-bit significand) errs by at most half an ulp: 2^-24 of the
// value, for values in float32's normal range (velocities of 1e-30 m/s and more are).
const double kFloat32Relative = std::ldexp(1.0, -24);  // 5.96e-8

TEST(BlobCodec, Float32AndInt32BytesRoundTripBitForBit) {
  const std::vector<float> values = {0.0f,    -0.0f,    1.0f,   -0.02f,
                                     3.4e38f, 1.2e-38f, 1e-45f, std::numeric_limits<float>::infinity()};
  const std::string bytes = encode_float32(values);
  EXPECT_EQ(bytes.size(), values.size() * kBlobBytesPerValue);
  EXPECT_EQ(bytes.size(), values.size() * 4);
  // Little-endian IEEE 754 binary32, whatever the host: 1.0f is 0x3f800000.
  EXPECT_EQ(bytes.substr(8, 4), std::string("\x00\x00\x80\x3f", 4));
  const std::vector<float> back = decode_float32(bytes, "test");
  ASSERT_EQ(back.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    EXPECT_EQ(back[k], values[k]) << k;
    EXPECT_EQ(std::signbit(back[k]), std::signbit(values[k])) << k;
  }
  EXPECT_THROW(decode_float32(bytes.substr(0, 6), "test"), DbError);
  const std::vector<std::int32_t> ids = {0, 1, -1, 2147483647, -2147483647 - 1, 305419896};
  const std::string id_bytes = encode_int32(ids);
  EXPECT_EQ(id_bytes.substr(20, 4), std::string("\x78\x56\x34\x12", 4));  // 0x12345678, little-endian
  EXPECT_EQ(decode_int32(id_bytes, "test"), ids);
}

TEST(GrainSet, StoredGrainsAreTheFileWithinFloat32RoundingByAtomId) {
  TempDir dir;
  Connection db(dir / "r.db", OpenMode::create);
  migrate(db);
  db.exec("INSERT INTO runs (id, case_json, status) VALUES ('r1', '{}', 'done')");
  std::vector<GrainSnapshotPoint> points;
  for (const double t : {3.0, 0.0})
    for (long long id = 40; id >= 1; --id)  // any order: sets are by time, then atom id
      points.push_back({t, id * 7, 0.3 + 2.2 * std::sin(0.37 * id) / 3.0, 0.0014 * id / 7.0,
                        0.0007 + 1e-5 * (id % 9) / 3.0, t * 0.11 * std::cos(1.3 * id) / 7.0});
  for (const GrainSnapshotSet& set : grain_sets_from_points(points, "test"))
    insert_grain_snapshot(db, "r1", set);
  Statement size =
      db.prepare("SELECT n, length(grain), length(x_m) FROM grain_snapshot_sets WHERE t_tau_c = 3");
  ASSERT_TRUE(size.step());
  EXPECT_EQ(size.column_int64(0), 40);
  EXPECT_EQ(size.column_int64(1), 4 * 40);  // 4 bytes per value: a property of the encoding
  EXPECT_EQ(size.column_int64(2), 4 * 40);

  const std::vector<GrainSnapshotSet> sets = load_grain_snapshots(db, "r1");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].t_tau_c, 0.0);
  EXPECT_EQ(sets[1].t_tau_c, 3.0);
  for (const GrainSnapshotPoint& p : points) {
    const GrainSnapshotSet& set = sets[p.t_tau_c == 0.0 ? 0 : 1];
    const std::size_t k = static_cast<std::size_t>(p.grain / 7 - 1);
    ASSERT_EQ(set.grain[k], p.grain);
    EXPECT_LE(std::abs(set.x_m[k] - p.x_m), kFloat32Relative * std::abs(p.x_m)) << p.grain;
    EXPECT_LE(std::abs(set.y_m[k] - p.y_m), kFloat32Relative * std::abs(p.y_m)) << p.grain;
    EXPECT_LE(std::abs(set.r_m[k] - p.r_m), kFloat32Relative * std::abs(p.r_m)) << p.grain;
    EXPECT_LE(std::abs(set.speed_m_s[k] - p.speed_m_s), kFloat32Relative * std::abs(p.speed_m_s)) << p.grain;
  }
  std::vector<GrainSnapshotPoint> too_big = {{1.0, 2147483648LL, 0.1, 0.1, 0.001, 0.0}};
  EXPECT_THROW(grain_sets_from_points(too_big, "test"), IngestError);
}

/// A `nx` x `ny` grid of blocks at time t: centres (x0 + i d, y0 + j d), velocities of magnitude ~scale with
/// values that no float32 holds exactly, fluid fraction in [0, 1].
std::vector<FluidSnapshotPoint> field(double t, int nx, int ny, double x0, double y0, double d,
                                      double scale) {
  std::vector<FluidSnapshotPoint> points;
  for (int j = ny - 1; j >= 0; --j)  // any order: the grid sorts them
    for (int i = 0; i < nx; ++i)
      points.push_back({t, x0 + i * d, y0 + j * d, scale * std::sin(0.7 * i + 0.3 * j + t) / 3.0,
                        -scale * std::cos(0.2 * i - 0.9 * j) / 7.0, (i + j) % 5 / 4.0});
  return points;
}

TEST(FluidGrid, StoredFieldIsTheFileWithinFloat32Rounding) {
  TempDir dir;
  Connection db(dir / "r.db", OpenMode::create);
  migrate(db);
  db.exec("INSERT INTO runs (id, case_json, status) VALUES ('r1', '{}', 'done')");
  const int nx = 37, ny = 11;
  const std::vector<FluidSnapshotPoint> points = field(3.0, nx, ny, 0.0008, 0.0008, 0.0016, 0.25);
  const FluidSnapshotGrid grid = fluid_grid_from_points(points, "test");
  insert_fluid_snapshot(db, "r1", grid);
  // 4 bytes per value and field: a property of the encoding, not a size benchmark.
  Statement size = db.prepare(
      "SELECT length(ux_m_s), length(uy_m_s), length(fluid_fraction) FROM fluid_snapshot_grids WHERE run_id "
      "= "
      "'r1'");
  ASSERT_TRUE(size.step());
  for (int c = 0; c < 3; ++c) EXPECT_EQ(size.column_int64(c), 4 * nx * ny);

  const std::vector<FluidSnapshotGrid> loaded = load_fluid_snapshots(db, "r1");
  ASSERT_EQ(loaded.size(), 1u);
  const FluidSnapshotGrid& g = loaded[0];
  EXPECT_EQ(g.t_tau_c, 3.0);
  ASSERT_EQ(g.nx, nx);
  ASSERT_EQ(g.ny, ny);
  EXPECT_DOUBLE_EQ(g.x0_m, 0.0008);
  EXPECT_DOUBLE_EQ(g.y0_m, 0.0008);
  EXPECT_NEAR(g.dx_m, 0.0016, 1e-15);
  EXPECT_NEAR(g.dy_m, 0.0016, 1e-15);
  for (const FluidSnapshotPoint& p : points) {
    const int i = static_cast<int>(std::lround((p.x_m - g.x0_m) / g.dx_m));
    const int j = static_cast<int>(std::lround((p.y_m - g.y0_m) / g.dy_m));
    const std::size_t k = static_cast<std::size_t>(j) * nx + i;
    EXPECT_NEAR(g.x0_m + i * g.dx_m, p.x_m, 1e-12);
    EXPECT_NEAR(g.y0_m + j * g.dy_m, p.y_m, 1e-12);
    // Relative 2^-24 of each value (so of the field's scale too); 0 and the fractions k/4 are exact.
    EXPECT_LE(std::abs(g.ux_m_s[k] - p.ux_m_s), kFloat32Relative * std::abs(p.ux_m_s)) << i << "," << j;
    EXPECT_LE(std::abs(g.uy_m_s[k] - p.uy_m_s), kFloat32Relative * std::abs(p.uy_m_s)) << i << "," << j;
    EXPECT_EQ(g.fluid_fraction[k], p.fluid_fraction) << i << "," << j;
  }
}

TEST(FluidGrid, MissingBlocksAreCoveredAndOffGridOrMixedTimesAreRefused) {
  std::vector<FluidSnapshotPoint> points = field(1.0, 4, 3, 0.002, 0.001, 0.002, 0.1);
  points.erase(points.begin() + 5);  // one block without a line: stored covered, as the figures drew it
  const FluidSnapshotGrid grid = fluid_grid_from_points(points, "test");
  ASSERT_EQ(grid.nx * grid.ny, 12);
  std::size_t covered = 0;
  for (std::size_t k = 0; k < 12; ++k)
    if (grid.fluid_fraction[k] == 0.0f && grid.ux_m_s[k] == 0.0f && grid.uy_m_s[k] == 0.0f) ++covered;
  EXPECT_GE(covered, 1u);

  std::vector<FluidSnapshotPoint> off = field(1.0, 4, 3, 0.002, 0.001, 0.002, 0.1);
  off[2].x_m += 0.3 * 0.002;  // 0.3 spacings off its centre
  try {
    fluid_grid_from_points(off, "fluid_t001.000.csv");
    ADD_FAILURE() << "an off-grid block was accepted";
  } catch (const IngestError& e) {
    EXPECT_NE(std::string(e.what()).find("fluid_t001.000.csv: x_m ="), std::string::npos) << e.what();
  }
  std::vector<FluidSnapshotPoint> mixed = field(1.0, 2, 2, 0.0, 0.0, 0.1, 0.1);
  mixed[1].t_tau_c = 2.0;
  EXPECT_THROW(fluid_grid_from_points(mixed, "test"), IngestError);
  EXPECT_EQ(fluid_grids_from_points(mixed, "test").size(), 2u);  // grouped by time, one grid each
}

/// A database of schema version 2 (the migrations up to it, applied by hand) with one run.
void make_version2(Connection& db) {
  for (const Migration& m : migrations())
    if (m.version <= 2) db.exec(m.sql);
  db.exec("PRAGMA user_version = 2");
  db.exec("INSERT INTO runs (id, case_json, status) VALUES ('old', '{}', 'done')");
}

void insert_version2_rows(Connection& db, const std::vector<FluidSnapshotPoint>& points) {
  Statement row = db.prepare(
      "INSERT INTO fluid_snapshots (run_id, t_tau_c, x_m, y_m, ux_m_s, uy_m_s, fluid_fraction) VALUES "
      "('old', "
      "?, ?, ?, ?, ?, ?)");
  for (const FluidSnapshotPoint& p : points) {
    row.bind(1, p.t_tau_c).bind(2, p.x_m).bind(3, p.y_m).bind(4, p.ux_m_s).bind(5, p.uy_m_s);
    row.bind(6, p.fluid_fraction).run();
    row.reset();
  }
}

TEST(FluidGrid, Version2DatabaseMigratesItsRowsIntoGrids) {
  TempDir dir;
  std::vector<FluidSnapshotPoint> at0 = field(0.0, 6, 4, 0.0008, 0.0008, 0.0016, 0.01),
                                  at3 = field(3.0, 6, 4, 0.0008, 0.0008, 0.0016, 0.3);
  {
    Connection db(dir / "v2.db", OpenMode::create);
    make_version2(db);
    insert_version2_rows(db, at3);
    insert_version2_rows(db, at0);
    db.exec("INSERT INTO grain_snapshots VALUES ('old', 3, 1, 0.01, 0.002, 0.0007, 0.05)");
  }
  Connection db(dir / "v2.db", OpenMode::existing);
  EXPECT_THROW(require_current_schema(db), DbError);  // the read-only commands ask for `runout migrate`
  EXPECT_EQ(migrate(db), 1);
  EXPECT_EQ(schema_version(db), kSchemaVersion);
  EXPECT_EQ(db.query_int64("SELECT count(*) FROM sqlite_schema WHERE name IN ('fluid_snapshots', "
                           "'grain_snapshots')"),
            0);
  const std::vector<GrainSnapshotSet> grain_sets = load_grain_snapshots(db, "old");
  ASSERT_EQ(grain_sets.size(), 1u);
  EXPECT_EQ(grain_sets[0].t_tau_c, 3.0);
  EXPECT_EQ(grain_sets[0].grain, std::vector<std::int32_t>{1});
  EXPECT_EQ(grain_sets[0].x_m[0], 0.01f);
  EXPECT_EQ(grain_sets[0].r_m[0], 0.0007f);
  EXPECT_EQ(grain_sets[0].speed_m_s[0], 0.05f);
  const std::vector<FluidSnapshotGrid> grids = load_fluid_snapshots(db, "old");
  ASSERT_EQ(grids.size(), 2u);
  for (const auto& [grid, points] : {std::pair{grids[0], at0}, std::pair{grids[1], at3}}) {
    EXPECT_EQ(grid.t_tau_c, points.front().t_tau_c);
    ASSERT_EQ(grid.nx, 6);
    ASSERT_EQ(grid.ny, 4);
    for (const FluidSnapshotPoint& p : points) {
      const auto i = static_cast<std::size_t>(std::lround((p.x_m - grid.x0_m) / grid.dx_m));
      const auto j = static_cast<std::size_t>(std::lround((p.y_m - grid.y0_m) / grid.dy_m));
      const std::size_t k = j * 6 + i;
      EXPECT_LE(std::abs(grid.ux_m_s[k] - p.ux_m_s), kFloat32Relative * std::abs(p.ux_m_s));
      EXPECT_LE(std::abs(grid.uy_m_s[k] - p.uy_m_s), kFloat32Relative * std::abs(p.uy_m_s));
      EXPECT_EQ(grid.fluid_fraction[k], p.fluid_fraction);
    }
  }
}

TEST(FluidGrid, Version2RowsOffTheirGridLeaveTheDatabaseAsItWas) {
  TempDir dir;
  std::vector<FluidSnapshotPoint> points = field(1.0, 3, 3, 0.0, 0.0, 0.01, 0.1);
  points[4].y_m += 0.004;  // not a coarse grid any more
  {
    Connection db(dir / "v2.db", OpenMode::create);
    make_version2(db);
    insert_version2_rows(db, points);
  }
  Connection db(dir / "v2.db", OpenMode::existing);
  try {
    migrate(db);
    ADD_FAILURE() << "migrated rows that are not a grid";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("fluid_snapshots of run old at t_tau_c 1"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(schema_version(db), 2);
  EXPECT_EQ(db.query_int64("SELECT count(*) FROM fluid_snapshots"), 9);
  EXPECT_EQ(db.query_int64("SELECT count(*) FROM sqlite_schema WHERE name = 'fluid_snapshot_grids'"), 0);
}

}  // namespace
}  // namespace runout::db::testing
