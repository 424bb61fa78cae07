#include "report/claims.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "report/format.hpp"
#include "report/statistics.hpp"

namespace runout::report {

using nlohmann::json;

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::pass:
      return "PASS";
    case Verdict::fail:
      return "FAIL";
    case Verdict::not_available:
      return "N/A";
  }
  return "?";
}

const char* rule_name(Rule r) {
  switch (r) {
    case Rule::difference:
      return "difference";
    case Rule::ratio_range:
      return "ratio_range";
    case Rule::threshold:
      return "threshold";
    case Rule::trend:
      return "trend";
    case Rule::ratio_trend:
      return "ratio_trend";
    case Rule::constant:
      return "constant";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------------------
// Parsing: every key is known, every value checked; an error names the file, the JSON path and the value.

namespace {

class Parser {
 public:
  explicit Parser(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& where, const json& value, const std::string& expected) const {
    throw ClaimsError("claims file " + origin_ + ": " + where + ": " + value.dump() + ": expected " +
                      expected);
  }
  [[noreturn]] void missing(const std::string& where, const std::string& key) const {
    throw ClaimsError("claims file " + origin_ + ": " + where + ": missing key \"" + key + "\"");
  }

  void only_keys(const json& obj, const std::string& where, const std::set<std::string>& allowed) const {
    for (const auto& [key, value] : obj.items())
      if (!allowed.count(key) && !is_note(key)) fail(where + "." + key, value, "no such key here");
  }
  static bool is_note(const std::string& key) {
    return key.size() > 5 && key.compare(key.size() - 5, 5, "_note") == 0;
  }

  const json& require(const json& obj, const std::string& where, const std::string& key) const {
    if (!obj.contains(key)) missing(where, key);
    return obj.at(key);
  }
  std::string text(const json& obj, const std::string& where, const std::string& key) const {
    const json& v = require(obj, where, key);
    if (!v.is_string() || v.get<std::string>().empty()) fail(where + "." + key, v, "a non-empty string");
    return v.get<std::string>();
  }
  double number(const json& obj, const std::string& where, const std::string& key) const {
    const json& v = require(obj, where, key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(where + "." + key, v, "a finite number");
    return v.get<double>();
  }
  int integer(const json& obj, const std::string& where, const std::string& key, int minimum) const {
    const json& v = require(obj, where, key);
    if (!v.is_number_integer() || v.get<long long>() < minimum)
      fail(where + "." + key, v, "an integer >= " + std::to_string(minimum));
    return v.get<int>();
  }

 private:
  std::string origin_;
};

const std::map<std::string, Rule>& rules_by_name() {
  static const std::map<std::string, Rule> m = {
      {"difference", Rule::difference}, {"ratio_range", Rule::ratio_range}, {"threshold", Rule::threshold},
      {"trend", Rule::trend},           {"ratio_trend", Rule::ratio_trend}, {"constant", Rule::constant}};
  return m;
}

/// Keys each rule takes beyond id, section, quote, rule, metric, note.
std::set<std::string> rule_keys(Rule r) {
  switch (r) {
    case Rule::difference:
      return {"expect", "volumes"};
    case Rule::ratio_range:
      return {"low", "high", "volumes"};
    case Rule::threshold:
      return {"group", "op", "value", "volumes"};
    case Rule::trend:
      return {"group", "sign", "fit_on"};
    case Rule::ratio_trend:
      return {"sign"};
    case Rule::constant:
      return {"group", "fit_on"};
  }
  return {};
}

Claim parse_claim(const Parser& p, const json& c, const std::string& where) {
  if (!c.is_object()) p.fail(where, c, "an object");
  Claim claim;
  claim.id = p.text(c, where, "id");
  const std::string w = where + " (\"" + claim.id + "\")";
  claim.section = p.text(c, w, "section");
  claim.quote = p.text(c, w, "quote");
  claim.metric = p.text(c, w, "metric");
  if (c.contains("note")) claim.note = p.text(c, w, "note");
  const std::string rule = p.text(c, w, "rule");
  const auto it = rules_by_name().find(rule);
  if (it == rules_by_name().end())
    p.fail(w + ".rule", c.at("rule"),
           "one of difference, ratio_range, threshold, trend, ratio_trend, constant");
  claim.rule = it->second;
  std::set<std::string> allowed = rule_keys(claim.rule);
  const std::set<std::string> uses = allowed;
  for (const char* k : {"id", "section", "quote", "rule", "metric", "note"}) allowed.insert(k);
  p.only_keys(c, w, allowed);

  if (uses.count("group")) {
    const std::string g = p.text(c, w, "group");
    if (g != "dry" && g != "submerged") p.fail(w + ".group", c.at("group"), "\"dry\" or \"submerged\"");
    claim.group = g == "dry" ? Group::dry : Group::submerged;
  }
  if (uses.count("sign")) {
    const std::string s = p.text(c, w, "sign");
    if (s != "+" && s != "-") p.fail(w + ".sign", c.at("sign"), "\"+\" or \"-\"");
    claim.sign = s == "+" ? +1 : -1;
  }
  if (uses.count("fit_on") && c.contains("fit_on")) {
    const std::string f = p.text(c, w, "fit_on");
    if (f != "runs" && f != "seed_means") p.fail(w + ".fit_on", c.at("fit_on"), "\"runs\" or \"seed_means\"");
    claim.fit_on_runs = f == "runs";
  }
  if (uses.count("expect")) {
    const std::string e = p.text(c, w, "expect");
    if (e == "submerged > dry")
      claim.sign = +1;
    else if (e == "submerged < dry")
      claim.sign = -1;
    else
      p.fail(w + ".expect", c.at("expect"), "\"submerged > dry\" or \"submerged < dry\"");
  }
  if (uses.count("op")) {
    const std::string op = p.text(c, w, "op");
    if (op != ">" && op != "<") p.fail(w + ".op", c.at("op"), "\">\" or \"<\"");
    claim.sign = op == ">" ? +1 : -1;
    claim.value = p.number(c, w, "value");
  }
  if (uses.count("low")) {
    claim.low = p.number(c, w, "low");
    claim.high = p.number(c, w, "high");
    if (!(claim.low < claim.high)) p.fail(w + ".high", c.at("high"), "a number above low");
  }
  if (uses.count("volumes") && c.contains("volumes")) {
    const json& v = c.at("volumes");
    if (v.is_string() && v.get<std::string>() == "all") {
      claim.volumes.reset();
    } else if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const json& x) {
                 return x.is_number() && x.get<double>() > 0;
               })) {
      claim.volumes = v.get<std::vector<double>>();
    } else {
      p.fail(w + ".volumes", v, "\"all\" or a non-empty list of positive volumes (cm3)");
    }
  }
  return claim;
}

}  // namespace

