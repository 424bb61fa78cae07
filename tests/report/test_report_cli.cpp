// `runout report|check` as a researcher meets them: exit codes (0 all evaluable claims pass, 3 a claim
// fails, 2 bad input), well-formed md/csv/tex, and PNG figures when matplotlib is present.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>

#include "report/output.hpp"
#include "tests/report/design.hpp"
#include "tests/support/read_file.hpp"
#include "tests/support/run_cli.hpp"

namespace {

using runout::testing::read_file;

namespace fs = std::filesystem;
using runout::report::testing::design_runs;
using runout::report::testing::SyntheticDatabase;

struct Result {
  int exit_code = -1;
  std::string out;  // stdout (and stderr when merged)
};

Result run(const std::string& args, bool merge_stderr = true) {
  const auto r = runout::testing::run_cli(RUNOUT_EXE, args, merge_stderr);
  return {r.exit_code, r.output};
}

/// RFC 4180 fields of each line (quoted fields may hold commas and doubled quotes; no newlines in ours).
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          fields.back() += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
        } else {
          fields.back() += c;
        }
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    rows.push_back(fields);
  }
  return rows;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

class ReportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("runout-report-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A database holding `studies`, their runs done by the commit of the binary under test (not stale).
  fs::path database(
      std::vector<std::pair<std::string, std::vector<runout::report::testing::SyntheticRun>>> studies) {
    const std::string commit = binary_commit();
    const fs::path p = dir_ / "results.db";
    SyntheticDatabase db(p);
    for (auto& [name, runs] : studies) {
      for (auto& r : runs) r.code_commit = commit;
      db.add_study(name, runs);
    }
    return p;
  }
  /// The commit `runout --version` reports: "0.1.0 (526a5f99a60f)".
  static std::string binary_commit() {
    const std::string v = run("--version").out;
    const auto open = v.find('('), close = v.find(')');
    return open == std::string::npos || close == std::string::npos ? ""
                                                                   : v.substr(open + 1, close - open - 1);
  }
  /// Claims the design study passes (or cannot judge): check exits 0.
  fs::path passing_claims() {
    const fs::path p = dir_ / "claims.json";
    std::ofstream(p) << R"({"version": 1, "claims": [
      {"id": "aoa-higher", "section": "T1", "quote": "q", "rule": "difference", "metric": "aoa_min_deg",
       "expect": "submerged > dry"},
      {"id": "aoa-rises", "section": "T1", "quote": "q", "rule": "trend", "metric": "aoa_max_deg",
       "group": "submerged", "sign": "+"},
      {"id": "peak-lower", "section": "S2", "quote": "q", "rule": "difference", "metric": "ke_peak_norm",
       "expect": "submerged < dry"},
      {"id": "froude", "section": "H", "quote": "q", "rule": "trend", "metric": "froude_peak",
       "group": "submerged", "sign": "+"}]})";
    return p;
  }
  /// `report --out` on the study "design" of `runs`: exit 0, every figure, no traceback or warning. Its
  /// output, or nullopt when no python3 has matplotlib (`why` says why; the caller skips).
  std::optional<Result> report_figures(std::vector<runout::report::testing::SyntheticRun> runs,
                                       std::string& why);
  fs::path dir_;
};

