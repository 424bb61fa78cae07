// Checkpoints of the collapse phase (output.checkpoint_interval_tau_c) and `runout simulate --resume`: a run
// killed with SIGKILL once it has written a checkpoint, then resumed, gives the outputs of the uninterrupted
// run byte for byte (metrics.json apart from wall times, series.csv, profiles.csv, fluid fields), dry and
// submerged; a checkpoint of another case or code is refused with exit 2 naming the mismatch; `runout run`
// resumes an interrupted run from its checkpoint and records it in the provenance. Small cases (~300 coarse
// discs, grain scale 4, 1.5-2 tau_c); every run is the real binary in a child process.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "campaigns/child_process.hpp"
#include "tests/support/read_file.hpp"

namespace runout {
namespace {

namespace fs = std::filesystem;
using campaigns::ChildProcess;
using campaigns::SpawnSpec;
using nlohmann::json;

// The column is shared by the dry and the submerged case (same preparation inputs), prepared once per test
// through --column-dir. Both take a checkpoint every 0.5 tau_c (at t = 0, 0.5, 1, 1.5 dry; 0, 0.5, 1 wet).
const char* kDry = R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "seed": 7,
  "t_end_tau_c": 2, "grains": {"scale": 4.0}, "output": {"checkpoint_interval_tau_c": 0.5}})";
// The water of examples/small_wet.json, a short coupled rest; fluid fields written after the last checkpoint
// (they show the lattice continued exactly).
const char* kWet = R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "water", "seed": 7,
  "t_end_tau_c": 1.5, "grains": {"scale": 4.0},
  "water": {"dx_m": 4e-4, "les": "smagorinsky", "target_lattice_velocity": 0.1, "rest_tau_c": 0.2,
            "vti_times_tau_c": [1.25]},
  "output": {"checkpoint_interval_tau_c": 0.5}})";
// The same under the second coupling (water.coupling "ibb"): the fix restores the moving discs' solid nodes
// of the saved step (Solver::map_ibb), so that the refill after the resume is the uninterrupted run's.
const char* kWetIbb = R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "water", "seed": 7,
  "t_end_tau_c": 1.5, "grains": {"scale": 4.0},
  "water": {"dx_m": 4e-4, "les": "smagorinsky", "target_lattice_velocity": 0.1, "rest_tau_c": 0.2,
            "vti_times_tau_c": [1.25], "coupling": "ibb"},
  "output": {"checkpoint_interval_tau_c": 0.5}})";

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "runout-ckpt-test-XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() { fs::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

using runout::testing::read_file;

/// `runout ARGS` in a child process, output to dir/<tag>.out and .err; under `mpirun -np ranks` when ranks >
/// 1 (its own process group: a kill reaches mpirun and the ranks).
std::unique_ptr<ChildProcess> start(const std::vector<std::string>& args, const fs::path& dir,
                                    const std::string& tag, int ranks = 1) {
  SpawnSpec s;
  if (ranks > 1) {
    s.argv = {"mpirun", "-np", std::to_string(ranks), "--oversubscribe"};
    s.env = {{"OMPI_ALLOW_RUN_AS_ROOT", "1"}, {"OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"}};
  }
  s.argv.push_back(RUNOUT_EXE);
  for (const auto& a : args) s.argv.push_back(a);
  s.stdout_path = dir / (tag + ".out");
  s.stderr_path = dir / (tag + ".err");
  s.env_defaults = {{"OMP_NUM_THREADS", "1"}};
  return std::make_unique<ChildProcess>(s);
}

int run(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag, int ranks = 1) {
  return start(args, dir, tag, ranks)->wait();
}

/// The sample time of OUT/checkpoint, or a negative number while there is none.
double checkpoint_time(const fs::path& out) {
  std::ifstream in(out / "checkpoint" / "manifest.json");
  if (!in) return -1.0;
  try {
    return json::parse(in).at("t_tau_c").get<double>();
  } catch (const json::exception&) {
    return -1.0;  // published by rename, so never half written; guard anyway
  }
}

