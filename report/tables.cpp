#include "report/tables.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace runout::report {

namespace {

struct MetricLabel {
  const char* md;
  const char* tex;
};

const std::map<std::string, MetricLabel>& metric_labels() {
  static const std::map<std::string, MetricLabel> m = {
      {"runout_norm", {"run-out (L_f - L_i)/L_i", "run-out $(L_f-L_i)/L_i$"}},
      {"ke_total_norm", {"total KE/E_0 (area vs t/τc)", "total $E_k/E_0$ (area vs $t/\\tau_c$)"}},
      {"ke_peak_norm", {"peak KE/E_0", "peak $E_k/E_0$"}},
      {"t_ke_peak_tau_c", {"time of KE peak (τc)", "time of $E_k$ peak ($\\tau_c$)"}},
      {kRunoutRateInitiation, {"run-out rate, t < 3τc (1/τc)", "run-out rate, $t<3\\tau_c$ ($1/\\tau_c$)"}},
      {kKeMeanInitiation, {"mean KE/E_0, t < 3τc", "mean $E_k/E_0$, $t<3\\tau_c$"}},
      {"aoa_min_deg", {"angle of attack min (°)", "angle of attack min ($^\\circ$)"}},
      {"aoa_max_deg", {"angle of attack max (°)", "angle of attack max ($^\\circ$)"}},
  };
  return m;
}

std::string label_md(const std::string& metric) {
  const auto it = metric_labels().find(metric);
  return it == metric_labels().end() ? metric : it->second.md;
}

/// The paper's Table 1: angle of attack at 3 tau_c (degrees), per volume: submerged min, max; dry min, max.
struct Table1Row {
  double volume_cm3, submerged_min, submerged_max, dry_min, dry_max;
};
constexpr Table1Row kTable1[] = {
    {10000, 39.5, 51.2, 30.7, 40.8}, {20000, 46.0, 56.8, 29.5, 39.2}, {30000, 44.0, 57.5, 29.9, 40.3},
    {40000, 48.7, 57.4, 30.9, 40.5}, {50000, 52.9, 61.4, 30.1, 41.5}, {60000, 53.0, 61.2, 30.0, 40.1},
};

bool paper_volume(double v) {
  for (const auto& r : kTable1)
    if (r.volume_cm3 == v) return true;
  return false;
}

std::string one_decimal(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string two_decimals(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::vector<std::string> table_metrics_energy_runout() {
  return {"runout_norm",     "ke_total_norm",       "ke_peak_norm",
          "t_ke_peak_tau_c", kRunoutRateInitiation, kKeMeanInitiation};
}
std::vector<std::string> table_metrics_angle_of_attack() { return {"aoa_min_deg", "aoa_max_deg"}; }

PaperValues paper_values(const std::string& metric, double v) {
  PaperValues p;
  if (!paper_volume(v)) return p;
  for (const auto& r : kTable1) {
    if (r.volume_cm3 != v) continue;
    if (metric == "aoa_min_deg")
      return {one_decimal(r.dry_min), one_decimal(r.submerged_min),
              two_decimals(r.submerged_min / r.dry_min)};
    if (metric == "aoa_max_deg")
      return {one_decimal(r.dry_max), one_decimal(r.submerged_max),
              two_decimals(r.submerged_max / r.dry_max)};
  }
  // Values stated in the paper's text (not digitised from its figures).
  if (metric == "runout_norm") p.ratio = v == 10000 ? "~0.90" : v == 60000 ? "~1.05" : ">= ~1";
  if (metric == "ke_peak_norm") p.ratio = "0.60-0.70";
  if (metric == "ke_total_norm") p.ratio = v == 60000 ? "~0.87" : "< 1";
  if (metric == "t_ke_peak_tau_c") {
    p.dry = "~1";
    p.submerged = "~3";
  }
  return p;
}

ReportTables build_tables(const StudyData& study) {
  if (const auto models = study.models(); models.size() > 1)
    throw std::invalid_argument("study \"" + study.name + "\" holds runs of " +
                                std::to_string(models.size()) +
                                " models: tabulate each apart (StudyData::of_model), never pooled");
  ReportTables t;
  t.study = study.name;
  t.description = study.description;
  t.current_commit = study.current_commit;
  const std::vector<double> volumes = study.volumes();

  const auto section = [&](std::string title, std::string source, const std::vector<std::string>& metrics) {
    TableSection s{std::move(title), std::move(source), {}};
    for (double v : volumes)
      for (const auto& m : metrics) {
        QuantityRow row;
        row.volume_cm3 = v;
        row.metric = m;
        row.dry = summarize(study.values(kDryFluid, v, m));
        row.submerged = summarize(study.values(kSubmergedFluid, v, m));
        row.ratio = ratio(row.submerged, row.dry);
        for (const RunRecord* r : study.runs_of(kDryFluid, v)) row.dry_stale += r->stale && r->metric(m);
        for (const RunRecord* r : study.runs_of(kSubmergedFluid, v))
          row.submerged_stale += r->stale && r->metric(m);
        row.dry_withheld = study.withheld(kDryFluid, v, m, &row.withheld_why);
        row.submerged_withheld = study.withheld(kSubmergedFluid, v, m, &row.withheld_why);
        row.paper = paper_values(m, v);
        s.rows.push_back(row);
      }
    t.sections.push_back(std::move(s));
  };
  section(
      "Run-out and kinetic energy (the paper's Figures 3b, 4b)",
      "paper values from its text (not digitised from the figures): run-out -10% at 10,000 and +5% at "
      "60,000 cm3, almost equal or larger at the others (The role of initial volume, obs. 2; The influence "
      "of water entrainment); peak KE 30-40% lower (Summary 2); total KE lower (Summary 2), -13% at 60,000 "
      "cm3 (The influence of water entrainment); KE peak at tau_c dry, 3 tau_c submerged (Figure 4, obs. 3)",
      table_metrics_energy_runout());
  section("Angle of attack at 3 tau_c (the paper's Table 1)",
          "paper values: Table 1 of Wang, Hosseini & Kumar (angle of attack under submerged and dry "
          "conditions at 3 tau_c, degrees); its ratios computed here",
          table_metrics_angle_of_attack());

  // Runs per volume and status.
  for (double v : volumes) {
    const auto counts = [&](const char* fluid) {
      std::map<std::string, int> c;
      for (const RunRecord* r : study.runs_of(fluid, v)) ++c[r->status];
      std::string s;
      for (const auto& [status, n] : c) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + status;
      return s.empty() ? std::string("none") : s;
    };
    t.runs.push_back({v, counts(kDryFluid), counts(kSubmergedFluid)});
  }

  // Notes: what the reader must know to trust the numbers.
  std::vector<std::string> stale_ids;
  std::map<std::string, std::map<std::string, int>> by_fluid_status;
  std::set<double> aspect, grain_scale;
  int unlabelled = 0;
  for (const RunRecord& r : study.runs) {
    if (r.stale) stale_ids.push_back(r.run_id.substr(0, 12));
    const std::string fluid = r.fluid.value_or("?");
    ++by_fluid_status[fluid][r.status];
    if (r.aspect_ratio) aspect.insert(*r.aspect_ratio);
    if (r.grain_scale) grain_scale.insert(*r.grain_scale);
    if (!r.volume_cm3 || (fluid != kDryFluid && fluid != kSubmergedFluid)) ++unlabelled;
  }
  t.notes.push_back(
      "Cells: mean ± sample standard deviation over seeds (n = finished runs with the metric); "
      "submerged/dry: "
      "ratio of the seed means ± its standard error (propagated from the two standard errors of the mean). "
      "n/a: no finished run has the value (never a zero).");
  t.notes.push_back(
      "Derived from each run's series: run-out rate = runout_norm(3 tau_c)/3; mean KE/E_0 over t < 3 tau_c = "
      "(1/3) x area under KE/E_0 from 0 to 3 tau_c (report/claims.json, derived_metrics).");
  for (const auto& [why, what] :
       {std::pair<const char*, std::string>{kNotSettled,
                                            "stopped at t_end before settling: their final values "
                                            "(final run-out, height, total KE) are not those of "
                                            "a deposit and are left out"},
        std::pair<const char*, std::string>{kNotReached,
                                            "stopped before the angle-of-attack time (3 tau_c) without "
                                            "settling: the angle there was not reached and is left out"}}) {
    std::vector<std::string> ids;
    for (const RunRecord& r : study.runs)
      if (std::any_of(r.withheld.begin(), r.withheld.end(), [&](const auto& w) { return w.second == why; }))
        ids.push_back(r.run_id.substr(0, 12));
    if (ids.empty()) continue;
    std::string list;
    for (std::size_t i = 0; i < ids.size(); ++i) list += (i ? ", " : "") + ids[i];
    t.notes.push_back(std::to_string(ids.size()) + " run(s) " + what + " (cells marked " + why +
                      "; claims needing them count only the others): " + list + ".");
  }
  if (!stale_ids.empty()) {
    constexpr std::size_t kListed = 6;
    std::string ids;
    for (std::size_t i = 0; i < stale_ids.size() && i < kListed; ++i) ids += (i ? ", " : "") + stale_ids[i];
    if (stale_ids.size() > kListed) ids += " and " + std::to_string(stale_ids.size() - kListed) + " more";
    t.notes.push_back("† " + std::to_string(stale_ids.size()) +
                      " stale run(s) included (made by other simulation code than this build's, commit " +
                      (study.current_commit.empty() ? std::string("?") : study.current_commit.substr(0, 12)) +
                      "; `runout run --rerun-stale` reruns them): " + ids + ".");
  }
  for (const auto& [fluid, statuses] : by_fluid_status) {
    const auto na = statuses.find("not_available");
    if (na != statuses.end())
      t.notes.push_back(
          std::to_string(na->second) + " " + (fluid == kSubmergedFluid ? "submerged" : fluid) +
          " run(s) not available in the build that planned them (status not_available: the case "
          "needs a capability it lacks, e.g. the fluid coupling); their cells are n/a.");
    int unfinished = 0;
    std::string what;
    for (const char* s : {"pending", "running", "failed"}) {
      const auto it = statuses.find(s);
      if (it == statuses.end()) continue;
      unfinished += it->second;
      what += (what.empty() ? "" : ", ") + std::to_string(it->second) + " " + s;
    }
    if (unfinished > 0)
      t.notes.push_back(std::string(fluid == kSubmergedFluid ? "submerged"
                                    : fluid == kDryFluid     ? "dry"
                                                             : fluid) +
                        " runs not finished (" + what + "): not in the means.");
  }
  if (aspect.size() > 1 || grain_scale.size() > 1)
    t.notes.push_back("warning: the study mixes " + std::to_string(aspect.size()) + " aspect ratio(s) and " +
                      std::to_string(grain_scale.size()) +
                      " grain scale(s); rows group by volume and fluid only.");
  if (unlabelled > 0)
    t.notes.push_back(std::to_string(unlabelled) +
                      " run(s) without a volume or with a fluid other than none/water: not in the tables.");
  return t;
}

// ---------------------------------------------------------------------------------------------------------
// Markdown

namespace {

std::string md_cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string dagger(std::size_t stale) { return stale > 0 ? " †" : ""; }

/// A summary cell with its left-out runs: "not settled" where every value is, " (+2 not settled)" beside
/// the others.
std::string summary_cell(const Summary& s, std::size_t withheld, const std::string& why,
                         const std::string& plus_minus) {
  if (withheld == 0) return format_summary(s, plus_minus);
  if (s.n == 0) return why + " (" + std::to_string(withheld) + ")";
  return format_summary(s, plus_minus) + " (+" + std::to_string(withheld) + " " + why + ")";
}

}  // namespace

namespace {

void markdown_title(std::ostringstream& out, const ReportTables& t) {
  out << "# Study `" << t.study << "`\n\n";
  if (!t.description.empty()) out << t.description << "\n\n";
  out << "Code commit of this build: `" << (t.current_commit.empty() ? "unknown" : t.current_commit)
      << "`.\n\n";
}

/// The runs, the tables, the notes and the claims, under headings that start with `h` ("##" for a study of
/// one model, "###" inside a model's section).
void markdown_body(std::ostringstream& out, const ReportTables& t, const std::vector<ClaimResult>& claims,
                   const std::string& h) {
  out << h << " Runs\n\n| V (cm³) | dry | submerged |\n|---:|---|---|\n";
  for (const auto& r : t.runs)
    out << "| " << format_volume(r.volume_cm3) << " | " << r.dry << " | " << r.submerged << " |\n";
  for (const auto& s : t.sections) {
    out << "\n"
        << h << " " << s.title << "\n\n"
        << "| V (cm³) | quantity | dry | submerged | submerged/dry | paper: dry | paper: submerged | "
           "paper: submerged/dry |\n"
        << "|---:|---|---|---|---|---|---|---|\n";
    double last = kNaN;
    for (const auto& r : s.rows) {
      out << "| " << (r.volume_cm3 == last ? "" : format_volume(r.volume_cm3)) << " | "
          << md_cell(label_md(r.metric)) << " | " << summary_cell(r.dry, r.dry_withheld, r.withheld_why, "±")
          << dagger(r.dry_stale) << " | "
          << summary_cell(r.submerged, r.submerged_withheld, r.withheld_why, "±") << dagger(r.submerged_stale)
          << " | " << format_estimate(r.ratio) << " | " << md_cell(r.paper.dry) << " | "
          << md_cell(r.paper.submerged) << " | " << md_cell(r.paper.ratio) << " |\n";
      last = r.volume_cm3;
    }
    out << "\nSource of the paper's values: " << s.paper_source << ".\n";
  }
  out << "\n" << h << " Notes\n\n";
  for (const auto& n : t.notes) out << "- " << n << "\n";
  if (!claims.empty() && claims.front().claims_version >= 3) {
    out << "\n"
        << h << " Claims (report/claims.json version " << claims.front().claims_version
        << "; `runout check` exits 3 on a CONTRADICTED)\n\n"
        << verdicts_explained() << "\n\n"
        << "| claim | verdict | effect [90 % interval] | p raw | p Holm | MDE | decided by |\n"
        << "|---|---|---|---|---|---|---|\n";
    for (const auto& c : claims)
      out << "| `" << c.id << "` | **" << verdict_name(c.verdict) << "** | " << md_cell(claim_effect_cell(c))
          << " | " << claim_p_cell(c.p_value) << " | " << claim_p_cell(c.p_holm) << " | "
          << md_cell(claim_mde_cell(c)) << " | " << md_cell(c.reason) << " |\n";
  } else if (!claims.empty()) {
    out << "\n"
        << h << " Claims (report/claims.json; `runout check` exits 3 on a FAIL)\n\n"
        << "| claim | verdict | decided by |\n|---|---|---|\n";
    for (const auto& c : claims)
      out << "| `" << c.id << "` | **" << verdict_name(c.verdict) << "** | " << md_cell(c.reason) << " |\n";
  }
}

}  // namespace

std::string render_markdown(const ReportTables& t, const std::vector<ClaimResult>& claims) {
  std::ostringstream out;
  markdown_title(out, t);
  markdown_body(out, t, claims, "##");
  return out.str();
}

// ---------------------------------------------------------------------------------------------------------
// CSV (RFC 4180): one row per (volume, quantity), full precision.

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// A numeric cell at full precision; empty where nothing was measured (NaN), which pandas reads as NaN
/// (`n/a` would make the whole column text).
std::string csv_number(double value) { return std::isnan(value) ? "" : format_full(value); }

std::string section_key(std::size_t i) {
  return i == 0 ? "runout_energy" : i == 1 ? "angle_of_attack" : "section" + std::to_string(i);
}

const char* const kCsvColumns =
    "table,volume_cm3,metric,dry_n,dry_mean,dry_sd,dry_se,dry_stale_runs,submerged_n,"
    "submerged_mean,submerged_sd,submerged_se,submerged_stale_runs,ratio,ratio_se,paper_dry,"
    "paper_submerged,paper_ratio\n";

/// The rows of one model's tables; `model` (a study of several models) becomes the second column.
void csv_rows(std::ostringstream& out, const ReportTables& t, const std::string* model) {
  for (std::size_t i = 0; i < t.sections.size(); ++i)
    for (const auto& r : t.sections[i].rows) {
      std::vector<std::string> fields = {t.study,
                                         section_key(i),
                                         csv_number(r.volume_cm3),
                                         r.metric,
                                         std::to_string(r.dry.n),
                                         csv_number(r.dry.mean),
                                         csv_number(r.dry.sd),
                                         csv_number(r.dry.se),
                                         std::to_string(r.dry_stale),
                                         std::to_string(r.submerged.n),
                                         csv_number(r.submerged.mean),
                                         csv_number(r.submerged.sd),
                                         csv_number(r.submerged.se),
                                         std::to_string(r.submerged_stale),
                                         csv_number(r.ratio.value),
                                         csv_number(r.ratio.se),
                                         r.paper.dry,
                                         r.paper.submerged,
                                         r.paper.ratio};
      if (model) fields.insert(fields.begin() + 1, *model);
      for (std::size_t k = 0; k < fields.size(); ++k) out << (k ? "," : "") << csv_field(fields[k]);
      out << "\n";
    }
}

}  // namespace

std::string render_csv(const ReportTables& t) {
  std::ostringstream out;
  out << "study," << kCsvColumns;
  csv_rows(out, t, nullptr);
  return out.str();
}

// ---------------------------------------------------------------------------------------------------------
// LaTeX: a standalone document of base LaTeX (no packages), so that it compiles as written.

namespace {

std::string tex_escape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '<':
        out += "$<$";
        break;
      case '>':
        out += "$>$";
        break;
      default:
        if (s.compare(i, 2, "±") == 0) {
          out += "$\\pm$";
          ++i;
        } else if (s.compare(i, 3, "†") == 0) {
          out += "$^\\dagger$";
          i += 2;
        } else if (s.compare(i, 2, "³") == 0) {
          out += "$^3$";
          ++i;
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string label_tex(const std::string& metric) {
  const auto it = metric_labels().find(metric);
  return it == metric_labels().end() ? tex_escape(metric) : it->second.tex;
}

std::string tex_dagger(std::size_t stale) { return stale > 0 ? "$^\\dagger$" : ""; }

void tex_title(std::ostringstream& out, const ReportTables& t) {
  out << "% runout report of study " << t.study << " (generated; base LaTeX, no packages)\n"
      << "\\documentclass[10pt]{article}\n\\begin{document}\n\\scriptsize\n"
      << "\\section*{Study \\texttt{" << tex_escape(t.study) << "}}\n"
      << tex_escape(t.description) << "\n\n"
      << "Code commit of this build: \\texttt{"
      << tex_escape(t.current_commit.empty() ? "unknown" : t.current_commit) << "}.\n\n";
}

/// The runs, the tables, the notes and the claims (without the document's frame).
void tex_body(std::ostringstream& out, const ReportTables& t, const std::vector<ClaimResult>& claims) {
  const std::string pm = "$\\pm$";
  out << "\\begin{tabular}{rll}\n\\hline\n$V$ (cm$^3$) & dry & submerged \\\\\n\\hline\n";
  for (const auto& r : t.runs)
    out << format_volume(r.volume_cm3) << " & " << tex_escape(r.dry) << " & " << tex_escape(r.submerged)
        << " \\\\\n";
  out << "\\hline\n\\end{tabular}\n";
  for (const auto& s : t.sections) {
    out << "\n\\subsection*{" << tex_escape(s.title) << "}\n"
        << "\\begin{tabular}{rlllllll}\n\\hline\n"
        << "$V$ (cm$^3$) & quantity & dry & submerged & sub./dry & paper: dry & paper: sub. & paper: "
           "sub./dry "
           "\\\\\n\\hline\n";
    double last = kNaN;
    for (const auto& r : s.rows) {
      out << (r.volume_cm3 == last ? "" : format_volume(r.volume_cm3)) << " & " << label_tex(r.metric)
          << " & " << summary_cell(r.dry, r.dry_withheld, r.withheld_why, pm) << tex_dagger(r.dry_stale)
          << " & " << summary_cell(r.submerged, r.submerged_withheld, r.withheld_why, pm)
          << tex_dagger(r.submerged_stale) << " & " << format_estimate(r.ratio, pm) << " & "
          << tex_escape(r.paper.dry) << " & " << tex_escape(r.paper.submerged) << " & "
          << tex_escape(r.paper.ratio) << " \\\\\n";
      last = r.volume_cm3;
    }
    out << "\\hline\n\\end{tabular}\n\n"
        << tex_escape("Source of the paper's values: " + s.paper_source) << ".\n";
  }
  out << "\n\\subsection*{Notes}\n\\begin{itemize}\n";
  for (const auto& n : t.notes) out << "\\item " << tex_escape(n) << "\n";
  out << "\\end{itemize}\n";
  if (!claims.empty()) {
    out << "\n\\subsection*{Claims}\n\\begin{tabular}{llp{11cm}}\n\\hline\nclaim & verdict & decided by "
           "\\\\\n"
           "\\hline\n";
    for (const auto& c : claims) {
      // Version 3: the deciding numbers lead the cell (the tabular keeps its three columns).
      const std::string numbers = c.claims_version >= 3 && !std::isnan(c.p_value)
                                      ? "effect " + claim_effect_cell(c) + ", p " + claim_p_cell(c.p_value) +
                                            ", p Holm " + claim_p_cell(c.p_holm) + ", MDE " +
                                            claim_mde_cell(c) + ". "
                                      : "";
      out << "\\texttt{" << tex_escape(c.id) << "} & " << tex_escape(verdict_name(c.verdict)) << " & "
          << tex_escape(numbers + c.reason) << " \\\\\n";
    }
    out << "\\hline\n\\end{tabular}\n";
    if (claims.front().claims_version >= 3) out << "\n" << tex_escape(verdicts_explained()) << "\n";
  }
}

}  // namespace

std::string render_tex(const ReportTables& t, const std::vector<ClaimResult>& claims) {
  std::ostringstream out;
  tex_title(out, t);
  tex_body(out, t, claims);
  out << "\\end{document}\n";
  return out.str();
}

// ---------------------------------------------------------------------------------------------------------
// Several models (issue 16): a section per model in md and tex, a model column in the CSV. One model reads
// exactly as the one-model renderers write it.

namespace {

const char* const kModelsNote =
    "runs of different models are never pooled: each model's tables and claims take its own runs only, and "
    "a submerged run's dry twin is the dry run of its own model (the same contact law)";

std::string model_names(const std::vector<ModelReport>& models) {
  std::string s;
  for (const auto& m : models) s += (s.empty() ? "" : ", ") + m.model;
  return s;
}

}  // namespace

std::string render_markdown(const std::vector<ModelReport>& models) {
  if (models.size() == 1) return render_markdown(models.front().tables, models.front().claims);
  std::ostringstream out;
  if (models.empty()) return "";
  markdown_title(out, models.front().tables);
  out << "Models: " << model_names(models) << ", a section each (docs/CASE.md \"Model presets\"); "
      << kModelsNote << ".\n";
  for (const auto& m : models) {
    out << "\n## Model `" << m.model << "`\n\n";
    markdown_body(out, m.tables, m.claims, "###");
  }
  return out.str();
}

std::string render_csv(const std::vector<ModelReport>& models) {
  if (models.size() == 1) return render_csv(models.front().tables);
  std::ostringstream out;
  out << "study,model," << kCsvColumns;
  for (const auto& m : models) csv_rows(out, m.tables, &m.model);
  return out.str();
}

std::string render_tex(const std::vector<ModelReport>& models) {
  if (models.size() == 1) return render_tex(models.front().tables, models.front().claims);
  std::ostringstream out;
  if (models.empty()) return "";
  tex_title(out, models.front().tables);
  out << tex_escape("Models: " + model_names(models) + ", a section each; " + kModelsNote + ".") << "\n";
  for (const auto& m : models) {
    out << "\n\\section*{Model \\texttt{" << tex_escape(m.model) << "}}\n";
    tex_body(out, m.tables, m.claims);
  }
  out << "\\end{document}\n";
  return out.str();
}

}  // namespace runout::report
