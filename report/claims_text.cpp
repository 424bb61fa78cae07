// The check's verdicts as text (`runout check`) and as JSON (`check --json`, the report's claims table).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "report/claims.hpp"
#include "report/format.hpp"

namespace runout::report {

using nlohmann::json;

int check_exit_code(const std::vector<ClaimResult>& results) {
  const bool any_fail = std::any_of(results.begin(), results.end(), [](const ClaimResult& r) {
    return r.verdict == Verdict::fail || r.verdict == Verdict::contradicted;
  });
  return any_fail ? 3 : 0;
}

int check_exit_code(const std::vector<ModelVerdicts>& by_model) {
  for (const auto& m : by_model)
    if (check_exit_code(m.results) != 0) return 3;
  return 0;
}

const char* verdicts_explained() {
  return "How to read the verdicts (claims.json version 3): every claim is one one-sided test at level alpha "
         "= 0.05. "
         "SUPPORTED: the data support the paper's statement at that level (p < 0.05: for a difference, "
         "threshold or "
         "trend the 90 % interval excludes the opposite side; for a ratio range or 'roughly constant' the "
         "whole "
         "90 % interval lies inside the range or the margin). CONTRADICTED: the data exclude the statement "
         "at the "
         "same level (significant in the opposite direction, or the 90 % interval wholly outside the range "
         "or the "
         "margin). INCONCLUSIVE: neither; the data are compatible with the statement and with its negation. "
         "That "
         "is a failure to show, not a contradiction: the MDE is the true effect (beyond the claim's "
         "boundary) that "
         "these seeds would detect with 80 % power. N/A: the claim cannot be judged (fewer than min_seeds "
         "values in "
         "a group, too few volumes, no spread, or the metric absent). A claim 'at every volume' is SUPPORTED "
         "only "
         "when every volume supports it and CONTRADICTED when any volume contradicts it (intersection-union; "
         "its p "
         "is the largest per-volume p). Verdicts are per claim; p Holm adjusts the p-values over the family "
         "of "
         "evaluated claims: a SUPPORTED claim whose p Holm is below 0.05 holds family-wise too.";
}

namespace {
std::array<int, 6> tally(const std::vector<ClaimResult>& results) {
  std::array<int, 6> n{0, 0, 0, 0, 0, 0};
  for (const auto& r : results) ++n[static_cast<int>(r.verdict)];
  return n;
}

bool judged_as_v3(const ClaimSet& claims) { return claims.version >= 3; }

/// 0.05 -> "0.05", 90 -> "90" (levels and percentages as written in claims.json).
std::string plain(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string legacy_text(const ClaimSet& claims, const StudyData& study,
                        const std::vector<ClaimResult>& results) {
  std::ostringstream out;
  out << "Claims of the paper (report/claims.json version " << claims.version << ") on study \"" << study.name
      << "\":\n";
  for (const auto& r : results) {
    out << "  " << verdict_name(r.verdict) << (r.verdict == Verdict::not_available ? "  " : " ") << r.id
        << " [" << rule_name(r.rule) << " of " << r.metric << "; " << r.section << "]\n"
        << "       " << r.reason << "\n";
  }
  const auto n = tally(results);
  out << "check: " << n[0] << " PASS, " << n[1] << " FAIL, " << n[2] << " N/A of " << results.size()
      << " claims\n";
  return out.str();
}

std::size_t holm_supported(const std::vector<ClaimResult>& results, double alpha) {
  return static_cast<std::size_t>(std::count_if(results.begin(), results.end(), [&](const ClaimResult& r) {
    return r.verdict == Verdict::supported && r.p_holm < alpha;
  }));
}
std::size_t evaluated(const std::vector<ClaimResult>& results) {
  return static_cast<std::size_t>(std::count_if(results.begin(), results.end(),
                                                [](const ClaimResult& r) { return !std::isnan(r.p_value); }));
}
}  // namespace

std::string claim_effect_cell(const ClaimResult& r) {
  if (std::isnan(r.effect)) return "";
  return format_number(r.effect) + " [" + format_number(r.ci_low) + ", " + format_number(r.ci_high) + "]";
}

std::string claim_p_cell(double p) {
  if (std::isnan(p)) return "";
  if (p < 1e-4) return "<1e-4";
  return format_number(p, 2);
}

std::string claim_mde_cell(const ClaimResult& r) {
  if (std::isnan(r.mde)) return "";
  return format_number(r.mde, 2) + (r.mde_scale.empty() ? "" : " (" + r.mde_scale + ")");
}

std::string render_claims_text(const ClaimSet& claims, const StudyData& study,
                               const std::vector<ClaimResult>& results) {
  if (!judged_as_v3(claims)) return legacy_text(claims, study, results);
  std::ostringstream out;
  const double a = claims.rules.alpha;
  out << "Claims of the paper (report/claims.json version " << claims.version << ") on study \"" << study.name
      << "\": one-sided level alpha = " << plain(a) << " for every claim; interval = the "
      << plain(100.0 * (1.0 - 2.0 * a)) << " % two-sided interval (the two one-sided "
      << plain(100.0 * (1.0 - a)) << " % bounds); p Holm over the " << evaluated(results)
      << " evaluated claims; MDE = minimum detectable effect at " << plain(100.0 * claims.rules.power)
      << " % power; min_seeds " << claims.rules.min_seeds << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "  %-12s  %-40s  %-32s  %-7s  %-7s  %s\n", "verdict", "claim",
                "effect [interval]", "p raw", "p Holm", "MDE");
  out << line;
  for (const auto& r : results) {
    std::snprintf(line, sizeof line, "  %-12s  %-40s  %-32s  %-7s  %-7s  %s\n", verdict_name(r.verdict),
                  r.id.c_str(), claim_effect_cell(r).c_str(), claim_p_cell(r.p_value).c_str(),
                  claim_p_cell(r.p_holm).c_str(), claim_mde_cell(r).c_str());
    out << line;
    out << "                [" << rule_name(r.rule) << " of " << r.metric << "; " << r.section << "]"
        << (r.effect_name.empty() ? "" : " effect: " + r.effect_name + "; " + r.method) << "\n"
        << "                " << r.reason << "\n";
  }
  const auto n = tally(results);
  out << "check: " << n[3] << " SUPPORTED, " << n[4] << " CONTRADICTED, " << n[5] << " INCONCLUSIVE, " << n[2]
      << " N/A of " << results.size() << " claims; " << holm_supported(results, a)
      << " of the SUPPORTED also hold family-wise (p Holm < " << plain(a) << ")\n"
      << verdicts_explained() << "\n";
  return out.str();
}

json claims_to_json(const ClaimSet& claims, const StudyData& study, const std::vector<ClaimResult>& results) {
  const bool v3 = judged_as_v3(claims);
  const auto num = [](double x) { return std::isnan(x) ? json(nullptr) : json(x); };
  json list = json::array();
  for (const auto& r : results) {
    json item = {{"id", r.id},         {"section", r.section},
                 {"quote", r.quote},   {"rule", rule_name(r.rule)},
                 {"metric", r.metric}, {"verdict", verdict_name(r.verdict)},
                 {"reason", r.reason}, {"numbers", r.numbers}};
    if (v3) {
      item["effect_name"] = r.effect_name;
      item["method"] = r.method;
      item["effect"] = num(r.effect);
      item["interval"] = {num(r.ci_low), num(r.ci_high)};
      item["p_value"] = num(r.p_value);
      item["p_holm"] = num(r.p_holm);
      item["mde"] = num(r.mde);
      item["mde_scale"] = r.mde_scale.empty() ? "effect" : r.mde_scale;
    }
    list.push_back(item);
  }
  const auto n = tally(results);
  if (!v3)
    return {{"study", study.name},
            {"claims_version", claims.version},
            {"rules",
             {{"se_factor", claims.rules.se_factor},
              {"min_seeds", claims.rules.min_seeds},
              {"confidence", claims.rules.confidence},
              {"trend_min_volumes", claims.rules.trend_min_volumes},
              {"constant_max_rel_change", claims.rules.constant_max_rel_change}}},
            {"claims", list},
            {"summary", {{"pass", n[0]}, {"fail", n[1]}, {"not_available", n[2]}}},
            {"exit_code", check_exit_code(results)}};
  return {{"study", study.name},
          {"claims_version", claims.version},
          {"rules",
           {{"alpha_one_sided", claims.rules.alpha},
            {"interval_coverage", 1.0 - 2.0 * claims.rules.alpha},
            {"power", claims.rules.power},
            {"min_seeds", claims.rules.min_seeds},
            {"trend_min_volumes", claims.rules.trend_min_volumes},
            {"constant_max_rel_change", claims.rules.constant_max_rel_change},
            {"resolution", claims.rules.resolution}}},
          {"claims", list},
          {"summary",
           {{"supported", n[3]},
            {"contradicted", n[4]},
            {"inconclusive", n[5]},
            {"not_available", n[2]},
            {"evaluated", evaluated(results)},
            {"supported_holm", holm_supported(results, claims.rules.alpha)}}},
          {"exit_code", check_exit_code(results)}};
}

// ---------------------------------------------------------------------------------------------------------
// Several models side by side (issue 16): each column is the one-model check of that model's runs alone.

namespace {

std::string model_list(const std::vector<ModelVerdicts>& by_model) {
  std::string s;
  for (const auto& m : by_model) s += (s.empty() ? "" : ", ") + m.model;
  return s;
}

/// One model's summary line, as the one-model check ends.
std::string summary_line(const ClaimSet& claims, const std::vector<ClaimResult>& results) {
  const auto n = tally(results);
  std::ostringstream out;
  if (!judged_as_v3(claims))
    out << n[0] << " PASS, " << n[1] << " FAIL, " << n[2] << " N/A of " << results.size() << " claims";
  else
    out << n[3] << " SUPPORTED, " << n[4] << " CONTRADICTED, " << n[5] << " INCONCLUSIVE, " << n[2]
        << " N/A of " << results.size() << " claims; " << holm_supported(results, claims.rules.alpha)
        << " of the SUPPORTED also hold family-wise (p Holm < " << plain(claims.rules.alpha) << ", over its "
        << evaluated(results) << " evaluated)";
  return out.str();
}

}  // namespace

std::string render_claims_text(const ClaimSet& claims, const StudyData& study,
                               const std::vector<ModelVerdicts>& by_model) {
  if (by_model.size() == 1) return render_claims_text(claims, study, by_model.front().results);
  std::ostringstream out;
  const bool v3 = judged_as_v3(claims);
  const double a = claims.rules.alpha;
  out << "Claims of the paper (report/claims.json version " << claims.version << ") on study \"" << study.name
      << "\", by model: " << model_list(by_model)
      << " (one column each: the check of that model's runs alone; runs of two models are never pooled, and "
         "a submerged run is paired with the dry run of its own model)";
  if (v3)
    out << ": one-sided level alpha = " << plain(a) << " for every claim; interval = the "
        << plain(100.0 * (1.0 - 2.0 * a))
        << " % two-sided interval; p Holm within each model's column; MDE at "
        << plain(100.0 * claims.rules.power) << " % power; min_seeds " << claims.rules.min_seeds;
  out << "\n";
  // Columns: claim, then per model its verdict and (version 3) effect [interval].
  const auto cell = [&](const std::string& verdict, const std::string& effect) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "  %-12s  %-32s", verdict.c_str(), effect.c_str());
    return std::string(buf);
  };
  char line[256];
  std::snprintf(line, sizeof line, "  %-40s", "claim");
  std::string head1 = line, head2;
  std::snprintf(line, sizeof line, "  %-40s", "");
  head2 = line;
  for (const auto& m : by_model) {
    std::snprintf(line, sizeof line, "  %-46s", m.model.c_str());
    head1 += line;
    head2 += cell("verdict", v3 ? "effect [interval]" : "");
  }
  const auto trim = [](std::string s) { return s.erase(s.find_last_not_of(' ') + 1); };
  out << trim(head1) << "\n" << trim(head2) << "\n";
  const std::size_t n_claims = by_model.front().results.size();
  for (std::size_t i = 0; i < n_claims; ++i) {
    const ClaimResult& first = by_model.front().results[i];
    std::snprintf(line, sizeof line, "  %-40s", first.id.c_str());
    std::string row = line;
    for (const auto& m : by_model)
      row += cell(verdict_name(m.results[i].verdict), claim_effect_cell(m.results[i]));
    out << trim(row) << "\n"
        << "                [" << rule_name(first.rule) << " of " << first.metric << "; " << first.section
        << "]\n";
    for (const auto& m : by_model) {
      const ClaimResult& r = m.results[i];
      out << "                " << m.model << ": ";
      if (v3 && !std::isnan(r.p_value))
        out << "p " << claim_p_cell(r.p_value) << ", p Holm " << claim_p_cell(r.p_holm) << ", MDE "
            << claim_mde_cell(r)
            << (r.effect_name.empty() ? "" : "; effect: " + r.effect_name + "; " + r.method) << "; ";
      out << r.reason << "\n";
    }
  }
  for (const auto& m : by_model)
    out << "check " << m.model << ": " << summary_line(claims, m.results) << "\n";
  if (v3) out << verdicts_explained() << "\n";
  out << "Exit 3 when any model's column has a " << (v3 ? "CONTRADICTED" : "FAIL")
      << " claim (`--model NAME` checks one model).\n";
  return out.str();
}