ClaimSet parse_claims(const json& doc, const std::string& origin) {
  const Parser p(origin);
  if (!doc.is_object()) p.fail("(top level)", doc, "an object");
  p.only_keys(doc, "(top level)",
              {"version", "fixed", "history", "source", "groups", "rules", "derived_metrics", "claims"});
  ClaimSet set;
  set.version = p.integer(doc, "(top level)", "version", 1);
  if (doc.contains("source")) set.source = p.text(doc, "(top level)", "source");
  if (doc.contains("groups")) {
    const json& g = doc.at("groups");
    if (!g.is_object()) p.fail("groups", g, "an object");
    p.only_keys(g, "groups", {"dry", "submerged"});
    set.rules.dry_fluid = p.text(g, "groups", "dry");
    set.rules.submerged_fluid = p.text(g, "groups", "submerged");
  }
  if (doc.contains("rules")) {
    const json& r = doc.at("rules");
    if (!r.is_object()) p.fail("rules", r, "an object");
    p.only_keys(r, "rules",
                {"se_factor", "min_seeds", "confidence", "trend_min_volumes", "constant_max_rel_change"});
    if (r.contains("se_factor")) set.rules.se_factor = p.number(r, "rules", "se_factor");
    if (set.rules.se_factor < 0) p.fail("rules.se_factor", r.at("se_factor"), "a number >= 0");
    if (r.contains("min_seeds")) set.rules.min_seeds = p.integer(r, "rules", "min_seeds", 2);
    if (r.contains("confidence")) set.rules.confidence = p.number(r, "rules", "confidence");
    if (!(set.rules.confidence > 0 && set.rules.confidence < 1))
      p.fail("rules.confidence", r.at("confidence"), "a number in (0, 1)");
    if (r.contains("trend_min_volumes"))
      set.rules.trend_min_volumes = p.integer(r, "rules", "trend_min_volumes", 3);
    if (r.contains("constant_max_rel_change"))
      set.rules.constant_max_rel_change = p.number(r, "rules", "constant_max_rel_change");
    if (!(set.rules.constant_max_rel_change > 0))
      p.fail("rules.constant_max_rel_change", r.at("constant_max_rel_change"), "a number > 0");
  }
  const json& claims = p.require(doc, "(top level)", "claims");
  if (!claims.is_array() || claims.empty()) p.fail("claims", claims, "a non-empty array");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < claims.size(); ++i) {
    Claim c = parse_claim(p, claims[i], "claims[" + std::to_string(i) + "]");
    if (!ids.insert(c.id).second) p.fail("claims[" + std::to_string(i) + "].id", c.id, "an id used once");
    set.claims.push_back(std::move(c));
  }
  return set;
}

