// What the report knows of a study: its runs as the results database holds them (db/SCHEMA.md), with the
// numeric metrics of each finished run and the metrics the report derives from the run's series. Read from
// the database only (never from run directories), through a read-only connection.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "db/sqlite.hpp"

namespace runout::report {

/// Fluid labels of the database contract: "none" is a dry run, "water" a submerged one.
inline constexpr const char* kDryFluid = "none";
inline constexpr const char* kSubmergedFluid = "water";

/// The case's `model` (docs/CASE.md "Model presets"). A resolved case leaves "physical", the default, out
/// (case_json has no `model`): such a run is physical.
inline constexpr const char* kPhysicalModel = "physical";
inline constexpr const char* kPaperCodeModel = "paper_code";

/// Metrics the report computes from a run's series (report/claims.json "derived_metrics").
inline constexpr const char* kRunoutRateInitiation = "runout_rate_0_3tau_c";
inline constexpr const char* kKeMeanInitiation = "ke_norm_mean_0_3tau_c";
/// End of the initiation stage, in tau_c (the paper: "initiation (t < 3 tau_c)").
inline constexpr double kInitiationEndTauC = 3.0;

/// Why a recorded value is left out. A run that stopped at t_end before settling (stop_reason "t_end") has
/// no final deposit: its final values are those of a moving flow (kNotSettled). One that also stopped before
/// the angle-of-attack time measured the angle on that last moving state (aoa_from_final_state = 1 without
/// settling): no angle at 3 tau_c (kNotReached). docs/METRICS.md.
inline constexpr const char* kNotSettled = "not settled";
inline constexpr const char* kNotReached = "not reached";

/// The metrics that need a settled deposit: the final front and height, and the KE areas (which count
/// KE = 0 only after a settled stop).
inline const std::vector<std::string>& final_state_metrics() {
  static const std::vector<std::string> names = {"L_f",         "H_f",           "runout_norm",
                                                 "height_norm", "ke_total_norm", "ke_total_norm_buoyant"};
  return names;
}
/// The metrics taken at the angle-of-attack time (measure.aoa_time_tau_c, the paper's 3 tau_c).
inline const std::vector<std::string>& aoa_time_metrics() {
  static const std::vector<std::string> names = {"aoa_min_deg", "aoa_max_deg"};
  return names;
}

struct RunRecord {
  std::string run_id;
  std::string status;  // pending | running | done | failed | not_available
  std::optional<std::string> code_commit;
  std::optional<double> volume_cm3;
  std::optional<std::string> fluid;
  std::optional<long long> seed;
  std::optional<double> aspect_ratio;
  std::optional<double> grain_scale;
  std::string model = kPhysicalModel;     // the resolved case's `model`
  std::map<std::string, double> metrics;  // numeric metrics of a done run (stored and derived)
  bool stale = false;                     // done by another code commit than the current one
  /// Metrics the run recorded but the report leaves out, with why (kNotSettled, kNotReached): not in
  /// `metrics`, so no mean, table cell or claim uses them.
  std::map<std::string, std::string> withheld;

  bool done() const { return status == "done"; }
  /// A value of `name` this run contributes: done, and the metric present.
  std::optional<double> metric(const std::string& name) const;
};

struct StudyData {
  std::string name;
  std::string description;
  std::string current_commit;           // this build's commit ("" = unknown)
  std::string current_simulation_code;  // this build's simulation-code fingerprint (db::is_stale)
  std::vector<RunRecord> runs;

  /// Distinct models of the study's runs: physical first, then paper_code, then any other by name.
  std::vector<std::string> models() const;
  /// The study restricted to the runs of `model`: every aggregation below (values, runs_of, the dry twin a
  /// submerged run is paired with by seed) then takes runs of that one model, never a pool of two.
  StudyData of_model(const std::string& model) const;

  /// Distinct volumes of the study's runs (any status), ascending.
  std::vector<double> volumes() const;
  /// Values of `metric` of the done runs of `fluid` at `volume`.
  std::vector<double> values(const std::string& fluid, double volume, const std::string& metric) const;
  /// Runs of `fluid` at `volume`, any status.
  std::vector<const RunRecord*> runs_of(const std::string& fluid, double volume) const;
  /// True when some done run has `metric`.
  bool has_metric(const std::string& metric) const;
  /// Done runs of `fluid` at `volume` whose `metric` is withheld, and the reason of the first.
  std::size_t withheld(const std::string& fluid, double volume, const std::string& metric,
                       std::string* why = nullptr) const;
};

/// Derived initiation-stage metrics of one run from its series (t in tau_c, ascending):
/// runout_rate_0_3tau_c = runout_norm(3) / 3 and ke_norm_mean_0_3tau_c = (1/3) int_0^3 ke_norm dt.
/// A series ending before t = 3 gives a value only when the run settled (`settled`): run-out then keeps its
/// last value and KE is 0 after the stop (docs/METRICS.md); otherwise nullopt.
std::optional<double> runout_rate_initiation(const std::vector<double>& t, const std::vector<double>& runout,
                                             bool settled);
std::optional<double> ke_mean_initiation(const std::vector<double>& t, const std::vector<double>& ke,
                                         bool settled);

/// Names of the studies in the database, sorted.
std::vector<std::string> list_studies(const db::Connection& connection);
/// The study's runs, metrics and derived metrics; throws std::invalid_argument for an unknown study.
/// Stale runs are those db::is_stale calls stale against this build's commit and simulation-code fingerprint.
StudyData load_study(const db::Connection& connection, const std::string& study,
                     const std::string& current_commit, const std::string& current_simulation_code = "");

}  // namespace runout::report
