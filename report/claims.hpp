// The paper's claims as one versioned file (report/claims.json, fixed before results are seen) and their
// evaluation on a study, with the numbers that decided each verdict (README.md "How claims are judged").
// Version 3 (claims.json): one-sided tests at one level alpha for every rule (report/verdicts.hpp),
// verdicts SUPPORTED / CONTRADICTED / INCONCLUSIVE / N/A, each with the effect, its (1 - 2 alpha) interval,
// the raw and Holm-adjusted p-values and the minimum detectable effect:
//   difference  - submerged - dry at each volume: paired t on per-seed differences, else Welch t;
//   ratio_range - log(submerged) - log(dry): interval inside [log low, log high] at each volume;
//   threshold   - a group's seed mean beyond `value` at each volume, one-sample t;
//   trend       - OLS slope of the seed means per volume, one-sided t, n_volumes - 2 dof;
//   ratio_trend - the same on the per-volume submerged/dry ratios of seed means;
//   constant    - TOST: the relative change over the volumes equivalent to 0 within +/- the margin.
// Versions 1 and 2 (claims_v1.json, claims_v2.json) are judged as they were: PASS / FAIL / N/A against
// se_factor standard errors and two-sided trend intervals.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "report/study_data.hpp"
#include "report/verdicts.hpp"

namespace runout::report {

/// "PASS", "FAIL", "N/A", "SUPPORTED", "CONTRADICTED", "INCONCLUSIVE".
const char* verdict_name(Verdict v);

enum class Rule { difference, ratio_range, threshold, trend, ratio_trend, constant };
const char* rule_name(Rule r);

enum class Group { dry, submerged };

struct Claim {
  std::string id, section, quote, note;
  Rule rule = Rule::difference;
  std::string metric;
  Group group = Group::dry;  // trend, constant, threshold
  int sign = +1;            // difference: sign of submerged - dry; trends: of the slope; threshold: + for '>'
  bool fit_on_runs = true;  // trend, constant: every run a point (true) or one seed mean per volume
  std::optional<std::vector<double>> volumes;  // nullopt: every volume of the study
  double low = 0.0, high = 0.0;                // ratio_range
  double value = 0.0;                          // threshold
};

struct ClaimRules {
  // Versions 1 and 2.
  double se_factor = 1.0;
  double confidence = 0.95;
  // Version 3: one-sided level of every claim, power of the minimum detectable effect, and the sampling
  // step of quantised metrics (metric -> resolution; their seed sd is floored at resolution / sqrt(12)).
  double alpha = 0.05;
  double power = 0.80;
  std::map<std::string, double> resolution;
  // All versions.
  int min_seeds = 2;
  int trend_min_volumes = 3;
  double constant_max_rel_change = 0.10;
  std::string dry_fluid = kDryFluid, submerged_fluid = kSubmergedFluid;
};

struct ClaimSet {
  int version = 0;
  std::string source;
  ClaimRules rules;
  std::vector<Claim> claims;
};

/// A claims file that cannot be used; what() names the file, the JSON path and the value.
class ClaimsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

ClaimSet parse_claims(const nlohmann::json& document, const std::string& origin);
ClaimSet load_claims(const std::filesystem::path& path);
/// The newest claims version, and the file of a version in `report_dir` (3: claims.json; 1, 2:
/// claims_v1.json, claims_v2.json); ClaimsError naming the version for any other.
inline constexpr int kLatestClaimsVersion = 3;
std::filesystem::path claims_file(const std::filesystem::path& report_dir, int version);

struct ClaimResult {
  int claims_version = 0;  // of the file that judged it: 1-2 PASS/FAIL/N/A, 3 the three-way verdicts
  std::string id, section, quote, metric;
  Rule rule = Rule::difference;
  Verdict verdict = Verdict::not_available;
  std::string reason;      // one line: the numbers that decided it (or why it could not be judged)
  nlohmann::json numbers;  // the same numbers, machine-readable
  // Version 3: the deciding test (for a per-volume claim, the deciding volume's); NaN for versions 1-2 and
  // N/A. `effect_name` says what the effect is ("submerged - dry at V=10,000", "slope per 10,000 cm3").
  std::string effect_name, method;
  double effect = kNaN, ci_low = kNaN, ci_high = kNaN;
  double p_value = kNaN, p_holm = kNaN;  // one-sided p of the claim; Holm over the evaluated claims
  double mde = kNaN;                     // minimum detectable effect, on the test's scale
  std::string mde_scale;                 // "" (the effect's) or "log ratio"
};

/// The claims on a study of one model; std::invalid_argument for a study whose runs have several models
/// (their runs must not be pooled: evaluate_claims_by_model).
std::vector<ClaimResult> evaluate_claims(const ClaimSet& claims, const StudyData& study);

/// The verdicts of one model's runs (StudyData::of_model): Holm over that model's evaluated claims.
struct ModelVerdicts {
  std::string model;
  std::vector<ClaimResult> results;
};
/// One evaluate_claims per model of the study, in StudyData::models() order (physical first).
std::vector<ModelVerdicts> evaluate_claims_by_model(const ClaimSet& claims, const StudyData& study);

/// Versions 1-2: 0 when every evaluable claim passes (N/A allowed), 3 when any fails.
/// Version 3: 0 when no claim is CONTRADICTED (SUPPORTED, INCONCLUSIVE and N/A allowed), 3 when any is.
int check_exit_code(const std::vector<ClaimResult>& results);
/// Several models: 3 when any model's column has a FAIL or CONTRADICTED claim, else 0.
int check_exit_code(const std::vector<ModelVerdicts>& by_model);
/// Version 3's verdict cells: "-0.031 [-0.040, -0.022]", "0.0040" / "<1e-4", "0.012 (log ratio)"; "" for NaN.
std::string claim_effect_cell(const ClaimResult& r);
std::string claim_p_cell(double p);
std::string claim_mde_cell(const ClaimResult& r);
/// The paragraph explaining version 3's verdicts (printed by check and in the report).
const char* verdicts_explained();
/// Plain text, one block per claim, and a summary line (version 3: a table with effect, interval, p raw,
/// p Holm and MDE, and the paragraph explaining the verdicts).
std::string render_claims_text(const ClaimSet& claims, const StudyData& study,
                               const std::vector<ClaimResult>& results);
nlohmann::json claims_to_json(const ClaimSet& claims, const StudyData& study,
                              const std::vector<ClaimResult>& results);
/// Several models side by side: one verdict column per model (its verdict, effect and interval as the
/// one-model table gives them), the details of each below, one summary line per model. With one model,
/// exactly render_claims_text / claims_to_json of that model.
std::string render_claims_text(const ClaimSet& claims, const StudyData& study,
                               const std::vector<ModelVerdicts>& by_model);
nlohmann::json claims_to_json(const ClaimSet& claims, const StudyData& study,
                              const std::vector<ModelVerdicts>& by_model);

}  // namespace runout::report