ClaimSet load_claims(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ClaimsError("claims file " + path.string() + ": cannot be read");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw ClaimsError("claims file " + path.string() + ": not valid JSON: " + e.what());
  }
  return parse_claims(doc, path.string());
}

// ---------------------------------------------------------------------------------------------------------
// Evaluation.

namespace {

struct Context {
  const ClaimRules& rules;
  const StudyData& study;
  const std::string& fluid(Group g) const {
    return g == Group::dry ? rules.dry_fluid : rules.submerged_fluid;
  }
};

const char* group_label(Group g) { return g == Group::dry ? "dry" : "submerged"; }

json summary_json(const Summary& s) { return {{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}, {"se", s.se}}; }

/// "0 done, 3 not_available" for the runs of a fluid at a volume.
std::string status_counts(const StudyData& study, const std::string& fluid, double volume) {
  std::map<std::string, int> counts;
  for (const RunRecord* r : study.runs_of(fluid, volume)) ++counts[r->status];
  if (counts.empty()) return "no runs";
  std::string out;
  for (const auto& [status, n] : counts) out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + status;
  return out;
}

/// The volumes a claim is judged at and, for listed volumes the study lacks, a reason.
std::vector<double> claim_volumes(const Claim& c, const StudyData& study, std::vector<std::string>& missing) {
  const std::vector<double> all = study.volumes();
  if (!c.volumes) return all;
  std::vector<double> out;
  for (double v : *c.volumes) {
    if (std::find(all.begin(), all.end(), v) != all.end())
      out.push_back(v);
    else
      missing.push_back("V=" + format_volume(v) + " not in the study");
  }
  return out;
}

/// Outcome of a per-volume rule: every evaluable volume must pass; any failure is a FAIL; a volume that
/// cannot be judged (too few runs) makes the claim N/A unless another volume already failed it.
struct PerVolume {
  std::vector<std::string> passed, failed, unknown;
  json rows = json::array();
  void finish(ClaimResult& result) const {
    std::vector<std::string> parts;
    for (const auto* list : {&failed, &unknown, &passed})
      for (const auto& s : *list) parts.push_back(s);
    std::string reason;
    for (const auto& s : parts) reason += (reason.empty() ? "" : "; ") + s;
    if (!failed.empty())
      result.verdict = Verdict::fail;
    else if (!unknown.empty() || passed.empty())
      result.verdict = Verdict::not_available;
    else
      result.verdict = Verdict::pass;
    if (passed.empty() && failed.empty() && unknown.empty()) reason = "no volume to judge";
    result.reason = reason;
    result.numbers["volumes"] = rows;
  }
};

std::string need_runs(const Context& ctx, const char* label, const std::string& fluid, double v,
                      std::size_t n) {
  return "V=" + format_volume(v) + ": " + label + " has n=" + std::to_string(n) + " value(s), needs " +
         std::to_string(ctx.rules.min_seeds) + " (" + status_counts(ctx.study, fluid, v) + ")";
}

// The dry and submerged groups of a claim's metric at volume v, summarised into dry, sub and the report row.
// False (the row recorded as not judged, the reason in pv.unknown) when a group has fewer than min_seeds
// values.
bool summarize_pair(const Context& ctx, const Claim& c, double v, Summary& dry, Summary& sub, json& row,
                    PerVolume& pv) {
  const std::size_t min_n = static_cast<std::size_t>(ctx.rules.min_seeds);
  dry = summarize(ctx.study.values(ctx.rules.dry_fluid, v, c.metric));
  sub = summarize(ctx.study.values(ctx.rules.submerged_fluid, v, c.metric));
  row = {{"volume_cm3", v}, {"dry", summary_json(dry)}, {"submerged", summary_json(sub)}};
  if (dry.n >= min_n && sub.n >= min_n) return true;
  pv.unknown.push_back(dry.n < min_n ? need_runs(ctx, "dry", ctx.rules.dry_fluid, v, dry.n)
                                     : need_runs(ctx, "submerged", ctx.rules.submerged_fluid, v, sub.n));
  row["ok"] = nullptr;
  pv.rows.push_back(row);
  return false;
}

void evaluate_difference(const Context& ctx, const Claim& c, ClaimResult& result) {
  PerVolume pv;
  const std::vector<double> volumes = claim_volumes(c, ctx.study, pv.unknown);
  for (double v : volumes) {
    Summary dry, sub;
    json row;
    if (!summarize_pair(ctx, c, v, dry, sub, row, pv)) continue;
    const Estimate d = difference(sub, dry);
    const double required = ctx.rules.se_factor * d.se;
    const bool ok = c.sign * d.value > required;
    row["difference"] = d.value;
    row["se"] = d.se;
    row["required"] = required;
    row["ok"] = ok;
    pv.rows.push_back(row);
    const std::string text = "V=" + format_volume(v) + ": submerged - dry = " + format_estimate(d, "+/-") +
                             " (dry " + format_number(dry.mean) + ", submerged " + format_number(sub.mean) +
                             ", n=" + std::to_string(dry.n) + "/" + std::to_string(sub.n) + ")" +
                             (ok                     ? ""
                              : c.sign * d.value > 0 ? " within its se"
                                                     : " wrong sign");
    (ok ? pv.passed : pv.failed).push_back(text);
  }
  pv.finish(result);
}

void evaluate_ratio_range(const Context& ctx, const Claim& c, ClaimResult& result) {
  PerVolume pv;
  const std::vector<double> volumes = claim_volumes(c, ctx.study, pv.unknown);
  result.numbers["low"] = c.low;
  result.numbers["high"] = c.high;
  for (double v : volumes) {
    Summary dry, sub;
    json row;
    if (!summarize_pair(ctx, c, v, dry, sub, row, pv)) continue;
    const Estimate r = ratio(sub, dry);
    if (std::isnan(r.value)) {
      pv.unknown.push_back("V=" + format_volume(v) + ": dry mean is 0, no ratio");
      row["ok"] = nullptr;
      pv.rows.push_back(row);
      continue;
    }
    const double margin = ctx.rules.se_factor * r.se;
    const bool ok = r.value + margin >= c.low && r.value - margin <= c.high;
    row["ratio"] = r.value;
    row["se"] = r.se;
    row["ok"] = ok;
    pv.rows.push_back(row);
    (ok ? pv.passed : pv.failed)
        .push_back("V=" + format_volume(v) + ": submerged/dry = " + format_estimate(r, "+/-") +
                   (ok ? " meets [" : " outside [") + format_number(c.low) + ", " + format_number(c.high) +
                   "]");
  }
  pv.finish(result);
}

void evaluate_threshold(const Context& ctx, const Claim& c, ClaimResult& result) {
  PerVolume pv;
  const std::vector<double> volumes = claim_volumes(c, ctx.study, pv.unknown);
  const std::string& fluid = ctx.fluid(c.group);
  const std::size_t min_n = static_cast<std::size_t>(ctx.rules.min_seeds);
  result.numbers["threshold"] = c.value;
  for (double v : volumes) {
    const Summary s = summarize(ctx.study.values(fluid, v, c.metric));
    json row = {{"volume_cm3", v}, {group_label(c.group), summary_json(s)}};
    if (s.n < min_n) {
      pv.unknown.push_back(need_runs(ctx, group_label(c.group), fluid, v, s.n));
      row["ok"] = nullptr;
      pv.rows.push_back(row);
      continue;
    }
    const double required = ctx.rules.se_factor * s.se;
    const bool ok = c.sign * (s.mean - c.value) > required;
    row["required"] = required;
    row["ok"] = ok;
    pv.rows.push_back(row);
    (ok ? pv.passed : pv.failed)
        .push_back("V=" + format_volume(v) + ": " + group_label(c.group) + " " +
                   format_estimate({s.mean, s.se}, "+/-") + " (n=" + std::to_string(s.n) + ") " +
                   (ok ? (c.sign > 0 ? "> " : "< ") : "not beyond ") + format_number(c.value));
  }
  pv.finish(result);
}

/// The (volume, value) points of a trend: every run, or one seed mean per volume.
struct Points {
  std::vector<double> x, y;
  std::vector<double> volumes_with_data;
  std::vector<std::string> volumes_without;
};

Points trend_points(const Context& ctx, const Claim& c) {
  Points p;
  const std::string& fluid = ctx.fluid(c.group);
  for (double v : ctx.study.volumes()) {
    const std::vector<double> values = ctx.study.values(fluid, v, c.metric);
    if (values.empty()) {
      p.volumes_without.push_back(format_volume(v) + " (" + status_counts(ctx.study, fluid, v) + ")");
      continue;
    }
    p.volumes_with_data.push_back(v);
    if (c.fit_on_runs) {
      for (double y : values) {
        p.x.push_back(v);
        p.y.push_back(y);
      }
    } else {
      p.x.push_back(v);
      p.y.push_back(summarize(values).mean);
    }
  }
  return p;
}

Points ratio_points(const Context& ctx, const Claim& c) {
  Points p;
  for (double v : ctx.study.volumes()) {
    const Summary dry = summarize(ctx.study.values(ctx.rules.dry_fluid, v, c.metric));
    const Summary sub = summarize(ctx.study.values(ctx.rules.submerged_fluid, v, c.metric));
    const Estimate r = ratio(sub, dry);
    if (dry.n == 0 || sub.n == 0 || std::isnan(r.value)) {
      p.volumes_without.push_back(
          format_volume(v) + " (dry: " + status_counts(ctx.study, ctx.rules.dry_fluid, v) +
          "; submerged: " + status_counts(ctx.study, ctx.rules.submerged_fluid, v) + ")");
      continue;
    }
    p.volumes_with_data.push_back(v);
    p.x.push_back(v);
    p.y.push_back(r.value);
  }
  return p;
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g%%", 100.0 * fraction);
  return buf;
}

/// Slope per 10,000 cm3 (the paper's volume step) reads better than per cm3.
constexpr double kSlopeUnit = 10000.0;

std::string fit_text(const LineFit& f) {
  char t[96];
  std::snprintf(t, sizeof t, "t_{%.3f,%g} = %.3f", 0.5 * (1.0 + f.confidence), f.dof, f.t_quantile);
  return "slope = " + format_number(f.slope * kSlopeUnit) + " per 10,000 cm3, " + percent(f.confidence) +
         " CI [" + format_number(f.ci_low * kSlopeUnit) + ", " + format_number(f.ci_high * kSlopeUnit) +
         "] (" + t + ", n=" + std::to_string(f.n) + ")";
}

json fit_json(const LineFit& f) {
  return {{"n", f.n},
          {"slope_per_cm3", f.slope},
          {"se_slope_per_cm3", f.se_slope},
          {"intercept", f.intercept},
          {"dof", f.dof},
          {"confidence", f.confidence},
          {"t_quantile", f.t_quantile},
          {"ci_low_per_cm3", f.ci_low},
          {"ci_high_per_cm3", f.ci_high}};
}

/// Common preconditions of the trend rules; false (and an N/A reason) when there is too little data.
bool fittable(const Context& ctx, const Points& p, ClaimResult& result) {
  const std::size_t need = static_cast<std::size_t>(ctx.rules.trend_min_volumes);
  result.numbers["volumes_with_data"] = p.volumes_with_data;
  if (p.volumes_with_data.size() >= need && p.x.size() >= 3) return true;
  std::string missing;
  for (const auto& s : p.volumes_without) missing += (missing.empty() ? "" : ", ") + s;
  result.verdict = Verdict::not_available;
  result.reason = "needs data at >= " + std::to_string(need) + " volumes, has " +
                  std::to_string(p.volumes_with_data.size()) +
                  (missing.empty() ? "" : "; none at " + missing);
  return false;
}

std::string missing_note(const Points& p) {
  if (p.volumes_without.empty()) return "";
  std::string s;
  for (const auto& v : p.volumes_without) s += (s.empty() ? "" : ", ") + v;
  return "; no data at V=" + s;
}

void evaluate_trend(const Context& ctx, const Claim& c, const Points& p, ClaimResult& result) {
  if (!fittable(ctx, p, result)) return;
  const LineFit f = fit_line(p.x, p.y, ctx.rules.confidence);
  const bool ok = c.sign > 0 ? f.ci_low > 0.0 : f.ci_high < 0.0;
  result.numbers["fit"] = fit_json(f);
  result.numbers["expected_sign"] = c.sign > 0 ? "+" : "-";
  result.verdict = ok ? Verdict::pass : Verdict::fail;
  const bool includes_zero = f.ci_low <= 0.0 && f.ci_high >= 0.0;
  result.reason = fit_text(f) +
                  (ok              ? " excludes 0"
                   : includes_zero ? " includes 0"
                                   : " excludes 0 with the opposite sign") +
                  missing_note(p);
}

void evaluate_constant(const Context& ctx, const Claim& c, ClaimResult& result) {
  // An equivalence test (claims.json version 2): "roughly constant" is shown only when the whole confidence
  // interval of the change over the volumes, slope_ci * (V_max - V_min) / |mean|, lies inside
  // +/- constant_max_rel_change. An interval that merely includes 0 is no evidence of constancy: with few
  // volumes or a large scatter it includes large changes too (version 1 passed on it).
  const Points p = trend_points(ctx, c);
  if (!fittable(ctx, p, result)) return;
  const LineFit f = fit_line(p.x, p.y, ctx.rules.confidence);
  const Summary y = summarize(p.y);
  const auto [vmin, vmax] = std::minmax_element(p.volumes_with_data.begin(), p.volumes_with_data.end());
  const double span = (*vmax - *vmin) / std::abs(y.mean);
  const double rel = f.slope * span, rel_low = f.ci_low * span, rel_high = f.ci_high * span;
  const double limit = ctx.rules.constant_max_rel_change;
  const bool inside = rel_low > -limit && rel_high < limit;
  result.numbers["fit"] = fit_json(f);
  result.numbers["relative_change"] = rel;
  result.numbers["relative_change_ci"] = {rel_low, rel_high};
  result.numbers["max_relative_change"] = limit;
  result.verdict = inside ? Verdict::pass : Verdict::fail;
  result.reason = fit_text(f) + "; change over " + format_volume(*vmin) + "-" + format_volume(*vmax) +
                  " cm3 = " + format_number(100.0 * rel, 2) + "% of the mean " + format_number(y.mean) +
                  ", " + format_number(100.0 * ctx.rules.confidence, 2) + "% interval [" +
                  format_number(100.0 * rel_low, 2) + "%, " + format_number(100.0 * rel_high, 2) + "%] " +
                  (inside ? "inside" : "not inside") + " +/- " + format_number(100.0 * limit, 2) + "%" +
                  missing_note(p);
}

}  // namespace

