// `runout check|report` on a study that varies `model` (issue 16, point 6): the runs of each model are
// judged and tabulated apart, side by side (physical first, then paper_code); a submerged run's dry twin is
// the dry run of its own model; `--model` restricts to one; and a study of one model reads exactly as
// before (the expected outputs in tests/report/expected/ were written by the command before models existed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "db/sqlite.hpp"
#include "report/claims.hpp"
#include "report/output.hpp"
#include "report/tables.hpp"
#include "tests/report/design.hpp"
#include "tests/support/read_file.hpp"
#include "tests/support/run_cli.hpp"

namespace {

using runout::testing::read_file;

namespace fs = std::filesystem;
using runout::report::testing::design_runs;
using runout::report::testing::SyntheticDatabase;
using runout::report::testing::SyntheticRun;
using json = nlohmann::json;

struct Result {
  int exit_code = -1;
  std::string out;
};

Result run(const std::string& args, bool merge_stderr = false) {
  const auto r = runout::testing::run_cli(RUNOUT_EXE, args, merge_stderr);
  return {r.exit_code, r.output};
}

/// `text` with every occurrence of `what` replaced by `by`.
std::string replace_all(std::string text, const std::string& what, const std::string& by) {
  if (what.empty()) return text;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + by.size()))
    text.replace(p, what.size(), by);
  return text;
}

std::vector<SyntheticRun> of_model(std::vector<SyntheticRun> runs, const std::string& model) {
  for (auto& r : runs) r.model = model;
  return runs;
}

/// The design study with every run stopped "settled" except the submerged runs at 10,000 cm3, stopped at
/// t_end = 2 tau_c: the report's notes then name runs, and claims leave runs out.
std::vector<SyntheticRun> design_with_stops() {
  auto runs = design_runs();
  for (auto& r : runs) {
    const bool cut = r.fluid == "water" && r.volume_cm3 == 10000.0;
    r.text_metrics["stop_reason"] = cut ? "t_end" : "settled";
    r.metrics["aoa_from_final_state"] = cut ? 1.0 : 0.0;
  }
  return runs;
}

/// The line of `text` that starts with "  " + id (the claim's row of the side-by-side table).
std::string row_of(const std::string& text, const std::string& id) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("  " + id + " ", 0) == 0) return line;
  return "";
}

class ReportModels : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("runout-report-models-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string v = run("--version").out;  // "0.1.0 (526a5f99a60f)"
    const auto open = v.find('('), close = v.find(')');
    if (open != std::string::npos && close != std::string::npos)
      commit_ = v.substr(open + 1, close - open - 1);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A database `file` holding the study `name` of `runs`, done by the binary's commit (not stale).
  fs::path database(const std::string& file, const std::string& name, std::vector<SyntheticRun> runs) {
    const fs::path p = dir_ / file;
    SyntheticDatabase db(p);
    for (auto& r : runs) r.code_commit = commit_;
    db.add_study(name, runs);
    return p;
  }
  /// Physical runs that support "peak KE lower submerged" (0.065 against dry 0.100) and paper_code runs
  /// that contradict it (0.12), in one study "two".
  fs::path two_models() {
    auto runs = design_runs(0.065);
    for (auto& r : of_model(design_runs(0.12), "paper_code")) runs.push_back(r);
    return database("two.db", "two", runs);
  }

  fs::path dir_;
  std::string commit_;
};