/// Waits until `out` holds a checkpoint at t >= t_min, then kills the child with SIGKILL. False when the
/// child ended first.
bool kill_after_checkpoint(ChildProcess& child, const fs::path& out, double t_min) {
  while (checkpoint_time(out) < t_min - 1e-9) {
    if (child.poll()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  child.signal_group(SIGKILL);
  child.wait();
  return true;
}

/// metrics.json without the wall-time metrics (the only ones that may differ).
json metrics_of(const fs::path& out) {
  json m = json::parse(std::ifstream(out / "metrics.json"));
  for (auto it = m.begin(); it != m.end();) {
    const std::string& k = it.key();
    if (k.rfind("wall_time", 0) == 0 || k == "atom_steps_per_s" || k.rfind("time_fraction", 0) == 0)
      it = m.erase(it);
    else
      ++it;
  }
  return m;
}

json provenance_of(const fs::path& out) { return json::parse(std::ifstream(out / "provenance.json")); }

/// The flow snapshots of a run (OUT/snapshots/*.csv): file name -> content.
std::map<std::string, std::string> snapshots_of(const fs::path& out) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "snapshots", ec))
    files[e.path().filename().string()] = read_file(e.path());
  return files;
}

/// Uninterrupted run vs a run killed after its checkpoint at t >= kill_at and resumed: the same outputs
/// (`extra_files` too).
void expect_resume_is_bit_identical(const TempDir& dir, const std::string& name, const char* case_text,
                                    double kill_at, const std::vector<std::string>& extra_files,
                                    int ranks = 1) {
  const fs::path file = dir.path() / (name + ".json");
  std::ofstream(file) << case_text;
  const std::string cols = (dir.path() / "columns").string();
  const fs::path whole = dir.path() / (name + "-whole"), killed = dir.path() / (name + "-killed");

  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run({"simulate", file.string(), "--out", whole.string(), "--column-dir", cols, "--quiet"},
                dir.path(), name + "-whole", ranks),
            0)
      << read_file(dir.path() / (name + "-whole.err"));
  const double whole_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(fs::exists(whole / "checkpoint")) << "a finished run removes its checkpoint";

  auto child = start({"simulate", file.string(), "--out", killed.string(), "--column-dir", cols, "--quiet"},
                     dir.path(), name + "-killed", ranks);
  ASSERT_TRUE(kill_after_checkpoint(*child, killed, kill_at)) << "the run ended before its checkpoint";
  const double t_ckpt = checkpoint_time(killed);
  const auto ckpt_bytes = [&] {
    std::uintmax_t n = 0;
    for (const auto& e : fs::directory_iterator(killed / "checkpoint")) n += fs::file_size(e.path());
    return n;
  }();

  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_EQ(run({"simulate", file.string(), "--out", killed.string(), "--resume"}, dir.path(),
                name + "-resume", ranks),
            0)
      << read_file(dir.path() / (name + "-resume.err"));
  const double resume_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf(
      "%s: uninterrupted %.1f s; killed after the checkpoint at t = %.2f tau_c (%ju bytes), resumed in %.1f "
      "s\n",
      name.c_str(), whole_s, t_ckpt, ckpt_bytes, resume_s);
  EXPECT_NE(read_file(dir.path() / (name + "-resume.err")).find("resuming from"), std::string::npos);

  const json prov = provenance_of(killed);
  EXPECT_EQ(prov.at("resumed"), true);
  EXPECT_DOUBLE_EQ(prov.at("resumed_from_t_tau_c").get<double>(), t_ckpt);
  EXPECT_EQ(provenance_of(whole).at("resumed"), false);
  EXPECT_EQ(metrics_of(killed), metrics_of(whole));
  for (const std::string f : {"series.csv", "profiles.csv"})
    EXPECT_EQ(read_file(killed / f), read_file(whole / f)) << f << " differs";
  EXPECT_FALSE(snapshots_of(whole).empty());
  EXPECT_EQ(snapshots_of(killed), snapshots_of(whole)) << "the flow snapshots differ";
  for (const auto& f : extra_files) {
    ASSERT_TRUE(fs::exists(whole / f)) << f;
    EXPECT_EQ(read_file(killed / f), read_file(whole / f)) << f << " differs";
  }
  // Nothing left behind: the checkpoint goes with the finished run, so do the temporaries of the killed one.
  for (const auto& e : fs::directory_iterator(killed))
    EXPECT_EQ(e.path().filename().string().find("checkpoint"), std::string::npos) << e.path();
}