std::vector<ClaimResult> evaluate_claims(const ClaimSet& claims, const StudyData& study) {
  const Context ctx{claims.rules, study};
  std::vector<ClaimResult> results;
  for (const Claim& c : claims.claims) {
    ClaimResult r;
    r.id = c.id;
    r.section = c.section;
    r.quote = c.quote;
    r.metric = c.metric;
    r.rule = c.rule;
    r.numbers = json::object();
    std::size_t stale = 0;
    for (const RunRecord& run : study.runs)
      if (run.stale && run.metric(c.metric)) ++stale;
    if (!study.has_metric(c.metric)) {
      r.verdict = Verdict::not_available;
      r.reason = "metric " + c.metric + " absent: no finished run of the study has it";
    } else {
      switch (c.rule) {
        case Rule::difference:
          evaluate_difference(ctx, c, r);
          break;
        case Rule::ratio_range:
          evaluate_ratio_range(ctx, c, r);
          break;
        case Rule::threshold:
          evaluate_threshold(ctx, c, r);
          break;
        case Rule::trend:
          evaluate_trend(ctx, c, trend_points(ctx, c), r);
          break;
        case Rule::ratio_trend:
          evaluate_trend(ctx, c, ratio_points(ctx, c), r);
          break;
        case Rule::constant:
          evaluate_constant(ctx, c, r);
          break;
      }
      if (stale > 0) r.reason += " [includes " + std::to_string(stale) + " stale run(s)]";
    }
    r.numbers["stale_runs"] = stale;
    results.push_back(std::move(r));
  }
  return results;
}

int check_exit_code(const std::vector<ClaimResult>& results) {
  const bool any_fail = std::any_of(results.begin(), results.end(),
                                    [](const ClaimResult& r) { return r.verdict == Verdict::fail; });
  return any_fail ? 3 : 0;
}

namespace {
std::array<int, 3> tally(const std::vector<ClaimResult>& results) {
  std::array<int, 3> n{0, 0, 0};
  for (const auto& r : results) ++n[static_cast<int>(r.verdict)];
  return n;
}
}  // namespace

std::string render_claims_text(const ClaimSet& claims, const StudyData& study,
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

json claims_to_json(const ClaimSet& claims, const StudyData& study, const std::vector<ClaimResult>& results) {
  json list = json::array();
  for (const auto& r : results)
    list.push_back({{"id", r.id},
                    {"section", r.section},
                    {"quote", r.quote},
                    {"rule", rule_name(r.rule)},
                    {"metric", r.metric},
                    {"verdict", verdict_name(r.verdict)},
                    {"reason", r.reason},
                    {"numbers", r.numbers}});
  const auto n = tally(results);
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
}

}  // namespace runout::report
