// What `runout simulate` leaves in --out (issue 19): row 2, a directory that holds another run is refused
// (exit 2) unless --resume continues its checkpoint or --force replaces exactly the run's files; row 9, the
// --dump frames are at t = 0 and at the stated t/tau_c, each a LAMMPS text dump with ITEM: TIME, ids sorted
// and a type column; and the fluid fields of a submerged run come with a ParaView .pvd time series. The cases
// are tiny (57 discs, a fraction of tau_c): about two seconds each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/read_file.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using Result = runout::testing::CliResult;
Result run(const std::string& args) { return runout::testing::run_cli(RUNOUT_EXE, args); }

// t_end 0.6 tau_c; frames every 0.12 tau_c, not a multiple of the 0.05 tau_c samples (frames between
// samples are written too).
const char* kTinyDry = R"({"volume_cm3": 2000, "aspect_ratio": 0.5, "fluid": "none", "seed": 1,
  "t_end_tau_c": 0.6, "grains": {"scale": 4.0}, "output": {"dump_interval_tau_c": 0.12}})";
// A coarse lattice and a short rest: fields at 0.1 and 0.2 tau_c, with --dump also at the profile times.
const char* kTinyWet = R"({"volume_cm3": 2000, "aspect_ratio": 0.5, "fluid": "water", "seed": 1,
  "t_end_tau_c": 0.3, "grains": {"scale": 4.0},
  "water": {"dx_m": 8e-4, "les": "smagorinsky", "target_lattice_velocity": 0.1, "rest_tau_c": 0.05,
            "vti_times_tau_c": [0.1, 0.2]},
  "output": {"profile_times_tau_c": [0.0, 0.15]}})";

using runout::testing::TempDir;

/// `text` at DIR/name, creating the folders on the way ("out/dump/grains.1000.txt").
fs::path put(const TempDir& dir, const std::string& name, const std::string& text) {
  fs::create_directories((dir.path() / name).parent_path());
  return dir.write(name, text);
}

using runout::testing::read_file;

double metric(const fs::path& out, const std::string& name) {
  return nlohmann::json::parse(read_file(out / "metrics.json")).at(name).at("value").get<double>();
}

TEST(RunOutputs, AnotherRunsDirectoryIsRefusedAndLeftAlone) {
  TempDir dir;
  const auto c = dir.write("case.json", kTinyDry);
  const fs::path out = dir.path() / "out";
  put(dir, "out/metrics.json", "{\"old\": true}\n");
  put(dir, "out/dump/grains.1000.txt", "old frame\n");
  const Result r = run("simulate " + c.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("metrics.json"), std::string::npos) << "names what is there: " << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(out / "metrics.json"), "{\"old\": true}\n") << "a refused run must not write";
  EXPECT_TRUE(fs::exists(out / "dump" / "grains.1000.txt"));
  EXPECT_FALSE(fs::exists(out / "case.json"));
  // --resume without a checkpoint to continue is no licence either.
  EXPECT_EQ(run("simulate " + c.string() + " --out " + out.string() + " --resume").exit_code, 2);
}

