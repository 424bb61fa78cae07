#include "report/claims.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "report/claims_internal.hpp"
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
    case Verdict::supported:
      return "SUPPORTED";
    case Verdict::contradicted:
      return "CONTRADICTED";
    case Verdict::inconclusive:
      return "INCONCLUSIVE";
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

Claim parse_claim(const Parser& p, const json& c, const std::string& where, int version) {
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
    // Version 3 fits every trend on the seed means per volume (a volume's common scatter is the error).
    if (version >= 3 && claim.fit_on_runs)
      p.fail(w + ".fit_on", c.at("fit_on"), "\"seed_means\" (version 3 fits trends on seed means)");
  }
  if (version >= 3) claim.fit_on_runs = false;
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
    // Version 3 replaced se_factor and the two-sided confidence by one one-sided level alpha (and power
    // for the minimum detectable effect); a file mixing the two is an error, not silently half-read.
    if (set.version >= 3)
      p.only_keys(
          r, "rules",
          {"alpha", "power", "min_seeds", "trend_min_volumes", "constant_max_rel_change", "resolution"});
    else
      p.only_keys(r, "rules",
                  {"se_factor", "min_seeds", "confidence", "trend_min_volumes", "constant_max_rel_change"});
    if (r.contains("se_factor")) set.rules.se_factor = p.number(r, "rules", "se_factor");
    if (set.rules.se_factor < 0) p.fail("rules.se_factor", r.at("se_factor"), "a number >= 0");
    if (r.contains("min_seeds"))
      set.rules.min_seeds = p.integer(r, "rules", "min_seeds", set.version >= 3 ? 3 : 2);
    if (r.contains("confidence")) set.rules.confidence = p.number(r, "rules", "confidence");
    if (!(set.rules.confidence > 0 && set.rules.confidence < 1))
      p.fail("rules.confidence", r.at("confidence"), "a number in (0, 1)");
    if (r.contains("alpha")) set.rules.alpha = p.number(r, "rules", "alpha");
    if (!(set.rules.alpha > 0 && set.rules.alpha < 0.5))
      p.fail("rules.alpha", r.at("alpha"), "a one-sided level in (0, 0.5)");
    if (r.contains("power")) set.rules.power = p.number(r, "rules", "power");
    if (!(set.rules.power > 0.5 && set.rules.power < 1))
      p.fail("rules.power", r.at("power"), "a power in (0.5, 1)");
    if (r.contains("resolution")) {
      const json& res = r.at("resolution");
      if (!res.is_object()) p.fail("rules.resolution", res, "an object metric -> sampling step");
      for (const auto& [metric, step] : res.items()) {
        if (Parser::is_note(metric)) continue;
        if (!step.is_number() || !(step.get<double>() > 0))
          p.fail("rules.resolution." + metric, step, "a number > 0");
        set.rules.resolution[metric] = step.get<double>();
      }
    }
    if (r.contains("trend_min_volumes"))
      set.rules.trend_min_volumes = p.integer(r, "rules", "trend_min_volumes", 3);
    if (r.contains("constant_max_rel_change"))
      set.rules.constant_max_rel_change = p.number(r, "rules", "constant_max_rel_change");
    if (!(set.rules.constant_max_rel_change > 0))
      p.fail("rules.constant_max_rel_change", r.at("constant_max_rel_change"), "a number > 0");
  }
  if (set.version > kLatestClaimsVersion)
    p.fail("version", doc.at("version"),
           "a version this runout knows (1 to " + std::to_string(kLatestClaimsVersion) + ")");
  if (set.version >= 3 && set.rules.min_seeds < 3) set.rules.min_seeds = 3;  // the default of version 3
  const json& claims = p.require(doc, "(top level)", "claims");
  if (!claims.is_array() || claims.empty()) p.fail("claims", claims, "a non-empty array");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < claims.size(); ++i) {
    Claim c = parse_claim(p, claims[i], "claims[" + std::to_string(i) + "]", set.version);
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

std::filesystem::path claims_file(const std::filesystem::path& report_dir, int version) {
  if (version == kLatestClaimsVersion) return report_dir / "claims.json";
  if (version >= 1 && version < kLatestClaimsVersion)
    return report_dir / ("claims_v" + std::to_string(version) + ".json");
  throw ClaimsError("claims version " + std::to_string(version) + ": no such version (1 to " +
                    std::to_string(kLatestClaimsVersion) + ")");
}

std::vector<ClaimResult> evaluate_claims(const ClaimSet& claims, const StudyData& study) {
  if (const auto models = study.models(); models.size() > 1)
    throw std::invalid_argument("study \"" + study.name + "\" holds runs of " +
                                std::to_string(models.size()) +
                                " models: judge each apart (evaluate_claims_by_model), never pooled");
  return claims.version >= 3 ? detail::evaluate_claims_v3(claims, study)
                             : detail::evaluate_claims_v12(claims, study);
}

std::vector<ModelVerdicts> evaluate_claims_by_model(const ClaimSet& claims, const StudyData& study) {
  std::vector<ModelVerdicts> out;
  for (const std::string& model : study.models())
    out.push_back({model, evaluate_claims(claims, study.of_model(model))});
  return out;
}

}  // namespace runout::report
