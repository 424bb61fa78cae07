// A results database built in the test (db's Connection + migrator, the contract's schema) holding
// synthetic runs with known metric values and series, so that every table number and verdict can be
// computed by hand.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"
#include "db/migrate.hpp"
#include "db/run_files.hpp"
#include "db/sqlite.hpp"

namespace runout::report::testing {

struct SyntheticRun {
  double volume_cm3;
  std::string fluid;  // none | water
  int seed;
  std::string status = "done";
  std::string code_commit = "current0commit";
  std::map<std::string, double> metrics;
  std::map<std::string, std::string> text_metrics;  // stored as text_value: stop_reason "settled" | "t_end"
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> series;  // name -> (t, value)
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> profiles;     // t_tau_c -> (x_m, h_m)
  // Snapshots: t_tau_c -> one (x_m, y_m, r_m, speed_m_s) per grain (grain = its index), and t_tau_c -> one
  // (x_m, y_m, ux_m_s, uy_m_s, fluid_fraction) per cell of the coarse fluid grid (stored as one float32
  // grid).
  std::map<double, std::vector<std::array<double, 4>>> grain_snapshots;
  std::map<double, std::vector<std::array<double, 5>>> fluid_snapshots;
  std::string labels_json = "{}";  // study_runs.labels_json: the varied paths and this run's values
  std::string id;                  // run id; empty: derived from volume, fluid, seed (and model)
  /// The case's `model` ("paper_code"); empty: none in case_json, as a resolved "physical" case has none.
  std::string model;
};

class SyntheticDatabase {
 public:
  explicit SyntheticDatabase(const std::filesystem::path& path)
      : path_(path), connection_(path, db::OpenMode::create) {
    db::migrate(connection_);
  }
  const std::filesystem::path& path() const { return path_; }

  void add_study(const std::string& name, const std::vector<SyntheticRun>& runs) {
    db::Transaction tx(connection_);
    auto s = connection_.prepare(
        "INSERT INTO studies (name, description, definition_json, definition_sha256, registered_at, "
        "updated_at) "
        "VALUES (?1, ?2, '{}', 'sha', '2026-12-13T00:00:00Z', '2026-12-13T00:00:00Z')");
    s.bind(1, name).bind(2, "synthetic study " + name);
    s.run();
    int position = 0;
    for (const auto& r : runs) {
      const std::string id =
          !r.id.empty() ? r.id
                        : name + "-" + r.fluid + "-" + std::to_string(static_cast<long long>(r.volume_cm3)) +
                              "-s" + std::to_string(r.seed) + (r.model.empty() ? "" : "-" + r.model);
      const std::string case_json =
          "{\"aspect_ratio\":0.2,\"fluid\":\"" + r.fluid + "\",\"grains\":{\"scale\":1}," +
          (r.model.empty() ? "" : "\"model\":\"" + r.model + "\",") + "\"seed\":" + std::to_string(r.seed) +
          ",\"volume_cm3\":" + std::to_string(static_cast<long long>(r.volume_cm3)) + "}";
      auto ins = connection_.prepare(
          "INSERT INTO runs (id, case_json, status, code_commit) VALUES (?1, ?2, ?3, ?4)");
      ins.bind(1, id).bind(2, case_json).bind(3, r.status);
      if (r.status == "done")
        ins.bind(4, r.code_commit);
      else
        ins.bind(4, nullptr);
      ins.run();
      auto link = connection_.prepare(
          "INSERT INTO study_runs (study, run_id, position, labels_json) VALUES (?1, ?2, ?3, ?4)");
      link.bind(1, name).bind(2, id).bind(3, position++).bind(4, r.labels_json);
      link.run();
      for (const auto& [metric, value] : r.metrics) {
        auto m = connection_.prepare(
            "INSERT INTO metrics (run_id, name, value, text_value, unit, description) "
            "VALUES (?1, ?2, ?3, NULL, '1', 'synthetic')");
        m.bind(1, id).bind(2, metric).bind(3, value);
        m.run();
      }
      for (const auto& [metric, text] : r.text_metrics) {
        auto m = connection_.prepare(
            "INSERT INTO metrics (run_id, name, value, text_value, unit, description) "
            "VALUES (?1, ?2, NULL, ?3, '', 'synthetic')");
        m.bind(1, id).bind(2, metric).bind(3, text);
        m.run();
      }
      for (const auto& [column, curve] : r.series)
        for (std::size_t k = 0; k < curve.first.size(); ++k) {
          auto q = connection_.prepare(
              "INSERT INTO series (run_id, name, t_tau_c, value) VALUES (?1, ?2, ?3, ?4)");
          q.bind(1, id).bind(2, column).bind(3, curve.first[k]).bind(4, curve.second[k]);
          q.run();
        }
      for (const auto& [t, outline] : r.profiles)
        for (std::size_t k = 0; k < outline.first.size(); ++k) {
          auto q = connection_.prepare(
              "INSERT INTO profiles (run_id, t_tau_c, x_m, from_final_state, h_m) VALUES (?1, ?2, ?3, 0, "
              "?4)");
          q.bind(1, id).bind(2, t).bind(3, outline.first[k]).bind(4, outline.second[k]);
          q.run();
        }
      for (const auto& [t, grains] : r.grain_snapshots) {
        std::vector<db::GrainSnapshotPoint> points;
        for (std::size_t k = 0; k < grains.size(); ++k)
          points.push_back(
              {t, static_cast<long long>(k), grains[k][0], grains[k][1], grains[k][2], grains[k][3]});
        for (const db::GrainSnapshotSet& set : db::grain_sets_from_points(points, "synthetic " + id))
          db::insert_grain_snapshot(connection_, id, set);
      }
      for (const auto& [t, cells] : r.fluid_snapshots) {
        std::vector<db::FluidSnapshotPoint> points;
        for (const auto& cell : cells) points.push_back({t, cell[0], cell[1], cell[2], cell[3], cell[4]});
        db::insert_fluid_snapshot(connection_, id, db::fluid_grid_from_points(points, "synthetic " + id));
      }
    }
    tx.commit();
  }

 private:
  std::filesystem::path path_;
  db::Connection connection_;
};

}  // namespace runout::report::testing
