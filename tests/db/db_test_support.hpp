// Shared fixtures of the results-database tests: temporary directories, a controllable clock, run specs and
// the files a finished `runout simulate` leaves (written here, with known values).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>

#include "db/store.hpp"

namespace runout::db::testing {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("runout-dbtest-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

inline void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A clock the test moves by hand (unix seconds).
struct ManualClock {
  std::shared_ptr<double> t = std::make_shared<double>(1.8e9);
  Clock clock() const {
    auto shared = t;
    return [shared] { return *shared; };
  }
  void advance(double s) const { *t += s; }
};

inline RunSpec run_spec(int i, const std::string& fluid = "none", double volume_cm3 = 10000) {
  std::ostringstream c;
  c << R"({"aspect_ratio":0.2,"fluid":")" << fluid << R"(","grains":{"scale":1},"seed":)" << i
    << R"(,"volume_cm3":)" << volume_cm3 << "}";
  std::ostringstream labels;
  labels << R"({"fluid":")" << fluid << R"(","seed":)" << i << R"(,"volume_cm3":)" << volume_cm3 << "}";
  // The id must depend on the whole case, as the runner's SHA-256 does (64 hex digits).
  std::ostringstream id;
  for (int part = 0; part < 4; ++part)
    id << std::hex << std::setw(16) << std::setfill('0')
       << std::hash<std::string>{}(c.str() + char('a' + part));
  return {id.str(), c.str(), labels.str()};
}

inline StudyRecord study_record(const std::string& name) {
  return {name, "a test study", R"({"name":")" + name + R"("})", std::string(64, 'e')};
}

/// The KE value the sample series has at sample k (checked after ingest).
inline double sample_ke_norm(int k) { return 0.5 * std::exp(-0.1 * k); }

/// The four files of a finished run: `samples` rows of series.csv (12 columns as `runout simulate` writes),
/// 2 profiles of 5 points, 5 metrics (a number, a bool, a string, a null, runout_norm).
inline void write_run_files(const fs::path& dir, int samples = 20, double runout_norm = 1.25) {
  std::ostringstream metrics;
  metrics
      << "{\n  \"runout_norm\": {\"value\": " << runout_norm
      << ", \"unit\": \"1\", \"description\": \"(L_f - L_i) / L_i\"},\n"
      << "  \"tau_c\": {\"value\": 0.1, \"unit\": \"s\", \"description\": \"sqrt(H_i / g)\"},\n"
      << "  \"preparation_converged\": {\"value\": true, \"unit\": \"bool\", \"description\": \"relaxed\"},\n"
      << "  \"stop_reason\": {\"value\": \"settled\", \"unit\": \"\", \"description\": \"why it stopped\"},\n"
      << "  \"aoa_min_deg\": {\"value\": null, \"unit\": \"deg\", \"description\": \"not evaluable\"}\n}\n";
  write_text(dir / "metrics.json", metrics.str());
  std::ostringstream series;
  series.precision(12);
  series << "t_tau_c,t_s,front_m,runout_norm,height_m,height_norm,ke_translational_J,ke_rotational_J,ke_norm,"
            "ke_main_norm,n_main,n_front\n";
  for (int k = 0; k < samples; ++k) {
    const double t = 0.1 * k;
    series << t << ',' << 0.1 * t << ',' << 0.2 + 0.01 * k << ',' << 0.05 * k << ',' << 0.04 << ',' << 0.9
           << ',' << 1e-3 << ',' << 1e-4 << ',' << sample_ke_norm(k) << ',' << 0.4 << ',' << 1000 << ',' << 3
           << '\n';
  }
  write_text(dir / "series.csv", series.str());
  std::ostringstream profiles;
  profiles << "t_tau_c,from_final_state,x_m,h_m\n";
  for (int p = 0; p < 2; ++p)
    for (int k = 0; k < 5; ++k)
      profiles << 3 + p << ',' << p << ',' << 0.01 * k << ',' << 0.04 - 0.005 * k << '\n';
  write_text(dir / "profiles.csv", profiles.str());
  write_text(
      dir / "provenance.json",
      R"({"git_commit":"c0ffee","git_dirty":false,"host":"testhost","mpi_ranks":1,"wall_time_s":12.5})");
}

inline constexpr int kSampleMetrics = 5;
inline constexpr int kSeriesColumns = 11;  // the 12 columns less t_tau_c
inline constexpr int kSampleProfilePoints = 10;

/// A pid that existed and no longer does (a reaped child).
inline pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

inline RunEnd run_end(const std::string& commit = "c0ffee", double wall_s = 12.5) {
  return {{commit, false, "0.1.0", ""}, 0, wall_s};
}

}  // namespace runout::db::testing