TEST_F(ReportCli, CheckExitsZeroWhenEveryEvaluableClaimPasses) {
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("check --db " + db.string() + " --claims " + passing_claims().string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(count(r.out, "PASS "), 3) << r.out;
  EXPECT_NE(r.out.find("N/A  froude"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 PASS, 0 FAIL, 1 N/A of 4 claims"), std::string::npos) << r.out;
}

TEST_F(ReportCli, CheckExitsThreeWhenAClaimFails) {
  // Submerged KE peak 0.12 > dry 0.10: the paper's "peak KE lower submerged" fails.
  const fs::path db = database({{"design", design_runs(0.12)}});
  const Result r = run("check --db " + db.string() + " --claims " + passing_claims().string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("FAIL peak-lower"), std::string::npos) << r.out;
  const Result j = run("check --json --db " + db.string() + " --claims " + passing_claims().string(), false);
  EXPECT_EQ(j.exit_code, 3);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc.at("summary").at("fail"), 1);
  EXPECT_EQ(doc.at("claims").at(2).at("verdict"), "FAIL");
  EXPECT_NEAR(doc.at("claims").at(2).at("numbers").at("volumes").at(0).at("difference").get<double>(), 0.02,
              1e-12);
}

TEST_F(ReportCli, CheckIsNotAvailableNotFailedWhenSubmergedRunsAreNotAvailable) {
  const fs::path db = database({{"quick", design_runs(0.065, "not_available")}});
  // Version 2 (claims_v2.json), as before version 3: PASS/FAIL/N/A.
  const Result v2 = run("check --db " + db.string() + " --claims-version 2");
  EXPECT_EQ(v2.exit_code, 0) << v2.out;
  EXPECT_NE(v2.out.find("N/A  T1-aoa-min-higher-submerged"), std::string::npos) << v2.out;
  EXPECT_NE(v2.out.find("3 not_available"), std::string::npos) << v2.out;
  EXPECT_NE(v2.out.find("PASS T1-aoa-min-constant-dry"), std::string::npos) << v2.out;
  // The shipped claims file (version 3): the same claims N/A; the dry angle's seed means are exactly 30
  // at every volume, no spread to judge a constant by: N/A where version 2 said PASS.
  const Result r = run("check --db " + db.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("version 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("N/A           T1-aoa-min-higher-submerged"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 not_available"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("N/A           T1-aoa-min-constant-dry"), std::string::npos) << r.out;
}

// Version 3 through the command: the three-way table's columns, exit 3 only on a CONTRADICTED claim, and
// --claims-version chosen wrongly is bad input.
TEST_F(ReportCli, CheckVersionThreePrintsTheTableAndExitsThreeOnlyWhenContradicted) {
  const fs::path claims = dir_ / "v3.json";
  std::ofstream(claims) << R"({"version": 3, "claims": [
      {"id": "peak-lower", "section": "S2", "quote": "q", "rule": "difference", "metric": "ke_peak_norm",
       "expect": "submerged < dry"},
      {"id": "runout-longer-30000", "section": "S5", "quote": "q", "rule": "difference", "metric": "runout_norm",
       "expect": "submerged > dry", "volumes": [30000]}]})";
  // Submerged peak 0.065 against dry 0.100: SUPPORTED; run-out at 30,000 0.27 vs 0.28 (t = -sqrt 3):
  // INCONCLUSIVE, so exit 0.
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("check --db " + db.string() + " --claims " + claims.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* column : {"verdict", "effect [interval]", "p raw", "p Holm", "MDE"})
    EXPECT_NE(r.out.find(column), std::string::npos) << column << "\n" << r.out;
  EXPECT_NE(r.out.find("SUPPORTED     peak-lower"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("INCONCLUSIVE  runout-longer-30000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("paired t, 3 seeds"), std::string::npos) << r.out;
  // Submerged peak 0.12 > 0.10 at every volume: the paper's "lower" is CONTRADICTED: exit 3.
  fs::remove(db);
  const fs::path higher = database({{"design", design_runs(0.12)}});
  const Result c = run("check --db " + higher.string() + " --claims " + claims.string());
  EXPECT_EQ(c.exit_code, 3) << c.out;
  EXPECT_NE(c.out.find("CONTRADICTED  peak-lower"), std::string::npos) << c.out;
  const Result j = run("check --json --db " + higher.string() + " --claims " + claims.string(), false);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc.at("claims").at(0).at("verdict"), "CONTRADICTED");
  EXPECT_TRUE(doc.at("claims").at(0).at("mde").is_number());
  EXPECT_EQ(doc.at("exit_code"), 3);
  for (const std::string& bad :
       std::vector<std::string>{" --claims-version 7", " --claims-version 2 --claims " + claims.string()}) {
    const Result b = run("check --db " + higher.string() + bad);
    EXPECT_EQ(b.exit_code, 2) << bad << "\n" << b.out;
    EXPECT_NE(b.out.find("--claims-version"), std::string::npos) << b.out;
  }
}

TEST_F(ReportCli, BadInputExitsTwoWithOneClearMessage) {
  const fs::path db = database({{"a", design_runs()}, {"b", design_runs()}});
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"check --db " + (dir_ / "absent.db").string(), "no such database file"},
      {"check --db " + db.string(), "--study is needed: the database holds 2 studies: a, b"},
      {"check --db " + db.string() + " --study c", "--study c: no such study"},
      {"report --db " + db.string() + " --study a --format pdf", "--format"},
      {"check --db " + db.string() + " --study a --claims " + (dir_ / "none.json").string(),
       "cannot be read"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.must_mention), std::string::npos) << c.args << "\n" << r.out;
  }
  std::ofstream(dir_ / "not-a-db") << "hello, I am not SQLite\n";
  const Result r = run("check --db " + (dir_ / "not-a-db").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not a usable runout results database"), std::string::npos) << r.out;
}