TEST(RunOutputs, ForceReplacesExactlyWhatARunWrites) {
  TempDir dir;
  const auto c = dir.write("case.json", kTinyDry);
  const fs::path out = dir.path() / "out";
  put(dir, "out/metrics.json", "{\"old\": true}\n");
  put(dir, "out/dump/grains.1000.txt", "old frame\n");
  put(dir, "out/fluid_t001.000.vti", "old field\n");
  put(dir, "out/checkpoint/manifest.json", "{}\n");
  put(dir, "out/notes.txt", "mine\n");   // not a run's file
  put(dir, "out/input.json", kTinyDry);  // a campaign runner's
  const Result r = run("simulate " + c.string() + " --out " + out.string() + " --force --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "dump")) << "the old dump must not stay beside the new metrics";
  EXPECT_FALSE(fs::exists(out / "fluid_t001.000.vti"));
  EXPECT_FALSE(fs::exists(out / "checkpoint"));
  EXPECT_EQ(read_file(out / "notes.txt"), "mine\n");
  EXPECT_TRUE(fs::exists(out / "input.json"));
  EXPECT_GT(metric(out, "n_discs"), 0.0);
  // --force and --resume contradict each other.
  EXPECT_EQ(run("simulate " + c.string() + " --out " + out.string() + " --force --resume").exit_code, 2);
}

TEST(RunOutputs, EmptyOrRunnerPreparedDirectoryIsFine) {
  TempDir dir;
  const auto c = dir.write("case.json", kTinyDry);
  fs::create_directories(dir.path() / "empty");
  EXPECT_EQ(
      run("simulate " + c.string() + " --out " + (dir.path() / "empty").string() + " --quiet").exit_code, 0);
  // What the campaign runner puts in a run directory before it starts the child.
  put(dir, "runner/input.json", kTinyDry);
  put(dir, "runner/stdout.log", "");
  put(dir, "runner/stderr.log", "");
  const Result r = run("simulate " + (dir.path() / "runner" / "input.json").string() + " --out " +
                       (dir.path() / "runner").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

/// One frame of a LAMMPS text dump: its ITEM sections.
struct Frame {
  long long step = -1;
  double time = NAN;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

Frame read_frame(const fs::path& p) {
  std::ifstream in(p);
  Frame f;
  std::string line;
  std::size_t atoms = 0;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIMESTEP") {
      in >> f.step;
    } else if (line == "ITEM: TIME") {
      in >> f.time;
    } else if (line == "ITEM: NUMBER OF ATOMS") {
      in >> atoms;
    } else if (line.rfind("ITEM: ATOMS ", 0) == 0) {
      std::istringstream cols(line.substr(12));
      for (std::string c; cols >> c;) f.columns.push_back(c);
      for (std::size_t i = 0; i < atoms; ++i) {
        std::vector<double> row(f.columns.size());
        for (double& v : row) in >> v;
        f.rows.push_back(row);
      }
    }
  }
  return f;
}

TEST(RunOutputs, DumpFramesAtStatedTimesWithTimeSortedIdsAndType) {
  TempDir dir;
  const auto c = dir.write("case.json", kTinyDry);
  const fs::path out = dir.path() / "out";
  const Result r = run("simulate " + c.string() + " --out " + out.string() + " --dump --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double tau_c = metric(out, "tau_c");
  const auto n = static_cast<std::size_t>(metric(out, "n_discs"));
  std::map<std::string, double> expected;  // file name -> t/tau_c: 0, 0.12, ..., 0.6
  for (int i = 0; i <= 5; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "grains_t%07.3f.txt", 0.12 * i);
    expected[name] = 0.12 * i;
  }
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(out / "dump")) found.push_back(e.path().filename().string());
  std::sort(found.begin(), found.end());
  std::vector<std::string> names;
  for (const auto& [name, t] : expected) names.push_back(name);
  ASSERT_EQ(found, names);
  for (const auto& [name, t] : expected) {
    SCOPED_TRACE(name);
    const Frame f = read_frame(out / "dump" / name);
    // The time since the gate removal, to within half a DEM step (dt < 1e-4 tau_c here).
    EXPECT_NEAR(f.time, t * tau_c, 1e-4 * tau_c);
    if (t == 0.0) {
      EXPECT_EQ(f.step, 0);
    } else {
      EXPECT_GT(f.step, 0);
    }
    const std::vector<std::string> columns = {"id", "type", "x", "y", "vx", "vy", "omegaz", "radius"};
    ASSERT_EQ(f.columns, columns);
    ASSERT_EQ(f.rows.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(f.rows[i][0], static_cast<double>(i + 1)) << "ids sorted";
      EXPECT_EQ(f.rows[i][1], 1.0) << "every grain is type 1";
      EXPECT_GT(f.rows[i][7], 0.0);
    }
  }
}

TEST(RunOutputs, FluidFieldsComeWithAParaViewSeries) {
  TempDir dir;
  const auto c = dir.write("case.json", kTinyWet);
  const fs::path out = dir.path() / "out";
  const Result r = run("simulate " + c.string() + " --out " + out.string() + " --dump --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // water.vti_times_tau_c and, with --dump, the profile times.
  std::map<std::string, double> vti;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".vti") vti[e.path().filename().string()] = NAN;
  const std::vector<std::string> expected = {"fluid_t000.000.vti", "fluid_t000.100.vti", "fluid_t000.150.vti",
                                             "fluid_t000.200.vti"};
  std::vector<std::string> names;
  for (const auto& [name, t] : vti) names.push_back(name);
  ASSERT_EQ(names, expected);
  const std::string pvd = read_file(out / "fluid.pvd");
  EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos) << pvd;
  const std::regex dataset(R"re(<DataSet timestep="([^"]+)"[^>]* file="([^"]+)"/>)re");
  std::map<std::string, double> listed;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), dataset); it != std::sregex_iterator(); ++it)
    listed[(*it)[2]] = std::stod((*it)[1]);
  ASSERT_EQ(listed.size(), expected.size()) << pvd;
  for (const auto& [name, t] : listed) {
    ASSERT_TRUE(vti.count(name)) << name << " listed but not written";
    EXPECT_NEAR(t, std::stod(name.substr(7, 7)), 1e-9) << name;  // its t/tau_c, as in the name
  }
}

