// The benchmark functions run and report sane numbers on tiny sizes (label quick; no timing asserted).
#include <gtest/gtest.h>

#include "lbmcore/benchmark.hpp"

namespace lbm = runout::lbm;

TEST(Benchmark, LbmReportsUpdatesAndPsmCells) {
  lbm::BenchmarkConfig c;
  c.nx = 96;
  c.ny = 64;
  c.steps = 5;
  c.op = lbm::Operator::kMrt;
  c.les = true;
  c.tau = 0.504;
  c.psm_discs = 6;
  const auto r = lbm::benchmark_lbm(c);
  EXPECT_EQ(r.updates, 96L * 64 * 5);
  EXPECT_GT(r.mlups, 0.0);
  EXPECT_GT(r.seconds, 0.0);
  EXPECT_GT(r.psm_cells, 6 * 80);  // ~pi 5.6^2 ~ 98 cells per disc
  EXPECT_GT(r.mapping_seconds, 0.0);
  EXPECT_FALSE(r.nontemporal_stores);  // 0.4 MB per grid stays in cache
  EXPECT_EQ(r.bytes_per_update, 144.0);
}

TEST(Benchmark, BandwidthOnSmallArrays) {
  const auto b = lbm::measure_bandwidth(std::size_t{4} << 20, 2);
  EXPECT_EQ(b.array_bytes, std::size_t{4} << 20);
  EXPECT_GT(b.gbs, 0.0);
}