TEST_F(ReportCli, CsvHasTheSameNumberOfFieldsOnEveryRow) {
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("report --db " + db.string() + " --format csv", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 1u + 3u * 8u);  // header + 3 volumes x 8 quantities
  for (const auto& row : rows) EXPECT_EQ(row.size(), rows.front().size());
  EXPECT_EQ(rows[0][5], "dry_mean");
  EXPECT_EQ(rows[1][3], "runout_norm");
  EXPECT_NEAR(std::stod(rows[1][5]), 0.26, 1e-9);          // dry mean at 10,000
  EXPECT_NEAR(std::stod(rows[1][14]), 0.23 / 0.26, 1e-9);  // ratio
}

// Issue 19 (extra): numeric columns hold a number or nothing; `n/a` made pandas read them as text (object
// dtype), an empty cell it reads as NaN. The design study has no pore pressure: those rows are empty.
TEST_F(ReportCli, CsvNumericColumnsAreEmptyWhereNothingWasMeasured) {
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("report --db " + db.string() + " --format csv", false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = parse_csv(r.out);
  ASSERT_GT(rows.size(), 1u);
  ASSERT_EQ(rows[0][4], "dry_n");
  ASSERT_EQ(rows[0][15], "ratio_se");
  int empty = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    for (std::size_t k = 2; k <= 15; ++k) {
      if (k == 3) continue;  // the metric's name
      const std::string& cell = rows[i].at(k);
      if (cell.empty()) {
        ++empty;
        continue;
      }
      std::size_t used = 0;
      EXPECT_NO_THROW(std::stod(cell, &used)) << rows[0][k] << " = '" << cell << "' in row " << i;
      EXPECT_EQ(used, cell.size()) << rows[0][k] << " = '" << cell << "' in row " << i;
    }
  EXPECT_GT(empty, 0) << "the design study has unmeasured quantities: some cells must be empty";
}

// Issue 19 row 3: the submerged runs at 10,000 cm3 stopped at t_end = 2 tau_c without settling (the angle of
// attack then comes from that last, moving state: aoa_from_final_state = 1). Their run-out is no final
// run-out and their angle none at 3 tau_c: the cells say so, the notes name the runs, and claims on those
// quantities at 10,000 cm3 are N/A (0 of the 3 seeds remain, min_seeds 2); KE peak is still judged.
std::vector<runout::report::testing::SyntheticRun> design_runs_cut_at_two_tau_c() {
  auto runs = design_runs();
  for (auto& r : runs) {
    const bool cut = r.fluid == "water" && r.volume_cm3 == 10000.0;
    r.text_metrics["stop_reason"] = cut ? "t_end" : "settled";
    r.metrics["aoa_from_final_state"] = cut ? 1.0 : 0.0;
    r.metrics["t_end_tau_c_reached"] = cut ? 2.0 : 5.0;
  }
  return runs;
}

TEST_F(ReportCli, RunsStoppedBeforeSettlingOrBeforeTheAngleTimeAreLeftOut) {
  const fs::path db = database({{"design", design_runs_cut_at_two_tau_c()}});
  const fs::path claims = dir_ / "claims.json";
  std::ofstream(claims) << R"({"version": 1, "claims": [
      {"id": "runout-lower", "section": "S", "quote": "q", "rule": "difference", "metric": "runout_norm",
       "expect": "submerged < dry", "volumes": [10000]},
      {"id": "aoa-higher", "section": "T1", "quote": "q", "rule": "difference", "metric": "aoa_min_deg",
       "expect": "submerged > dry", "volumes": [10000]},
      {"id": "peak-lower", "section": "S2", "quote": "q", "rule": "difference", "metric": "ke_peak_norm",
       "expect": "submerged < dry", "volumes": [10000]}]})";
  const Result j = run("check --json --db " + db.string() + " --claims " + claims.string(), false);
  EXPECT_EQ(j.exit_code, 0) << j.out;
  const auto doc = nlohmann::json::parse(j.out);
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& c : doc.at("claims")) by_id[c.at("id").get<std::string>()] = c;
  EXPECT_EQ(by_id.at("runout-lower").at("verdict"), "N/A") << by_id.at("runout-lower").dump();
  EXPECT_NE(by_id.at("runout-lower").at("reason").get<std::string>().find("not settled"), std::string::npos)
      << by_id.at("runout-lower").dump();
  EXPECT_EQ(by_id.at("aoa-higher").at("verdict"), "N/A") << by_id.at("aoa-higher").dump();
  EXPECT_NE(by_id.at("aoa-higher").at("reason").get<std::string>().find("not reached"), std::string::npos)
      << by_id.at("aoa-higher").dump();
  EXPECT_EQ(by_id.at("peak-lower").at("verdict"), "PASS") << by_id.at("peak-lower").dump();

  const Result md = run("report --db " + db.string() + " --format md", false);
  ASSERT_EQ(md.exit_code, 0) << md.out;
  // The 10,000 cm3 rows: run-out and total KE not settled, angles not reached, for the 3 submerged runs.
  EXPECT_EQ(count(md.out, "| not settled (3) |"), 2) << md.out;  // runout_norm, ke_total_norm
  EXPECT_EQ(count(md.out, "| not reached (3) |"), 2) << md.out;  // aoa_min_deg, aoa_max_deg
  EXPECT_NE(md.out.find("3 run(s) stopped at t_end before settling"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("3 run(s) stopped before the angle-of-attack time"), std::string::npos) << md.out;

  // CSV: no submerged value of those quantities at 10,000 cm3.
  const Result csv = run("report --db " + db.string() + " --format csv", false);
  ASSERT_EQ(csv.exit_code, 0) << csv.out;
  int cut_rows = 0;
  for (const auto& row : parse_csv(csv.out))
    if (row.size() > 9 && row[2] == "10000" &&
        (row[3] == "runout_norm" || row[3] == "ke_total_norm" || row[3] == "aoa_min_deg" ||
         row[3] == "aoa_max_deg")) {
      ++cut_rows;
      EXPECT_EQ(row[9], "0") << row[3];  // submerged_n
      EXPECT_EQ(row[4], "3") << row[3];  // dry_n: the dry runs settled
    }
  EXPECT_EQ(cut_rows, 4);
}