TEST(CheckpointResume, DryRunKilledAfterACheckpointResumesBitIdentically) {
  TempDir dir;
  expect_resume_is_bit_identical(dir, "dry", kDry, 0.5, {});
}

// A column from a grain list (no gate) with the authors' contact law and no spin (issue 16): the resumed
// instance has the file column's fixes, so the run continues bit for bit.
TEST(CheckpointResume, FileColumnWithThePaperCodeLawResumesBitIdentically) {
  TempDir dir;
  std::ofstream csv(dir.path() / "grains.csv");
  csv.precision(17);
  csv << "x,y,r\n";
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 44; ++i) csv << (2 * i + 1) * 2.54e-3 << "," << (2 * j + 1) * 2.54e-3 << ",0.00254\n";
  csv.close();
  const std::string text = R"({"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "seed": 7,
    "t_end_tau_c": 2, "grains": {"scale": 4.0}, "output": {"checkpoint_interval_tau_c": 0.5},
    "contact": {"model": "paper_code", "rotation": "suppressed"},
    "column": {"from_file": ")" +
                           (dir.path() / "grains.csv").string() + "\"}}";
  expect_resume_is_bit_identical(dir, "file", text.c_str(), 0.5, {});
}

TEST(CheckpointResume, SubmergedRunKilledAfterACheckpointResumesBitIdentically) {
  TempDir dir;
  expect_resume_is_bit_identical(dir, "wet", kWet, 1.0, {"fluid_t001.250.vti"});
}

// Two MPI ranks (issue 17): the lattice decomposed, the checkpoint gathered by rank 0, the resumed run's
// blocks taken from it.
TEST(CheckpointResume, SubmergedRunOnTwoRanksKilledAfterACheckpointResumesBitIdentically) {
  TempDir dir;
  expect_resume_is_bit_identical(dir, "wet-2ranks", kWet, 1.0, {"fluid_t001.250.vti"}, 2);
}

TEST(CheckpointResume, SubmergedIbbRunKilledAfterACheckpointResumesBitIdentically) {
  TempDir dir;
  expect_resume_is_bit_identical(dir, "wet-ibb", kWetIbb, 1.0, {"fluid_t001.250.vti"});
}

