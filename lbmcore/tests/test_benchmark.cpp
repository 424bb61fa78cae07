// The benchmark functions run and report sane numbers on tiny sizes (label quick; no timing asserted), and
// the flop counter counts what the source does.
#include <gtest/gtest.h>

#include <algorithm>

#include "lbmcore/benchmark.hpp"
#include "lbmcore/errors.hpp"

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
  EXPECT_FALSE(r.nontemporal_stores);
  EXPECT_TRUE(r.in_place_streaming);
  // In place: 9 loads + 9 stores into the lines just read, plus the covered cells' PSM records.
  const double covered = static_cast<double>(r.psm_cells) / (96.0 * 64.0);
  const auto cost = lbm::kernel_cost(c.op, c.les, false, c.precision, true, covered);
  EXPECT_DOUBLE_EQ(r.bytes_per_update, cost.bytes_per_update);
  EXPECT_DOUBLE_EQ(cost.bytes_per_update, 144.0 + covered * cost.psm_extra_bytes);
  EXPECT_DOUBLE_EQ(cost.psm_extra_bytes, 32.0);  // the record; the loads stay in cache
  // Two grids on a grid that stays in cache (0.4 MB per grid): ordinary stores, and the write-allocate read
  // of the 9 destination lines counted.
  c.streaming = lbm::Streaming::kTwoGrid;
  const auto t = lbm::benchmark_lbm(c);
  EXPECT_FALSE(t.in_place_streaming);
  EXPECT_FALSE(t.nontemporal_stores);
  const double covered_t = static_cast<double>(t.psm_cells) / (96.0 * 64.0);
  EXPECT_DOUBLE_EQ(t.bytes_per_update, 216.0 + covered_t * cost.psm_extra_bytes);
}

TEST(Benchmark, BytesPerUpdateByPrecisionAndStores) {
  using lbm::Operator;
  using lbm::Precision;
  EXPECT_EQ(lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat64, true).bytes_per_update,
            144.0);
  EXPECT_EQ(lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat64, false).bytes_per_update,
            216.0);
  EXPECT_EQ(lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat32, true).bytes_per_update, 72.0);
  EXPECT_EQ(lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat32, false).bytes_per_update,
            108.0);
}

TEST(Benchmark, FlopCountMatchesAHandCountOfTheSource) {
  using lbm::Operator;
  using lbm::Precision;
  // BGK without force, counted by hand in collision.hpp: moments 18 (+, -), 1/rho and u 3, equilibrium 45
  // (u^2 4, rho w 2, rest 3, axis and diagonal pairs 2 x (2 + 10 + 2 + 4)), relaxation 9 x 3 = 27.
  const auto bgk = lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat64, true);
  EXPECT_EQ(bgk.flops_per_update, 18 + 3 + 45 + 27);
  // Single precision adds the 9 + 9 shifts by the weights.
  EXPECT_EQ(lbm::kernel_cost(Operator::kBgk, false, false, Precision::kFloat32, true).flops_per_update,
            bgk.flops_per_update + 18);
  // LES and forcing only add work; PSM cells add theirs in proportion to the covered fraction.
  for (Operator op : {Operator::kBgk, Operator::kTrt, Operator::kMrt}) {
    const auto plain = lbm::kernel_cost(op, false, false, Precision::kFloat64, true);
    const auto les = lbm::kernel_cost(op, true, false, Precision::kFloat64, true);
    const auto forced = lbm::kernel_cost(op, false, true, Precision::kFloat64, true);
    EXPECT_GT(plain.flops_per_update, 80.0);
    EXPECT_GT(les.flops_per_update, plain.flops_per_update);
    EXPECT_GT(forced.flops_per_update, plain.flops_per_update);
    const auto psm = lbm::kernel_cost(op, true, false, Precision::kFloat64, true, 0.25);
    EXPECT_DOUBLE_EQ(psm.flops_per_update, les.flops_per_update + 0.25 * psm.psm_extra_flops);
    EXPECT_GT(psm.psm_extra_flops, 50.0);
  }
}

TEST(Benchmark, BandwidthOnSmallArrays) {
  const auto b = lbm::measure_bandwidth(std::size_t{4} << 20, 2);
  EXPECT_EQ(b.array_bytes, std::size_t{4} << 20);
  EXPECT_GT(b.gbs, 0.0);
  const auto m = lbm::measure_memory_bandwidth(1, std::size_t{9} << 20, 1);
  EXPECT_GT(m.copy_gbs, 0.0);
  EXPECT_GT(m.update9_gbs, 0.0);
  EXPECT_GE(m.best_gbs, std::max(m.copy_gbs, m.update9_gbs));
  EXPECT_FALSE(m.best_kernel.empty());
#if defined(__SSE2__)
  EXPECT_GT(m.fill_gbs, 0.0);
  EXPECT_GT(m.fill_nt_gbs, 0.0);
  // The copy's byte count follows the probe: 24 B per element with the write-allocate read, else 16 B.
  EXPECT_EQ(m.write_allocate_observed, m.fill_gbs < 0.75 * m.fill_nt_gbs);
  if (m.best_kernel.rfind("copy (", 0) == 0) {
    EXPECT_NE(m.best_kernel.find(m.write_allocate_observed ? "counted" : "no write-allocate"),
              std::string::npos)
        << m.best_kernel;
  }
#endif
}

TEST(Benchmark, FmaPeakAndBadConfigurations) {
  const auto p = lbm::measure_fma_peak(1, 0.01);
  EXPECT_GT(p.gflops, 0.1);
  EXPECT_EQ(p.threads, 1);
  lbm::BenchmarkConfig c;
  c.nx = 64;
  c.ny = 48;
  c.steps = 3;
  c.threads = 1;
  c.op = lbm::Operator::kBgk;
  c.precision = lbm::Precision::kFloat32;
  const auto r = lbm::benchmark_lbm(c);
  EXPECT_EQ(r.threads, 1);
  EXPECT_EQ(r.bytes_per_update, 72.0);  // single precision, in place
  c.steps = 0;
  EXPECT_THROW(lbm::benchmark_lbm(c), lbm::ParameterError);
  c.steps = 3;
  c.threads = -1;
  EXPECT_THROW(lbm::benchmark_lbm(c), lbm::ParameterError);
}