TEST_F(ReportCli, MarkdownTablesHaveEqualColumnsPerRow) {
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("report --db " + db.string() + " --format md", false);
  ASSERT_EQ(r.exit_code, 0);
  std::istringstream in(r.out);
  std::string line;
  int columns = -1, tables = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '|') {
      columns = -1;
      continue;
    }
    EXPECT_EQ(line.back(), '|') << line;
    const int c = count(std::regex_replace(line, std::regex("\\\\\\|"), ""), "|");
    if (columns < 0) {
      columns = c;
      ++tables;
    }
    EXPECT_EQ(c, columns) << line;
  }
  EXPECT_EQ(tables, 4);  // runs, run-out/energy, angle of attack, claims
  EXPECT_NE(r.out.find("| 10,000 | run-out (L_f - L_i)/L_i | 0.260 ± 0.010 (n=3) | 0.230 ± 0.020 (n=3) |"),
            std::string::npos)
      << r.out;
}

TEST_F(ReportCli, TexIsBalancedAndRowsMatchTheirColumns) {
  const fs::path db = database({{"design", design_runs()}});
  const Result r = run("report --db " + db.string() + " --format tex", false);
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(count(r.out, "\\begin{"), count(r.out, "\\end{"));
  EXPECT_EQ(count(r.out, "\\begin{document}"), 1);
  EXPECT_EQ(count(r.out, "$") % 2, 0) << "unbalanced math";
  // In each tabular every row has (columns - 1) unescaped '&'.
  std::istringstream in(r.out);
  std::string line;
  int columns = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, std::regex("\\\\begin\\{tabular\\}\\{([rlp0-9{}.cm]+)\\}"))) {
      columns = static_cast<int>(std::regex_replace(m[1].str(), std::regex("\\{[^}]*\\}"), "").size());
      continue;
    }
    if (line.find("\\end{tabular}") != std::string::npos) columns = 0;
    if (columns > 0 && line.size() > 2 && line.compare(line.size() - 2, 2, "\\\\") == 0) {
      const std::string unescaped = std::regex_replace(line, std::regex("\\\\&"), "");
      EXPECT_EQ(count(unescaped, "&"), columns - 1) << line;
    }
  }
}