// The outputs of a one-model study, byte for byte as the command wrote them before it knew of models (at
// 19d7d08; the build's commit, which the md and tex name, replaced by COMMIT). "exit N" closes each file.
TEST_F(ReportModels, OneModelStudyReadsExactlyAsBefore) {
  const fs::path db = database("one.db", "design", design_with_stops());
  const fs::path expected = fs::path(RUNOUT_SOURCE_DIR) / "tests" / "report" / "expected";
  const struct {
    const char* file;
    std::string args;
  } outputs[] = {
      {"design_check_v3.txt", "check --db " + db.string()},
      {"design_check_v3.json", "check --json --db " + db.string()},
      {"design_check_v2.txt", "check --claims-version 2 --db " + db.string()},
      {"design_report.md", "report --format md --db " + db.string()},
      {"design_report.csv", "report --format csv --db " + db.string()},
      {"design_report.tex", "report --format tex --db " + db.string()},
  };
  for (const auto& o : outputs) {
    const Result r = run(o.args);
    const std::string got =
        replace_all(r.out, commit_, "COMMIT") + "exit " + std::to_string(r.exit_code) + "\n";
    EXPECT_EQ(got, read_file(expected / o.file)) << o.file << ": " << o.args;
  }
}

// The same study with every run marked "paper_code" is still one model: the same output.
TEST_F(ReportModels, OneModelOfPaperCodeReadsAsOneModel) {
  const fs::path physical = database("physical.db", "design", design_runs());
  const fs::path paper = database("paper.db", "design", of_model(design_runs(), "paper_code"));
  for (const char* args : {"check --db ", "check --json --db ", "report --format csv --db "})
    EXPECT_EQ(run(args + physical.string()).out, run(args + paper.string()).out) << args;
}