json claims_to_json(const ClaimSet& claims, const StudyData& study,
                    const std::vector<ModelVerdicts>& by_model) {
  if (by_model.size() == 1) return claims_to_json(claims, study, by_model.front().results);
  json models = json::array(), per_model = json::array(), side_by_side = json::array();
  json rules;
  for (const auto& m : by_model) {
    json one = claims_to_json(claims, study, m.results);
    rules = one.at("rules");
    models.push_back(m.model);
    per_model.push_back({{"model", m.model},
                         {"claims", one.at("claims")},
                         {"summary", one.at("summary")},
                         {"exit_code", one.at("exit_code")}});
  }
  const std::size_t n_claims = by_model.front().results.size();
  for (std::size_t i = 0; i < n_claims; ++i) {
    const json& first = per_model.front().at("claims").at(i);
    json item = {{"id", first.at("id")},     {"section", first.at("section")}, {"quote", first.at("quote")},
                 {"rule", first.at("rule")}, {"metric", first.at("metric")},   {"verdicts", json::object()}};
    for (const auto& m : per_model) {
      json v = m.at("claims").at(i);
      for (const char* key : {"id", "section", "quote", "rule", "metric"}) v.erase(key);
      item["verdicts"][m.at("model").get<std::string>()] = v;
    }
    side_by_side.push_back(item);
  }
  return {{"study", study.name},
          {"claims_version", claims.version},
          {"rules", rules},
          {"models", models},
          {"claims", side_by_side},
          {"per_model", per_model},
          {"exit_code", check_exit_code(by_model)}};
}

}  // namespace runout::report
