// The per-volume tables of a study: dry and submerged side by side (mean and spread over seeds, n) with the
// submerged/dry ratio, laid out as the paper's Figures 3b, 4b and Table 1, with the paper's values beside
// ours. One model, three renderers (Markdown, CSV, LaTeX).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "report/claims.hpp"
#include "report/format.hpp"
#include "report/statistics.hpp"
#include "report/study_data.hpp"

namespace runout::report {

/// What the paper says of one quantity at one volume (text as printed: "39.5", "~1", "0.60-0.70").
struct PaperValues {
  std::string dry, submerged, ratio;
};

struct QuantityRow {
  double volume_cm3 = 0.0;
  std::string metric;
  Summary dry, submerged;
  Estimate ratio;                                        // submerged / dry of the seed means
  std::size_t dry_stale = 0, submerged_stale = 0;        // stale runs among those contributing
  std::size_t dry_withheld = 0, submerged_withheld = 0;  // done runs whose value is left out (not settled...)
  std::string withheld_why;                              // kNotSettled or kNotReached
  PaperValues paper;
};

struct TableSection {
  std::string title;  // e.g. "Angle of attack at 3 tau_c (Table 1)"
  std::string paper_source;
  std::vector<QuantityRow> rows;
};

/// Per volume, how many runs of each fluid are in each status ("3 done", "3 not_available").
struct RunCounts {
  double volume_cm3 = 0.0;
  std::string dry, submerged;
};

struct ReportTables {
  std::string study, description, current_commit;
  std::vector<TableSection> sections;
  std::vector<RunCounts> runs;
  std::vector<std::string> notes;  // stale runs, unavailable runs, mixed designs
};

/// The quantities of each section, in order (metric names of docs/METRICS.md and the derived ones).
std::vector<std::string> table_metrics_energy_runout();
std::vector<std::string> table_metrics_angle_of_attack();
/// The paper's values of `metric` at `volume_cm3` (empty strings where the paper gives none).
PaperValues paper_values(const std::string& metric, double volume_cm3);

/// The tables of a study of one model; std::invalid_argument for a study whose runs have several models
/// (build each model's: StudyData::of_model).
ReportTables build_tables(const StudyData& study);

/// One model's tables and verdicts, for a study that varies `model`.
struct ModelReport {
  std::string model;
  ReportTables tables;
  std::vector<ClaimResult> claims;
};

/// Renderers. `claims` (may be empty) are appended as a verdict table to md and tex; csv holds the
/// quantities only, one row per (volume, quantity), full precision, empty cells where nothing was measured.
std::string render_markdown(const ReportTables& tables, const std::vector<ClaimResult>& claims);
std::string render_csv(const ReportTables& tables);
std::string render_tex(const ReportTables& tables, const std::vector<ClaimResult>& claims);
/// Several models: a section per model (md, tex: "Model `physical`", then paper_code), a `model` column
/// after `study` in the CSV. One model: exactly the renderers above.
std::string render_markdown(const std::vector<ModelReport>& models);
std::string render_csv(const std::vector<ModelReport>& models);
std::string render_tex(const std::vector<ModelReport>& models);

}  // namespace runout::report