// Another rank count (issue 17 point 3): a checkpoint holds the whole state in one rank's format, so a
// submerged checkpoint written on 1 rank continues on 2 with `--resume --other-ranks` (without the flag:
// exit 2, the counts named, nothing written). Not bit for bit (the loads and forces are summed in another
// order from the checkpoint on), but the state is restored exactly: over the 0.5 tau_c after the checkpoint
// every metric and series value stays within 1e-9 of the uninterrupted 1-rank run's (relative; measured
// 2.3e-12 at most, the KE peak, 2026-12-22), where round-off grows by the collapse's chaos alone. Any state
// not carried across would show far above that bound: the rolling-history defect of this LAMMPS
// (docs/fix_lbm_psm.md), a contact's spring reversed when it changes sides, moved contact forces by 1e-4 of
// their size within one DEM step of such a resume.
TEST(CheckpointResume, SubmergedCheckpointOfOneRankContinuesOnTwoRanksWithOtherRanks) {
  TempDir dir;
  const fs::path file = dir.path() / "wet.json";
  std::ofstream(file) << kWet;
  const std::string cols = (dir.path() / "columns").string();
  const fs::path whole = dir.path() / "whole", killed = dir.path() / "killed";
  ASSERT_EQ(run({"simulate", file.string(), "--out", whole.string(), "--column-dir", cols, "--quiet"},
                dir.path(), "whole"),
            0)
      << read_file(dir.path() / "whole.err");
  auto child = start({"simulate", file.string(), "--out", killed.string(), "--column-dir", cols, "--quiet"},
                     dir.path(), "killed");
  ASSERT_TRUE(kill_after_checkpoint(*child, killed, 1.0)) << "the run ended before its checkpoint";
  const double t_ckpt = checkpoint_time(killed);

  const std::string before = read_file(killed / "checkpoint" / "manifest.json");
  EXPECT_EQ(run({"simulate", file.string(), "--out", killed.string(), "--resume"}, dir.path(), "refused", 2),
            2);
  const std::string err = read_file(dir.path() / "refused.err");
  EXPECT_NE(err.find("written on 1 MPI rank(s), this run has 2"), std::string::npos) << err;
  EXPECT_NE(err.find("--other-ranks"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(killed / "metrics.json"));
  EXPECT_EQ(read_file(killed / "checkpoint" / "manifest.json"), before) << "a refused resume changes nothing";

  ASSERT_EQ(run({"simulate", file.string(), "--out", killed.string(), "--resume", "--other-ranks"},
                dir.path(), "resumed", 2),
            0)
      << read_file(dir.path() / "resumed.err");
  const json prov = provenance_of(killed);
  EXPECT_EQ(prov.at("resumed"), true);
  EXPECT_DOUBLE_EQ(prov.at("resumed_from_t_tau_c").get<double>(), t_ckpt);
  EXPECT_EQ(prov.at("resumed_from_mpi_ranks"), 1);

  constexpr double kBound = 1e-9;  // relative; see above
  json a = metrics_of(whole), b = metrics_of(killed);
  EXPECT_EQ(b.at("mpi_ranks").at("value"), 2);
  a.erase("mpi_ranks");
  b.erase("mpi_ranks");
  ASSERT_EQ(a.size(), b.size());
  int compared = 0;
  for (auto it = a.begin(); it != a.end(); ++it) {
    const json& va = it.value().at("value");
    const json& vb = b.at(it.key()).at("value");
    if (va.is_number_float() && vb.is_number()) {
      const double x = va.get<double>(), y = vb.get<double>();
      EXPECT_LE(std::abs(x - y), kBound * std::max(std::abs(x), 1e-300))
          << it.key() << ": " << x << " vs " << y;
      ++compared;
    } else {
      EXPECT_EQ(va, vb) << it.key();
    }
  }
  EXPECT_GT(compared, 20);
  // series.csv: the same rows; each column within the bound of its largest magnitude over the run.
  const auto rows = [](const fs::path& path) {
    std::vector<std::vector<double>> out;
    std::istringstream in(read_file(path));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
      out.push_back(row);
    }
    return out;
  };
  const auto ra = rows(whole / "series.csv"), rb = rows(killed / "series.csv");
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_FALSE(ra.empty());
  for (std::size_t c = 0; c < ra[0].size(); ++c) {
    double scale = 0.0, worst = 0.0;
    for (const auto& r : ra)
      if (std::isfinite(r[c])) scale = std::max(scale, std::abs(r[c]));
    for (std::size_t k = 0; k < ra.size(); ++k) {
      ASSERT_EQ(ra[k].size(), rb[k].size());
      EXPECT_EQ(std::isfinite(ra[k][c]), std::isfinite(rb[k][c])) << "series row " << k << " column " << c;
      if (std::isfinite(ra[k][c])) worst = std::max(worst, std::abs(ra[k][c] - rb[k][c]));
    }
    EXPECT_LE(worst, kBound * scale) << "series column " << c;
  }
}