/// Every figure of report/figures.py: a whole PNG each, and no temporary file left beside them. Figures 2, 8
/// and 9 are written also without snapshots (a placeholder with a note).
void expect_all_figures(const fs::path& out) {
  for (const char* f : {"fig3a_runout_evolution.png", "fig4a_ke_evolution.png", "fig3b_runout_final.png",
                        "fig4b_ke_total.png", "fig_table1_aoa.png", "fig5_pore_pressure.png",
                        "fig6_froude.png", "fig7_profiles.png", "fig2_snapshots.png",
                        "fig8_front_vorticity.png", "fig9_front_streamlines.png"}) {
    const std::string png = read_file(out / f);
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << f;
    EXPECT_NE(png.find("IEND"), std::string::npos) << f;
  }
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left a temporary file";
  // Issue 19 row 10: the PNGs were 0600 (Python's mkstemp), report.md 0666 less the umask.
  const fs::perms md_mode = fs::status(out / "report.md").permissions();
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() == ".png") {
      EXPECT_EQ(static_cast<int>(fs::status(e.path()).permissions()), static_cast<int>(md_mode))
          << e.path().filename() << " has another mode than report.md";
    }
  }
}

std::optional<Result> ReportCli::report_figures(std::vector<runout::report::testing::SyntheticRun> runs,
                                                std::string& why) {
  const fs::path db = database({{"design", std::move(runs)}});
  const fs::path out = dir_ / "report";
  const Result r = run("report --db " + db.string() + " --out " + out.string());
  if (runout::report::find_python_with_matplotlib(why).empty()) return std::nullopt;
  EXPECT_EQ(r.exit_code, 0) << r.out;
  expect_all_figures(out);
  EXPECT_EQ(r.out.find("Traceback"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Warning"), std::string::npos) << r.out;
  return r;
}

// The design study has no pore pressure, Froude series or profiles: figures 5-7 are written with a note.
TEST_F(ReportCli, OutWritesTablesAndPngFigures) {
  const fs::path db = database({{"design", design_runs()}});
  const fs::path out = dir_ / "report";
  const Result r = run("report --db " + db.string() + " --out " + out.string());
  std::string why;
  const bool have_matplotlib = !runout::report::find_python_with_matplotlib(why).empty();
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* f : {"report.md", "report.csv", "report.tex"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  if (!have_matplotlib) GTEST_SKIP() << "matplotlib absent (" << why << "): figures not checked";
  expect_all_figures(out);
  EXPECT_EQ(r.out.find("Traceback"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Warning"), std::string::npos) << r.out;
}

// Row 3 in the figures: figures.py leaves the same values out (and says so in the note) without failing.
TEST_F(ReportCli, OutDrawsFiguresWithoutTheRunsStoppedBeforeSettling) {
  std::string why;
  if (!report_figures(design_runs_cut_at_two_tau_c(), why))
    GTEST_SKIP() << "matplotlib absent (" << why << ")";
}

// Figures 5-7 from their data: pore pressure and Froude series of the submerged runs, the outlines of every
// run at 10,000 cm3 (the volume Fig. 7 picks) with L_i and H_i to normalise them.
TEST_F(ReportCli, OutDrawsPorePressureFroudeAndProfileFiguresFromTheirData) {
  auto runs = design_runs();
  for (auto& r : runs) {
    const double k = r.volume_cm3 / 10000.0;
    const double L_i = 0.2236 * std::sqrt(k), H_i = 0.2 * L_i;
    r.metrics["L_i"] = L_i;
    r.metrics["H_i"] = H_i;
    if (r.fluid == "water") {
      r.metrics["pore_pressure_norm_tau_c"] = runout::report::testing::seeded(-0.3 + 0.05 * k, 0.02, r.seed);
      std::vector<double> t, fr;
      for (int i = 0; i <= 24; ++i) {
        t.push_back(0.5 * i);
        fr.push_back(0.2 * k * t.back() * std::exp(1.0 - t.back() / 3.0) / 3.0);  // peak 0.2 k at 3 tau_c
      }
      r.series["froude"] = {t, fr};
    }
    if (r.volume_cm3 == 10000.0)
      for (const double time : {0.0, 1.0, 3.0, 9.0}) {
        std::vector<double> x, h;
        const double front = L_i * (1.0 + 0.03 * time);
        for (int i = 0; i <= 50; ++i) {
          x.push_back(front * i / 50.0);
          h.push_back(H_i * std::max(0.0, 1.0 - 0.04 * time * x.back() / L_i));
        }
        r.profiles[time] = {x, h};
      }
  }
  std::string why;
  const std::optional<Result> r = report_figures(runs, why);
  if (!r) GTEST_SKIP() << "matplotlib absent (" << why << "): figures not checked";
}

// Figures 2, 8 and 9 from their snapshots: the seed-1 submerged runs at 10,000 and 20,000 cm3 (30,000 has
// none) hold 200 grains (r = 1.5 mm) on a 40 x 5 lattice filling the L_i x H_i column and stretching to the
// right with time, and a 60 x 20 fluid grid over 2 L_i x 2 H_i: blocks inside the grains' region are solid
// (fraction 0, velocity 0), the others hold the solid-body vortex u = Omega (-(y - yc), x - xc) around a
// point 0.5 H_i beside the front. Its vorticity is 2 Omega everywhere, which figures.py must find at 3 tau_c
// in each panel.
TEST_F(ReportCli, OutDrawsSnapshotAndFrontFiguresFromTheirData) {
  constexpr double kOmega = 5.0;  // rad/s
  constexpr double kRadius = 1.5e-3;
  auto runs = design_runs();
  for (auto& r : runs) {
    const double k = r.volume_cm3 / 10000.0;
    const double L_i = 0.2236 * std::sqrt(k), H_i = 0.2 * L_i;
    r.metrics["L_i"] = L_i;
    r.metrics["H_i"] = H_i;
    if (r.fluid != "water" || r.seed != 1 || r.volume_cm3 > 20000.0) continue;
    for (const double t : {0.0, 1.0, 3.0, 6.0, 9.0}) {
      const double stretch = 1.0 + 0.05 * t;
      auto& grains = r.grain_snapshots[t];
      for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 40; ++i) {
          const double x0 = (i + 0.5) * L_i / 40.0;
          grains.push_back(
              {x0 * stretch, (j + 0.5) * H_i / 5.0, kRadius, 0.1 * x0 / L_i * std::exp(-t / 3.0)});
        }
      const double front = 39.5 / 40.0 * L_i * stretch + kRadius;
      const double xc = front + 0.5 * H_i, yc = 0.5 * H_i;
      auto& cells = r.fluid_snapshots[t];
      for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 60; ++i) {
          const double x = (i + 0.5) * 2.0 * L_i / 60.0, y = (j + 0.5) * 2.0 * H_i / 20.0;
          if (x < L_i * stretch && y < H_i)
            cells.push_back({x, y, 0.0, 0.0, 0.0});
          else
            cells.push_back({x, y, -kOmega * (y - yc), kOmega * (x - xc), 1.0});
        }
    }
  }
  std::string why;
  const std::optional<Result> r = report_figures(runs, why);
  if (!r) GTEST_SKIP() << "matplotlib absent (" << why << "): figures not checked";
  // One line per Fig. 8 panel. numpy.gradient is exact for the linear field; the grain-covered blocks' zero
  // velocity would spoil the cells beside them, which figures.py leaves out of the maximum (only cells whose
  // whole stencil is fluid and inside the grid count).
  const std::regex line(R"(figures\.py: fig8 volume (\d+) run (\S+): max \|omega_z\| = ([-+0-9.eE]+) 1/s)");
  std::vector<std::string> volumes;
  for (std::sregex_iterator m(r->out.begin(), r->out.end(), line), end; m != end; ++m) {
    volumes.push_back((*m)[1].str());
    EXPECT_EQ((*m)[2].str(), "design-w") << m->str();  // the run id's first 8 characters
    EXPECT_NEAR(std::stod((*m)[3].str()), 2.0 * kOmega, 0.05 * 2.0 * kOmega) << m->str();
  }
  EXPECT_EQ(volumes, (std::vector<std::string>{"10000", "20000"})) << r->out;
}

// report/accuracy.py on a one-at-a-time study: the first run's point is the reference, the all-null point the
// default, errors are seed means minus the reference, the noise floor is the default's seed sd, the cost is
// rest + collapse wall time. Numbers chosen so that every cell can be checked by hand.
TEST_F(ReportCli, AccuracyTableAgainstTheReferenceWithTheNoiseFloor) {
  using runout::report::testing::SyntheticRun;
  std::string why;
  const std::string python = runout::report::find_python_with_matplotlib(why);
  if (python.empty()) GTEST_SKIP() << "matplotlib absent (" << why << ")";
  const auto make = [](const std::string& id, int seed, const std::string& dx, double runout, double ke,
                       double t_peak, double cost) {
    SyntheticRun r;
    r.volume_cm3 = 2500;
    r.fluid = "water";
    r.seed = seed;
    r.id = id;
    r.labels_json = "{\"seed\":" + std::to_string(seed) + ",\"water.dx_m\":" + dx + "}";
    r.metrics = {{"runout_norm", runout},
                 {"ke_peak_norm", ke},
                 {"t_ke_peak_tau_c", t_peak},
                 {"wall_time_rest_s", 0.25 * cost},
                 {"wall_time_collapse_s", 0.75 * cost}};
    return r;
  };
  // Default on seeds 1-3: run-out 0.40, 0.42, 0.44 (mean 0.42, sd 0.02); KE 0.010, 0.012, 0.014; t 2, 3, 4.
  const std::vector<SyntheticRun> runs = {
      make("ref", 1, "5e-05", 0.45, 0.011, 3.5, 4000.0), make("d1", 1, "null", 0.40, 0.010, 2.0, 250.0),
      make("d2", 2, "null", 0.42, 0.012, 3.0, 250.0), make("d3", 3, "null", 0.44, 0.014, 4.0, 250.0),
      make("coarse", 1, "0.0002", 0.30, 0.020, 1.5, 20.0)};
  const fs::path db = database({{"accuracy", runs}});
  const fs::path out = dir_ / "accuracy";
  const auto r = runout::testing::run_cli(python,
                                          (fs::path(RUNOUT_SOURCE_DIR) / "report" / "accuracy.py").string() +
                                              " --db " + db.string() + " --out " + out.string(),
                                          true);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = read_file(out / "accuracy.md");
  // | point | runs done | cost | means x3 | errors x3 |
  EXPECT_NE(md.find("| water.dx_m = 5e-05 (reference) | 1 / 1 | 4e+03 | 0.45 | 0.011 | 3.5 | - | - | - |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| default (default) | 3 / 3 | 250 | 0.42 | 0.012 | 3 | -0.03 | 0.001 | -0.5 |"),
            std::string::npos)
      << md;
  // The default on the reference's seed (1) alone: 0.40 - 0.45, 0.010 - 0.011, 2 - 3.5.
  EXPECT_NE(
      md.find(
          "| default, seed 1 (paired with the reference) | 1 / 1 | 250 | 0.4 | 0.01 | 2 | -0.05 | -0.001 | "
          "-1.5 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| water.dx_m = 0.0002 | 1 / 1 | 20 | 0.3 | 0.02 | 1.5 | -0.15 | 0.009 | -2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| noise floor (default, seed sd) | | | 0.02 | 0.002 | 1 |"), std::string::npos) << md;
  const std::string png = read_file(out / "accuracy_pareto.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // A study that is not in the database: exit 2, named.
  const auto bad =
      runout::testing::run_cli(python,
                               (fs::path(RUNOUT_SOURCE_DIR) / "report" / "accuracy.py").string() + " --db " +
                                   db.string() + " --study nosuch --out " + out.string(),
                               true);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--study nosuch"), std::string::npos) << bad.output;
}

}  // namespace