// issue 16: a column from a grain list (a 10 x 5 square packing of 2.5 mm discs: L_i 50 mm, H_i 25 mm) with
// the authors' contact law and no spin, dry and submerged without buoyancy. The run starts from the file's
// grains (no deposition, relaxation or gate), the LAMMPS log holds the paper_code words, the resolved case
// the file's hash; submerged, the fix gets `buoyancy 0` and E_0_buoyant is E_0.
TEST(RunOutputs, ColumnFromFileWithThePaperCodeLaw) {
  TempDir dir;
  std::ostringstream csv;
  csv << "x,y,r\n";
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 10; ++i) csv << (2 * i + 1) * 2.5e-3 << "," << (2 * j + 1) * 2.5e-3 << ",0.0025\n";
  const fs::path grains = dir.write("grains.csv", csv.str());
  for (const std::string fluid : {"none", "water"}) {
    const std::string water = fluid == "water"
                                  ? R"(, "water": {"buoyancy": false, "dx_m": 8e-4, "les": "smagorinsky",
                                          "target_lattice_velocity": 0.1})"
                                  : "";
    const fs::path file = dir.write("case_" + fluid + ".json",
                                    R"({"volume_cm3": 1250, "aspect_ratio": 0.5, "fluid": ")" + fluid +
                                        R"(", "seed": 1, "t_end_tau_c": 0.2, "grains": {"scale": 4.0},
                "contact": {"model": "paper_code", "rotation": "suppressed"},
                "column": {"from_file": ")" +
                                        grains.string() + "\"}" + water + "}");
    const fs::path out = dir.path() / ("out_" + fluid);
    const Result r = run("simulate " + file.string() + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(metric(out, "n_discs"), 50);
    EXPECT_EQ(metric(out, "dem_steps_preparation"), 0);
    const nlohmann::json resolved = nlohmann::json::parse(read_file(out / "case.json"));
    EXPECT_EQ(resolved.at("column").at("sha256").get<std::string>().size(), 64u);
    const std::string log = read_file(out / "lammps.log");
    EXPECT_NE(log.find("hooke 1600000 64 tangential linear_nohistory"), std::string::npos);
    EXPECT_NE(log.find("damping velocity limit_damping"), std::string::npos);
    EXPECT_NE(log.find("fix integrate all nve\n"), std::string::npos);
    EXPECT_EQ(log.find("fix gate"), std::string::npos);
    if (fluid == "water") {
      EXPECT_NE(log.find(" buoyancy 0 "), std::string::npos);
      EXPECT_DOUBLE_EQ(metric(out, "E_0_buoyant"), metric(out, "E_0"));
    }
  }
}

}  // namespace

namespace {

/// The rows of a grain-state file (OUT/grain_states/state_t*.csv) by column name.
std::vector<std::map<std::string, double>> grain_state_rows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::map<std::string, double> row;
    std::string v;
    for (std::size_t k = 0; k < names.size() && std::getline(ss, v, ','); ++k) row[names[k]] = std::stod(v);
    rows.push_back(row);
  }
  return rows;
}

// issue 16: output.grain_states_tau_c writes every grain's state (with the coupling's hydrodynamic load) at
// the stated times; dem.velocity_perturbation_m_s shifts each t = 0 velocity component by at most its
// amplitude (and not by zero), the column otherwise the same.
TEST(RunOutputs, GrainStatesAndTheVelocityPerturbation) {
  TempDir dir;
  nlohmann::json wet = nlohmann::json::parse(kTinyWet);
  wet["output"]["grain_states_tau_c"] = {0.0, 0.2};
  const auto plain = dir.write("plain.json", wet.dump());
  wet["dem"] = {{"velocity_perturbation_m_s", 1e-9}};
  const auto kicked = dir.write("kicked.json", wet.dump());
  for (const char* name : {"plain", "kicked"}) {
    const Result r = run("simulate " + (dir.path() / (std::string(name) + ".json")).string() + " --out " +
                         (dir.path() / name).string() + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const fs::path states = dir.path() / "plain" / "grain_states";
  ASSERT_TRUE(fs::exists(states / "state_t000.000.csv"));
  ASSERT_TRUE(fs::exists(states / "state_t000.200.csv"));
  const auto later = grain_state_rows(states / "state_t000.200.csv");
  ASSERT_EQ(later.size(), static_cast<std::size_t>(metric(dir.path() / "plain", "n_discs")));
  double fy_sum = 0.0;
  for (const auto& g : later) {
    for (const char* col : {"x_m", "y_m", "r_m", "vx_m_s", "vy_m_s", "omega_rad_s", "fx_hydro_N_m",
                            "fy_hydro_N_m", "contacts_grains", "contacts_walls", "contacts_main", "in_main"})
      ASSERT_TRUE(g.count(col)) << col;
    fy_sum += g.at("fy_hydro_N_m");
  }
  EXPECT_NE(fy_sum, 0.0);  // the fluid acts on the grains
  const auto a = grain_state_rows(states / "state_t000.000.csv");
  const auto b = grain_state_rows(dir.path() / "kicked" / "grain_states" / "state_t000.000.csv");
  ASSERT_EQ(a.size(), b.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].at("x_m"), b[i].at("x_m"));  // the same column
    for (const char* v : {"vx_m_s", "vy_m_s"}) largest = std::max(largest, std::abs(a[i].at(v) - b[i].at(v)));
  }
  EXPECT_GT(largest, 1e-10);
  EXPECT_LE(largest, 1e-9 * (1 + 1e-6) + 1e-15);
}

}  // namespace
