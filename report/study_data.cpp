#include "report/study_data.hpp"

#include <algorithm>
#include <stdexcept>

#include "db/migrate.hpp"
#include "db/store.hpp"

namespace runout::report {

std::optional<double> RunRecord::metric(const std::string& name) const {
  if (!done()) return std::nullopt;
  const auto it = metrics.find(name);
  if (it == metrics.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> StudyData::models() const {
  std::set<std::string> names;
  for (const auto& r : runs) names.insert(r.model);
  std::vector<std::string> out;
  for (const char* known : {kPhysicalModel, kPaperCodeModel})
    if (names.erase(known) > 0) out.emplace_back(known);
  out.insert(out.end(), names.begin(), names.end());
  return out;
}

StudyData StudyData::of_model(const std::string& model) const {
  StudyData out;
  out.name = name;
  out.description = description;
  out.current_commit = current_commit;
  out.current_simulation_code = current_simulation_code;
  for (const auto& r : runs)
    if (r.model == model) out.runs.push_back(r);
  return out;
}

std::vector<double> StudyData::volumes() const {
  std::set<double> v;
  for (const auto& r : runs)
    if (r.volume_cm3) v.insert(*r.volume_cm3);
  return {v.begin(), v.end()};
}

std::vector<const RunRecord*> StudyData::runs_of(const std::string& fluid, double volume) const {
  std::vector<const RunRecord*> out;
  for (const auto& r : runs)
    if (r.fluid && *r.fluid == fluid && r.volume_cm3 && *r.volume_cm3 == volume) out.push_back(&r);
  return out;
}

std::vector<double> StudyData::values(const std::string& fluid, double volume,
                                      const std::string& metric) const {
  std::vector<double> out;
  for (const RunRecord* r : runs_of(fluid, volume))
    if (const auto v = r->metric(metric)) out.push_back(*v);
  return out;
}

bool StudyData::has_metric(const std::string& metric) const {
  return std::any_of(runs.begin(), runs.end(),
                     [&](const RunRecord& r) { return r.metric(metric).has_value(); });
}

std::size_t StudyData::withheld(const std::string& fluid, double volume, const std::string& metric,
                                std::string* why) const {
  std::size_t n = 0;
  for (const RunRecord* r : runs_of(fluid, volume)) {
    const auto it = r->withheld.find(metric);
    if (it == r->withheld.end()) continue;
    if (n++ == 0 && why) *why = it->second;
  }
  return n;
}

namespace {

/// A run that stopped at t_end before settling: its final values, and the angle of attack when it also
/// stopped before the angle's time, move from `metrics` to `withheld`. A run without stop_reason (no such
/// metric recorded) keeps everything.
void withhold_unsettled(RunRecord& r, const std::string& stop_reason) {
  if (stop_reason.empty() || stop_reason == "settled") return;
  const auto withhold = [&](const std::vector<std::string>& names, const char* why) {
    for (const auto& name : names) {
      const auto it = r.metrics.find(name);
      if (it == r.metrics.end()) continue;
      r.metrics.erase(it);
      r.withheld[name] = why;
    }
  };
  withhold(final_state_metrics(), kNotSettled);
  const auto from_final = r.metrics.find("aoa_from_final_state");
  if (from_final != r.metrics.end() && from_final->second != 0.0) withhold(aoa_time_metrics(), kNotReached);
}

/// Linear interpolation of a sampled curve at `at`, inside [t.front(), t.back()].
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  const auto hi = std::lower_bound(t.begin(), t.end(), at);
  const std::size_t k = static_cast<std::size_t>(hi - t.begin());
  if (k == 0) return y.front();
  if (k >= t.size()) return y.back();
  if (t[k] == at) return y[k];
  const double w = (at - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}

bool valid_series(const std::vector<double>& t, const std::vector<double>& y) {
  return !t.empty() && t.size() == y.size() && std::is_sorted(t.begin(), t.end());
}

}  // namespace

std::optional<double> runout_rate_initiation(const std::vector<double>& t, const std::vector<double>& runout,
                                             bool settled) {
  if (!valid_series(t, runout)) return std::nullopt;
  if (t.back() < kInitiationEndTauC && !settled) return std::nullopt;
  return interpolate(t, runout, kInitiationEndTauC) / kInitiationEndTauC;
}

std::optional<double> ke_mean_initiation(const std::vector<double>& t, const std::vector<double>& ke,
                                         bool settled) {
  if (!valid_series(t, ke)) return std::nullopt;
  if (t.back() < kInitiationEndTauC && !settled) return std::nullopt;
  double area = 0.0;  // trapezoids up to t = 3; after a settled stop KE is 0 (adds nothing)
  for (std::size_t k = 1; k < t.size() && t[k - 1] < kInitiationEndTauC; ++k) {
    const double t1 = std::min(t[k], kInitiationEndTauC);
    const double y1 = t[k] <= kInitiationEndTauC ? ke[k] : interpolate(t, ke, kInitiationEndTauC);
    area += 0.5 * (ke[k - 1] + y1) * (t1 - t[k - 1]);
  }
  return area / kInitiationEndTauC;
}

std::vector<std::string> list_studies(const db::Connection& connection) {
  db::require_current_schema(connection);
  std::vector<std::string> names;
  auto q = connection.prepare("SELECT name FROM studies ORDER BY name");
  while (q.step()) names.push_back(q.column_text(0));
  return names;
}

StudyData load_study(const db::Connection& connection, const std::string& study,
                     const std::string& current_commit, const std::string& current_simulation_code) {
  db::require_current_schema(connection);
  StudyData data;
  data.name = study;
  data.current_commit = current_commit;
  data.current_simulation_code = current_simulation_code;
  {
    auto q = connection.prepare("SELECT description FROM studies WHERE name = ?1");
    q.bind(1, study);
    if (!q.step()) throw std::invalid_argument("no study named \"" + study + "\" in " + connection.path());
    data.description = q.column_text(0);
  }
  std::map<std::string, std::size_t> index;
  {
    auto q = connection.prepare(
        "SELECT l.run_id, l.status, l.code_commit, l.volume_cm3, l.fluid, l.seed, l.aspect_ratio, "
        "l.grain_scale, r.claimed_by, r.lease_expires, r.provenance_json, "
        "json_extract(r.case_json, '$.model') "
        "FROM study_run_labels l JOIN runs r ON r.id = l.run_id WHERE l.study = ?1 ORDER BY l.position");
    q.bind(1, study);
    const double now = db::unix_now();
    const std::string host = db::this_host();
    while (q.step()) {
      RunRecord r;
      r.run_id = q.column_text(0);
      // The runner's own reading of a lease (db::lease_expired): a running run whose runner is gone is
      // interrupted.
      db::RunRow row;
      row.status = q.column_text(1);
      row.lease_holder = q.optional_text(8);
      row.lease_expires = q.optional_double(9);
      r.status = db::lease_expired(row, now, host) ? "interrupted" : row.status;
      r.code_commit = q.optional_text(2);
      r.volume_cm3 = q.optional_double(3);
      r.fluid = q.optional_text(4);
      r.seed = q.optional_int64(5);
      r.aspect_ratio = q.optional_double(6);
      r.grain_scale = q.optional_double(7);
      r.model = q.optional_text(11).value_or(kPhysicalModel);
      row.code_commit = r.code_commit;
      row.provenance_json = q.optional_text(10);
      r.stale = r.done() && db::is_stale(row, current_commit, current_simulation_code);
      index[r.run_id] = data.runs.size();
      data.runs.push_back(std::move(r));
    }
  }
  std::set<std::string> settled;
  std::map<std::string, std::string> stop_reason;
  {
    // Numeric metrics of done runs only: a failed or not_available run contributes nothing, never a zero.
    auto q = connection.prepare(
        "SELECT m.run_id, m.name, m.value, m.text_value FROM metrics m "
        "JOIN study_runs sr ON sr.run_id = m.run_id JOIN runs r ON r.id = m.run_id "
        "WHERE sr.study = ?1 AND r.status = 'done'");
    q.bind(1, study);
    while (q.step()) {
      RunRecord& r = data.runs[index.at(q.column_text(0))];
      const std::string name = q.column_text(1);
      if (const auto v = q.optional_double(2)) r.metrics[name] = *v;
      if (name == "stop_reason") stop_reason[r.run_id] = q.optional_text(3).value_or("");
      if (name == "stop_reason" && q.optional_text(3).value_or("") == "settled") settled.insert(r.run_id);
    }
    for (const auto& [id, reason] : stop_reason) withhold_unsettled(data.runs[index.at(id)], reason);
  }
  {
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> runout, ke;
    auto q = connection.prepare(
        "SELECT s.run_id, s.name, s.t_tau_c, s.value FROM series s "
        "JOIN study_runs sr ON sr.run_id = s.run_id JOIN runs r ON r.id = s.run_id "
        "WHERE sr.study = ?1 AND r.status = 'done' AND s.name IN ('runout_norm', 'ke_norm') "
        "ORDER BY s.run_id, s.name, s.t_tau_c");
    q.bind(1, study);
    while (q.step()) {
      auto& curve = (q.column_text(1) == "runout_norm" ? runout : ke)[q.column_text(0)];
      curve.first.push_back(q.column_double(2));
      curve.second.push_back(q.column_double(3));
    }
    for (const auto& [id, c] : runout)
      if (const auto v = runout_rate_initiation(c.first, c.second, settled.count(id) > 0))
        data.runs[index.at(id)].metrics[kRunoutRateInitiation] = *v;
    for (const auto& [id, c] : ke)
      if (const auto v = ke_mean_initiation(c.first, c.second, settled.count(id) > 0))
        data.runs[index.at(id)].metrics[kKeMeanInitiation] = *v;
  }
  return data;
}

}  // namespace runout::report