TEST_F(ReportModels, CheckGivesOneVerdictColumnPerModel) {
  const fs::path db = two_models();
  const Result r = run("check --db " + db.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;  // a CONTRADICTED claim in the paper_code column
  EXPECT_NE(r.out.find("by model: physical, paper_code"), std::string::npos) << r.out;
  const std::string row = row_of(r.out, "S2-ke-peak-lower-submerged");
  ASSERT_FALSE(row.empty()) << r.out;
  const auto supported = row.find("SUPPORTED"), contradicted = row.find("CONTRADICTED");
  ASSERT_NE(supported, std::string::npos) << row;
  ASSERT_NE(contradicted, std::string::npos) << row;
  EXPECT_LT(supported, contradicted) << "physical's column comes first\n" << row;
  // Each column carries its effect: submerged - dry of the peak at the deciding volume, -0.035 (physical)
  // and +0.02 (paper_code), both paired over 3 seeds.
  EXPECT_NE(row.find("SUPPORTED     -0.0350 [-0.0384, -0.0316]"), std::string::npos) << row;
  EXPECT_NE(row.find("CONTRADICTED  0.0200 [0.0166, 0.0234]"), std::string::npos) << row;
  EXPECT_NE(r.out.find("check physical: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("check paper_code: "), std::string::npos) << r.out;

  const Result j = run("check --json --db " + db.string());
  EXPECT_EQ(j.exit_code, 3);
  const json doc = json::parse(j.out);
  EXPECT_EQ(doc.at("models"), json({"physical", "paper_code"}));
  EXPECT_EQ(doc.at("exit_code"), 3);
  ASSERT_EQ(doc.at("per_model").size(), 2u);
  EXPECT_EQ(doc.at("per_model").at(0).at("model"), "physical");
  EXPECT_EQ(doc.at("per_model").at(0).at("exit_code"), 0);
  EXPECT_EQ(doc.at("per_model").at(1).at("exit_code"), 3);
  bool found = false;
  for (const auto& c : doc.at("claims"))
    if (c.at("id") == "S2-ke-peak-lower-submerged") {
      found = true;
      EXPECT_EQ(c.at("verdicts").at("physical").at("verdict"), "SUPPORTED") << c.dump();
      EXPECT_EQ(c.at("verdicts").at("paper_code").at("verdict"), "CONTRADICTED") << c.dump();
      EXPECT_NEAR(c.at("verdicts").at("physical").at("effect").get<double>(), -0.035, 1e-12);
      EXPECT_NEAR(c.at("verdicts").at("paper_code").at("effect").get<double>(), 0.02, 1e-12);
    }
  EXPECT_TRUE(found) << j.out;
}

// Each column is the check of that model's runs alone: the same verdicts, effects, p-values (Holm within
// the column) as a study holding only them. Pooled, each group would hold 6 runs with repeated seeds (Welch
// instead of paired t, other means): pairing by seed never crosses models.
TEST_F(ReportModels, EachColumnIsItsModelAloneAndPairingStaysWithinIt) {
  const json both = json::parse(run("check --json --db " + two_models().string()).out);
  const json physical =
      json::parse(run("check --json --db " + database("p.db", "two", design_runs(0.065)).string()).out);
  const json paper = json::parse(
      run("check --json --db " + database("c.db", "two", of_model(design_runs(0.12), "paper_code")).string())
          .out);
  EXPECT_EQ(both.at("per_model").at(0).at("claims"), physical.at("claims"));
  EXPECT_EQ(both.at("per_model").at(1).at("claims"), paper.at("claims"));
  EXPECT_EQ(both.at("per_model").at(1).at("summary"), paper.at("summary"));
  for (const auto& m : both.at("per_model"))
    for (const auto& c : m.at("claims")) {
      if (c.at("id") != "S2-ke-peak-lower-submerged") continue;
      EXPECT_NE(c.at("reason").get<std::string>().find("paired t, 3 seeds"), std::string::npos) << c.dump();
    }
}

TEST_F(ReportModels, ModelFlagRestrictsToOneModel) {
  const fs::path db = two_models();
  const fs::path paper = database("c.db", "two", of_model(design_runs(0.12), "paper_code"));
  const fs::path physical = database("p.db", "two", design_runs(0.065));
  const Result r = run("check --model paper_code --db " + db.string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, run("check --db " + paper.string()).out);
  const Result p = run("check --model physical --db " + db.string());
  EXPECT_EQ(p.exit_code, 0) << p.out;
  EXPECT_EQ(p.out, run("check --db " + physical.string()).out);
  EXPECT_EQ(run("report --format csv --model physical --db " + db.string()).out,
            run("report --format csv --db " + physical.string()).out);
}

TEST_F(ReportModels, UnknownModelIsBadInputNamingTheFlagAndTheModels) {
  const fs::path db = two_models();
  for (const char* command : {"check", "report"}) {
    const Result r = run(std::string(command) + " --model physcal --db " + db.string(), true);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find("--model physcal"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("physical, paper_code"), std::string::npos) << r.out;
  }
  // A one-model study: the other model is not in it.
  const Result one =
      run("check --model paper_code --db " + database("p.db", "two", design_runs()).string(), true);
  EXPECT_EQ(one.exit_code, 2) << one.out;
  EXPECT_NE(one.out.find("it holds: physical"), std::string::npos) << one.out;
}

// The report: a section per model (md, tex), a model column in the CSV; each model's numbers its own.
TEST_F(ReportModels, ReportHasASectionPerModel) {
  const fs::path db = two_models();
  const Result md = run("report --format md --db " + db.string());
  ASSERT_EQ(md.exit_code, 0) << md.out;
  const auto physical = md.out.find("## Model `physical`"), paper = md.out.find("## Model `paper_code`");
  ASSERT_NE(physical, std::string::npos) << md.out;
  ASSERT_NE(paper, std::string::npos) << md.out;
  EXPECT_LT(physical, paper);
  // The submerged KE peak: 0.065 ± 0.003 in physical's section, 0.12 ± 0.003 in paper_code's.
  const std::string physical_part = md.out.substr(physical, paper - physical),
                    paper_part = md.out.substr(paper);
  EXPECT_NE(physical_part.find("| 0.0650 ± 0.0030 (n=3) |"), std::string::npos) << physical_part;
  EXPECT_EQ(physical_part.find("| 0.1200 ± 0.0030 (n=3) |"), std::string::npos) << physical_part;
  EXPECT_NE(paper_part.find("| 0.1200 ± 0.0030 (n=3) |"), std::string::npos) << paper_part;
  EXPECT_EQ(paper_part.find("| 0.0650 ± 0.0030 (n=3) |"), std::string::npos) << paper_part;
  EXPECT_NE(physical_part.find("### Claims"), std::string::npos) << physical_part;
  EXPECT_NE(paper_part.find("**CONTRADICTED**"), std::string::npos) << paper_part;

  const Result csv = run("report --format csv --db " + db.string());
  ASSERT_EQ(csv.exit_code, 0);
  EXPECT_EQ(csv.out.rfind("study,model,table,volume_cm3,metric,", 0), 0u) << csv.out.substr(0, 200);
  EXPECT_NE(csv.out.find("\ntwo,physical,runout_energy,10000,ke_peak_norm,3,0.1,"), std::string::npos)
      << csv.out;
  EXPECT_NE(csv.out.find("\ntwo,paper_code,runout_energy,10000,ke_peak_norm,3,0.1,"), std::string::npos)
      << csv.out;

  const Result tex = run("report --format tex --db " + db.string());
  ASSERT_EQ(tex.exit_code, 0);
  EXPECT_NE(tex.out.find("\\section*{Model \\texttt{paper\\_code}}"), std::string::npos) << tex.out;
}

// The library: each run's model from its case_json (none: physical), the models in report order, and no
// aggregation over a study of two models (it would pool them).
TEST_F(ReportModels, RunsCarryTheirModelAndTwoModelsAreNeverPooled) {
  namespace report = runout::report;
  const runout::db::Connection c(two_models(), runout::db::OpenMode::readonly);
  const report::StudyData study = report::load_study(c, "two", commit_);
  EXPECT_EQ(study.models(), (std::vector<std::string>{"physical", "paper_code"}));
  for (const char* model : {"physical", "paper_code"}) {
    const report::StudyData one = study.of_model(model);
    EXPECT_EQ(one.runs.size(), 18u) << model;
    for (const auto& r : one.runs) EXPECT_EQ(r.model, model) << r.run_id;
    EXPECT_EQ(one.values("water", 10000, "ke_peak_norm").size(), 3u) << model;
  }
  const report::ClaimSet claims = report::load_claims(fs::path(RUNOUT_SOURCE_DIR) / "report" / "claims.json");
  EXPECT_THROW(report::evaluate_claims(claims, study), std::invalid_argument);
  EXPECT_THROW(report::build_tables(study), std::invalid_argument);
  const auto by_model = report::evaluate_claims_by_model(claims, study);
  ASSERT_EQ(by_model.size(), 2u);
  EXPECT_EQ(by_model[0].model, "physical");
  EXPECT_EQ(report::check_exit_code(by_model[0].results), 0);
  EXPECT_EQ(report::check_exit_code(by_model[1].results), 3);
  EXPECT_EQ(report::check_exit_code(by_model), 3);
}

// With several models, `report --out DIR` draws each model's figures in DIR/model-NAME/ (figures.py
// --model), the tables in DIR as one document.
TEST_F(ReportModels, FiguresPerModelInTheirOwnDirectory) {
  std::string why;
  if (runout::report::find_python_with_matplotlib(why).empty()) GTEST_SKIP() << why;
  const fs::path out = dir_ / "report";
  const Result r = run("report --db " + two_models().string() + " --out " + out.string(), true);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* file : {"report.md", "report.csv", "report.tex"})
    EXPECT_TRUE(fs::is_regular_file(out / file));
  for (const char* model : {"model-physical", "model-paper_code"})
    for (const char* figure : {"fig3b_runout_final.png", "fig_table1_aoa.png"})
      EXPECT_GT(fs::file_size(out / model / figure), 1000u) << model << "/" << figure << "\n" << r.out;
  EXPECT_FALSE(fs::exists(out / "fig3b_runout_final.png")) << "no pooled figure";
}

}  // namespace
