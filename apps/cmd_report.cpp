// `runout report|check`: the paper's tables, figures and claims from a results database (report/README.md).
// Both read the database only, through a read-only connection; neither needs MPI.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "db/sqlite.hpp"
#include "report/claims.hpp"
#include "report/output.hpp"
#include "report/study_data.hpp"
#include "report/tables.hpp"
#include "runout_git_version.hpp"  // RUNOUT_GIT_COMMIT: runs done by another commit are stale

#ifndef RUNOUT_SOURCE_DIR
#define RUNOUT_SOURCE_DIR "."
#endif

namespace runout::cli {

namespace {

namespace fs = std::filesystem;

/// Options shared by report and check.
struct Source {
  std::string database;
  std::string study;
  std::string claims = std::string(RUNOUT_SOURCE_DIR) + "/report/claims.json";
  std::string model;  // --model: one model of the study ("" = every model, side by side)
};

void add_source_options(CLI::App& app, Source& s) {
  app.add_option("--db", s.database, "results database (SQLite, db/SCHEMA.md)")->required();
  app.add_option("--study", s.study, "study name (default: the only study in the database)");
  app.add_option("--claims", s.claims, "claims file (default: report/claims.json of the source tree)")
      ->capture_default_str();
  app.add_option("--model", s.model,
                 "only the runs of this model (physical, paper_code; default: every model of the study, side "
                 "by side, never pooled)");
}

/// A failure that is the user's input (exit 2), as opposed to one of the machinery (exit 1).
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string current_commit() {
  const std::string c = RUNOUT_GIT_COMMIT;
  return c == "unknown" ? "" : c;
}

/// Opens the database read-only and loads the study; BadInput for a missing file, a file that is not a
/// runout database and an unknown or ambiguous study.
report::StudyData load(const Source& s) {
  std::error_code ec;
  if (!fs::is_regular_file(s.database, ec)) throw BadInput("--db " + s.database + ": no such database file");
  std::unique_ptr<db::Connection> connection;
  std::vector<std::string> studies;
  try {
    connection = std::make_unique<db::Connection>(s.database, db::OpenMode::readonly);
    studies = report::list_studies(*connection);
  } catch (const db::DbError& e) {
    throw BadInput(std::string("--db ") + s.database + ": not a usable runout results database: " + e.what());
  }
  std::string names;
  for (const auto& n : studies) names += (names.empty() ? "" : ", ") + n;
  std::string study = s.study;
  if (study.empty()) {
    if (studies.empty()) throw BadInput("--db " + s.database + ": the database holds no study");
    if (studies.size() > 1)
      throw BadInput("--study is needed: the database holds " + std::to_string(studies.size()) +
                     " studies: " + names);
    study = studies.front();
  } else if (std::find(studies.begin(), studies.end(), study) == studies.end()) {
    throw BadInput("--study " + study + ": no such study in " + s.database +
                   " (it holds: " + (names.empty() ? "none" : names) + ")");
  }
  report::StudyData data = report::load_study(*connection, study, current_commit(), RUNOUT_SIMULATION_CODE);
  if (s.model.empty()) return data;
  const std::vector<std::string> models = data.models();
  if (std::find(models.begin(), models.end(), s.model) == models.end()) {
    std::string held;
    for (const auto& m : models) held += (held.empty() ? "" : ", ") + m;
    throw BadInput("--model " + s.model + ": no run of study " + study +
                   " has this model (it holds: " + (held.empty() ? "no runs" : held) + ")");
  }
  return data.of_model(s.model);
}

/// The study's models in report order; a study with no run counts as one model (its output as before).
std::vector<std::string> models_of(const report::StudyData& study) {
  std::vector<std::string> models = study.models();
  if (models.empty()) models.emplace_back(report::kPhysicalModel);
  return models;
}

/// The verdicts per model: one model judges the study as it is (as before models existed).
std::vector<report::ModelVerdicts> verdicts_by_model(const report::ClaimSet& claims,
                                                     const report::StudyData& study) {
  const std::vector<std::string> models = models_of(study);
  if (models.size() == 1) return {{models.front(), report::evaluate_claims(claims, study)}};
  return report::evaluate_claims_by_model(claims, study);
}

report::ClaimSet claims_of(const Source& s) {
  try {
    return report::load_claims(s.claims);
  } catch (const report::ClaimsError& e) {
    throw BadInput(std::string("--claims: ") + e.what());
  }
}

/// Runs `body`, mapping failures to the exit codes of commands.hpp.
template <typename Body>
int guarded(const char* command, Body body) {
  try {
    return body();
  } catch (const BadInput& e) {
    std::cerr << "runout " << command << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "runout " << command << ": failed: " << e.what() << "\n";
    return kExitFailed;
  }
}

struct ReportOptions {
  Source source;
  std::string format = "md";
  std::string out_dir;
  bool no_figures = false;
};

int run_report(const ReportOptions& o) {
  const report::StudyData study = load(o.source);
  const report::ClaimSet claims = claims_of(o.source);
  const bool one_model = models_of(study).size() == 1;
  std::vector<report::ModelReport> models;
  for (auto& v : verdicts_by_model(claims, study))
    models.push_back(
        {v.model, report::build_tables(one_model ? study : study.of_model(v.model)), std::move(v.results)});
  const auto render = [&](const std::string& format) {
    if (format == "csv") return report::render_csv(models);
    if (format == "tex") return report::render_tex(models);
    return report::render_markdown(models);
  };
  if (o.out_dir.empty()) {
    std::cout << render(o.format);
    return kExitOk;
  }
  const fs::path out(o.out_dir);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw BadInput("--out " + o.out_dir + ": exists and is not a directory");
  fs::create_directories(out, ec);
  if (ec) throw BadInput("--out " + o.out_dir + ": cannot be created: " + ec.message());
  for (const char* format : {"md", "csv", "tex"}) {
    report::write_file_atomically(out / (std::string("report.") + format), render(format));
    std::cout << "runout report: wrote " << (out / (std::string("report.") + format)).string() << "\n";
  }
  if (o.no_figures) return kExitOk;
  std::cout.flush();  // our lines before the child's
  // One model: the figures in DIR, as before (with --model, of that model's runs). Several: each model's
  // in DIR/model-NAME/.
  const fs::path script = fs::path(RUNOUT_SOURCE_DIR) / "report" / "figures.py";
  report::FigureOutcome figures;
  if (models.size() == 1) {
    figures = report::make_figures(script, o.source.database, study.name, out, o.source.model);
  } else {
    for (const auto& m : models) {
      figures =
          report::make_figures(script, o.source.database, study.name, out / ("model-" + m.model), m.model);
      if (figures.state != report::FigureOutcome::State::written) break;
    }
  }
  switch (figures.state) {
    case report::FigureOutcome::State::written:
      return kExitOk;
    case report::FigureOutcome::State::unavailable:
      std::cerr << "runout report: " << figures.message << " (the tables are written)\n";
      return kExitOk;
    case report::FigureOutcome::State::failed:
      std::cerr << "runout report: " << figures.message << " (the tables are written)\n";
      return kExitFailed;
  }
  return kExitFailed;
}

struct CheckOptions {
  Source source;
  bool json = false;
  int claims_version = report::kLatestClaimsVersion;
};

/// The claims of `check`: --claims FILE as given, else report/claims*.json of --claims-version.
report::ClaimSet check_claims(const CheckOptions& o, bool claims_given, bool version_given) {
  if (claims_given && version_given)
    throw BadInput("--claims and --claims-version: give one (a file carries its own version)");
  if (claims_given) return claims_of(o.source);
  Source s = o.source;
  try {
    s.claims = report::claims_file(fs::path(RUNOUT_SOURCE_DIR) / "report", o.claims_version).string();
  } catch (const report::ClaimsError& e) {
    throw BadInput(std::string("--claims-version ") + std::to_string(o.claims_version) + ": " + e.what());
  }
  report::ClaimSet claims = claims_of(s);
  if (claims.version != o.claims_version)
    throw BadInput("--claims-version " + std::to_string(o.claims_version) + ": " + s.claims +
                   " holds version " + std::to_string(claims.version));
  return claims;
}

int run_check(const CheckOptions& o, bool claims_given, bool version_given) {
  const report::StudyData study = load(o.source);
  const report::ClaimSet claims = check_claims(o, claims_given, version_given);
  const auto by_model = verdicts_by_model(claims, study);
  if (o.json)
    std::cout << report::claims_to_json(claims, study, by_model).dump(2) << "\n";
  else
    std::cout << report::render_claims_text(claims, study, by_model);
  return report::check_exit_code(by_model) == 0 ? kExitOk : kExitCheckFailed;
}

}  // namespace

std::vector<Command> add_report_commands(CLI::App& app) {
  auto report_options = std::make_shared<ReportOptions>();
  auto* report = app.add_subcommand(
      "report",
      "The paper's tables of a study (per volume, dry and submerged side by side, with the paper's values): "
      "printed in --format, or with --out DIR written as report.md, report.csv, report.tex and PNG figures. "
      "A "
      "study that varies `model`: a section per model (a model column in the CSV, figures in "
      "DIR/model-NAME/)");
  add_source_options(*report, report_options->source);
  report->add_option("--format", report_options->format, "md | csv | tex (stdout)")
      ->check(CLI::IsMember({"md", "csv", "tex"}))
      ->capture_default_str();
  report->add_option("--out", report_options->out_dir,
                     "directory for report.md/.csv/.tex and the figures (created if absent)");
  report->add_flag("--no-figures", report_options->no_figures, "with --out: tables only");

  auto check_options = std::make_shared<CheckOptions>();
  auto* check = app.add_subcommand(
      "check",
      "Each of the paper's claims (report/claims.json) on a study: SUPPORTED / CONTRADICTED / INCONCLUSIVE / "
      "N/A (version 3; versions 1-2: PASS / FAIL / N/A) with the effect, its interval, p raw and Holm and "
      "the "
      "minimum detectable effect. A study that varies `model` gets one verdict column per model (physical, "
      "then paper_code), each judged on that model's runs alone; --model NAME checks one. Exit 0 when no "
      "claim is CONTRADICTED (FAIL) in any model's column, 3 when one is, 2 for bad input");
  add_source_options(*check, check_options->source);
  check->add_flag("--json", check_options->json, "one JSON object");
  auto* claims_version =
      check
          ->add_option("--claims-version", check_options->claims_version,
                       "judge by report/claims.json version N (3; 1 and 2: claims_v1.json, claims_v2.json, "
                       "the PASS/FAIL rules of their time)")
          ->capture_default_str();
  auto* claims_file = check->get_option("--claims");

  return {Command{report,
                  [report_options] { return guarded("report", [&] { return run_report(*report_options); }); },
                  false},
          Command{check,
                  [check_options, claims_file, claims_version] {
                    return guarded("check", [&] {
                      return run_check(*check_options, claims_file->count() > 0, claims_version->count() > 0);
                    });
                  },
                  false}};
}

}  // namespace runout::cli