// A checkpoint that does not belong to the case, or to this code, is bad input (exit 2, the mismatch named,
// nothing written); without a checkpoint, --resume starts from the beginning and says so.
TEST(CheckpointResume, CheckpointOfAnotherCaseOrCodeIsRefused) {
  TempDir dir;
  const fs::path file = dir.path() / "dry.json";
  std::ofstream(file) << kDry;
  const fs::path killed = dir.path() / "killed";
  auto child = start({"simulate", file.string(), "--out", killed.string(), "--column-dir",
                      (dir.path() / "columns").string(), "--quiet"},
                     dir.path(), "killed");
  ASSERT_TRUE(kill_after_checkpoint(*child, killed, 0.0));

  // Another case (another seed) in the same directory.
  json other = json::parse(kDry);
  other["seed"] = 8;
  const fs::path other_file = dir.path() / "other.json";
  std::ofstream(other_file) << other.dump();
  const std::string before = read_file(killed / "checkpoint" / "manifest.json");
  EXPECT_EQ(run({"simulate", other_file.string(), "--out", killed.string(), "--resume"}, dir.path(), "other"),
            2);
  const std::string err = read_file(dir.path() / "other.err");
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_NE(err.find("another case"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(killed / "metrics.json"));
  EXPECT_EQ(read_file(killed / "checkpoint" / "manifest.json"), before) << "a refused resume changes nothing";

  // The right case, but a checkpoint written by other code.
  json m = json::parse(before);
  m["code_version"] = "0123456789ab";
  std::ofstream(killed / "checkpoint" / "manifest.json") << m.dump(2);
  EXPECT_EQ(run({"simulate", file.string(), "--out", killed.string(), "--resume"}, dir.path(), "code"), 2);
  const std::string err_code = read_file(dir.path() / "code.err");
  EXPECT_NE(err_code.find("written by code 0123456789ab"), std::string::npos) << err_code;

  // No checkpoint at all: a fresh run (here only until its first checkpoint, then killed).
  const fs::path fresh = dir.path() / "fresh";
  auto from_start = start({"simulate", file.string(), "--out", fresh.string(), "--column-dir",
                           (dir.path() / "columns").string(), "--resume"},
                          dir.path(), "fresh");
  ASSERT_TRUE(kill_after_checkpoint(*from_start, fresh, 0.0));
  EXPECT_NE(read_file(dir.path() / "fresh.err").find("starting from the beginning"), std::string::npos)
      << read_file(dir.path() / "fresh.err");
}

// `runout run` killed (-9) while its run has a checkpoint: the next `runout run` resumes that run from its
// checkpoint (its provenance says so) and its outputs are those of an uninterrupted run of the same input.
TEST(CheckpointResume, RunnerResumesAnInterruptedRunFromItsCheckpoint) {
  TempDir dir;
  json base = json::parse(kDry);
  base.erase("seed");  // the study varies it
  const fs::path study = dir.path() / "study.json";
  std::ofstream(study) << json{
      {"name", "ckpt"},
      {"description", "checkpoint resume through the runner"},
      {"base", base},
      {"vary",
       {{"seed", {7}}}}}.dump();
  const fs::path db = dir.path() / "results.db";
  auto runner = start({"run", study.string(), "--db", db.string()}, dir.path(), "runner1");
  const fs::path runs = dir.path() / "results.runs" / "runs";
  fs::path run_dir;
  for (int i = 0; i < 60000 && run_dir.empty(); ++i) {  // the run directory appears when the run starts
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(runs, ec)) run_dir = e.path();
    if (run_dir.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(run_dir.empty()) << read_file(dir.path() / "runner1.err");
  ASSERT_TRUE(kill_after_checkpoint(*runner, run_dir, 0.5)) << read_file(dir.path() / "runner1.out");
  const double t_ckpt = checkpoint_time(run_dir);
  // The runner's child dies with it (PR_SET_PDEATHSIG); give the signal a moment to land.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  ASSERT_EQ(run({"run", study.string(), "--db", db.string()}, dir.path(), "runner2"), 0)
      << read_file(dir.path() / "runner2.out") << read_file(dir.path() / "runner2.err");
  EXPECT_NE(read_file(dir.path() / "runner2.out").find("resumed from its checkpoint"), std::string::npos)
      << read_file(dir.path() / "runner2.out");
  const json prov = provenance_of(run_dir);
  EXPECT_EQ(prov.at("resumed"), true);
  EXPECT_GE(prov.at("resumed_from_t_tau_c").get<double>(), t_ckpt - 1e-9);

  const fs::path whole = dir.path() / "whole";
  ASSERT_EQ(run({"simulate", (run_dir / "input.json").string(), "--out", whole.string(), "--quiet"},
                dir.path(), "whole"),
            0);
  EXPECT_EQ(metrics_of(run_dir), metrics_of(whole));
  EXPECT_EQ(read_file(run_dir / "series.csv"), read_file(whole / "series.csv"));
  EXPECT_EQ(read_file(run_dir / "profiles.csv"), read_file(whole / "profiles.csv"));
  // The snapshots written before the checkpoint (t = 0 at least) survive the runner's clean-up of the
  // earlier attempt's outputs (they were removed before, and a resumed run does not write them again).
  const auto resumed = snapshots_of(run_dir);
  EXPECT_TRUE(resumed.count("grains_t000.000.csv")) << "the t = 0 snapshot, written before the checkpoint";
  EXPECT_EQ(resumed, snapshots_of(whole)) << "the flow snapshots differ";
}

}  // namespace
}  // namespace runout
