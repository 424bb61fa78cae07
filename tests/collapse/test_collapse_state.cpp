// The measurement state of a collapse (collapse/collapse_state.hpp) survives its JSON bit for bit, NaN and
// infinities included; a checkpoint directory counts as complete only when its manifest lists every file
// with the right size (collapse/checkpoint.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "collapse/checkpoint.hpp"
#include "collapse/collapse_state.hpp"

namespace runout {
namespace {

namespace fs = std::filesystem;

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(CollapseState, DoublesRoundTripBitForBit) {
  std::mt19937_64 rng(42);
  std::vector<double> values = {0.0,
                                -0.0,
                                0.1,
                                1.0 / 3.0,
                                1e-310,  // subnormal
                                std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN(),
                                -std::numeric_limits<double>::quiet_NaN()};
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t b = rng();
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  for (double v : values) {
    const double back = from_exact(nlohmann::json::parse(exact(v).dump()));
    if (std::isnan(v)) {
      EXPECT_TRUE(std::isnan(back));
      EXPECT_EQ(std::signbit(back), std::signbit(v));
    } else {
      EXPECT_EQ(bits(back), bits(v)) << exact(v).dump();
    }
  }
  EXPECT_THROW(from_exact(nlohmann::json("x")), std::runtime_error);
}

TEST(CollapseState, JsonRoundTripKeepsEveryField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CollapseState s;
  s.k = 2;
  s.step = 123456789012LL;
  s.next_checkpoint_tau_c = 1.5;
  s.step0 = 27565;
  s.n_discs = 306;
  s.E_0 = 0.1 + 0.2;
  s.rest_ke_norm = 1e-9 / 3;
  s.packing_box = 0.7639035465119297;
  s.packing_bulk = 0.81;
  s.column_height = 0.0447;
  s.column_length = 0.2236;
  s.deposited = 400;
  s.compaction_steps = 22000;
  s.relax_time_s = 0.017;
  s.relax_steps = 3000;
  s.relax_converged = true;
  s.relax_final_ke_ratio = 3e-8;
  s.preparation_wall_s = 2.5;
  s.rest_wall_s = 7.25;
  s.rest_steps = 1200;
  s.timers0 = {0.5, 3.25, 0.125, 77};
  s.column_cache = "hit";
  s.column_key = std::string(64, 'a');
  s.column_entry = "/tmp/columns/x";
  for (int i = 0; i < 3; ++i) {
    Snapshot sn;
    sn.t_tau_c = 0.05 * i;
    sn.front = {0.2 + i / 7.0, 17 + i, 0.04 - i / 9.0, static_cast<std::size_t>(200 + i)};
    sn.main = std::vector<bool>(306, true);
    sn.n_main = 300 - i;
    sn.all = {1.0 / (i + 3), 2.0 / (i + 7), 0.5};
    sn.main_mass = {1e-7 * i, 2e-9, 0.25};
    s.series.push_back(sn);
    s.wet_series.push_back({-0.01 * i, 0.3, 0.05, 0.01, 1500.0 + i, 12.5, 0.06, 0.25 + i});
  }
  s.profiles.push_back({0.0, false, {0.001, 0.002, 1.0 / 3.0}, {0.04, 0.0, 1e-300}});
  s.aoa = {nan, nan, 0};
  s.aoa_done = false;
  s.vortices = {2, 0.031};
  s.vortices_done = true;
  s.pore_done = false;
  s.pore_pressure_tau_c = nan;
  s.quiet = 0.35;
  s.measure_s = 0.5;
  s.collapse_wall_s = 12.0;
  s.total_wall_s = 14.0;
  s.checkpoint_wall_s = 0.03;

  const nlohmann::json j = collapse_state_to_json(s);
  const CollapseState r = collapse_state_from_json(nlohmann::json::parse(j.dump()));
  // Equal by their JSON (bit-exact doubles, NaN as text), and the fields that do not pass through it.
  EXPECT_EQ(collapse_state_to_json(r).dump(), j.dump());
  EXPECT_EQ(r.series.size(), 3u);
  EXPECT_TRUE(r.series[0].main.empty()) << "the main masks are not stored";
  EXPECT_EQ(bits(r.E_0), bits(s.E_0));
  EXPECT_EQ(r.step, s.step);
  EXPECT_TRUE(std::isnan(r.pore_pressure_tau_c));
  EXPECT_EQ(r.series[2].front.front_index, 19);
  EXPECT_EQ(r.profiles[0].h[2], 1e-300);

  nlohmann::json bad = j;
  bad["format"] = kCollapseStateFormat + 1;
  EXPECT_THROW(collapse_state_from_json(bad), std::runtime_error);
  bad = j;
  bad.erase("quiet");
  EXPECT_THROW(collapse_state_from_json(bad), std::runtime_error);
  bad = j;
  bad["k"] = 5;  // more samples claimed than snapshots stored
  EXPECT_THROW(collapse_state_from_json(bad), std::runtime_error);
}

class CheckpointDir : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "runout-ckptdir-XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A checkpoint directory `name` with one data file and a manifest listing it with `listed_size`.
  void make(const std::string& name, std::uintmax_t listed_size) {
    fs::create_directories(dir_ / name);
    std::ofstream(dir_ / name / "state.json") << "0123456789";
    std::ofstream(dir_ / name / "manifest.json") << nlohmann::json{
        {"format", "runout collapse checkpoint 1"},
        {"t_tau_c", 0.5},
        {"case_id", "abc"},
        {"code_version", "c1"},
        {"mpi_ranks", 1},
        {"omp_threads", 1},
        {"fluid", "none"},
        {"files", {{"state.json", listed_size}}}}.dump();
  }
  fs::path dir_;
};

TEST_F(CheckpointDir, CompleteOnlyWhenEveryListedFileHasItsSize) {
  std::string why;
  EXPECT_FALSE(find_checkpoint(dir_, &why));
  EXPECT_NE(why.find("no "), std::string::npos) << why;
  make("checkpoint", 11);
  EXPECT_FALSE(find_checkpoint(dir_, &why));
  EXPECT_NE(why.find("state.json has 10 bytes"), std::string::npos) << why;
  make("checkpoint", 10);
  const auto c = find_checkpoint(dir_, &why);
  ASSERT_TRUE(c) << why;
  EXPECT_DOUBLE_EQ(c->t_tau_c, 0.5);
  EXPECT_EQ(checkpoint_mismatch(*c, {"abc", "c1", 1, 4}), "") << "threads only matter for a submerged run";
  EXPECT_NE(checkpoint_mismatch(*c, {"abd", "c1", 1, 1}).find("another case"), std::string::npos);
  EXPECT_NE(checkpoint_mismatch(*c, {"abc", "c2", 1, 1}).find("written by code c1"), std::string::npos);
  EXPECT_NE(checkpoint_mismatch(*c, {"abc", "c1", 2, 1}).find("MPI rank"), std::string::npos);
  // --other-ranks: another rank count continues it; another case or code never does.
  EXPECT_EQ(checkpoint_mismatch(*c, {"abc", "c1", 2, 3}, true), "");
  EXPECT_NE(checkpoint_mismatch(*c, {"abd", "c1", 2, 1}, true).find("another case"), std::string::npos);
  EXPECT_NE(checkpoint_mismatch(*c, {"abc", "c2", 2, 1}, true).find("written by code c1"), std::string::npos);
}

// A kill between moving the old checkpoint aside and renaming the new one into place leaves only the old
// one, as .checkpoint-old: it is moved back.
TEST_F(CheckpointDir, InterruptedReplacementLeavesThePreviousCheckpoint) {
  make(".checkpoint-old", 10);
  const auto c = find_checkpoint(dir_);
  ASSERT_TRUE(c);
  EXPECT_TRUE(fs::exists(dir_ / "checkpoint" / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir_ / ".checkpoint-old"));
  fs::create_directories(dir_ / ".checkpoint-new-abc123");
  remove_checkpoint(dir_);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace runout
