#include "db/run_files.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "common/run_layout.hpp"

namespace runout::db {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw IngestError(path.string() + ": missing (a finished run writes it)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw IngestError(path.string() + ": cannot be read");
  return text.str();
}

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

/// The lines of a CSV text without their line ends ("\r\n" accepted); a final empty line is dropped.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

double parse_number(const std::string& field, const std::string& where) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (field.empty() || end == begin || *end != '\0')
    throw IngestError(where + ": \"" + field + "\" is not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    throw IngestError(where + ": \"" + field + "\" is not a finite number");
  return v;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> line_numbers;  // 1-based, for messages
};

Csv parse_csv(const std::string& text, const std::string& shown) {
  const std::vector<std::string> lines = lines_of(text);
  if (lines.empty()) throw IngestError(shown + ": empty (expected a header line)");
  Csv csv;
  csv.header = split_line(lines[0]);
  std::set<std::string> seen;
  for (const std::string& name : csv.header) {
    if (name.empty()) throw IngestError(shown + " line 1: empty column name");
    if (!seen.insert(name).second)
      throw IngestError(shown + " line 1: column \"" + name + "\" appears twice");
  }
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> fields = split_line(lines[i]);
    const std::string where = shown + " line " + std::to_string(i + 1);
    if (fields.size() != csv.header.size())
      throw IngestError(where + ": " + std::to_string(fields.size()) + " fields, the header has " +
                        std::to_string(csv.header.size()));
    std::vector<double> row;
    row.reserve(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c)
      row.push_back(parse_number(fields[c], where + " column " + csv.header[c]));
    csv.rows.push_back(std::move(row));
    csv.line_numbers.push_back(i + 1);
  }
  return csv;
}

std::size_t column_index(const Csv& csv, const std::string& name, const std::string& shown) {
  for (std::size_t c = 0; c < csv.header.size(); ++c)
    if (csv.header[c] == name) return c;
  throw IngestError(shown + " line 1: no column \"" + name + "\"");
}

json parse_json_text(const std::string& text, const std::string& shown) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw IngestError(shown + ": not valid JSON: " + e.what());
  }
}

}  // namespace

std::vector<Metric> parse_metrics_json(const std::string& text, const std::string& shown) {
  const json doc = parse_json_text(text, shown);
  if (!doc.is_object()) throw IngestError(shown + ": expected an object {name: {value, unit, description}}");
  std::vector<Metric> metrics;
  for (const auto& [name, entry] : doc.items()) {
    const std::string where = shown + ": \"" + name + "\"";
    if (!entry.is_object()) throw IngestError(where + ": expected an object {value, unit, description}");
    for (const char* key : {"unit", "description"})
      if (!entry.contains(key) || !entry[key].is_string())
        throw IngestError(where + "." + key + ": " + (entry.contains(key) ? entry[key].dump() : "missing") +
                          " (expected a string)");
    if (!entry.contains("value")) throw IngestError(where + ".value: missing");
    Metric m{name, std::nullopt, std::nullopt, entry["unit"].get<std::string>(),
             entry["description"].get<std::string>()};
    const json& v = entry["value"];
    if (v.is_boolean())
      m.value = v.get<bool>() ? 1.0 : 0.0;
    else if (v.is_number())
      m.value = v.get<double>();
    else if (v.is_string())
      m.text_value = v.get<std::string>();
    else if (!v.is_null())  // null: a metric that could not be evaluated (a NaN written by the JSON library)
      throw IngestError(where + ".value: " + v.dump() + " (expected a number, a boolean, a string or null)");
    metrics.push_back(std::move(m));
  }
  return metrics;
}

std::vector<SeriesPoint> parse_series_csv(const std::string& text, const std::string& shown) {
  const Csv csv = parse_csv(text, shown);
  const std::size_t t_col = column_index(csv, "t_tau_c", shown);
  std::vector<SeriesPoint> series;
  series.reserve(csv.rows.size() * (csv.header.size() - 1));
  std::set<double> times;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const double t = csv.rows[r][t_col];
    if (!times.insert(t).second)
      throw IngestError(shown + " line " + std::to_string(csv.line_numbers[r]) + ": t_tau_c " +
                        std::to_string(t) + " appears twice");
    for (std::size_t c = 0; c < csv.header.size(); ++c)
      if (c != t_col) series.push_back({csv.header[c], t, csv.rows[r][c]});
  }
  return series;
}

std::vector<ProfilePoint> parse_profiles_csv(const std::string& text, const std::string& shown) {
  const Csv csv = parse_csv(text, shown);
  const char* expected[] = {"t_tau_c", "from_final_state", "x_m", "h_m"};
  if (csv.header.size() != 4)
    throw IngestError(shown + " line 1: expected the columns t_tau_c,from_final_state,x_m,h_m");
  std::size_t col[4];
  for (int k = 0; k < 4; ++k) col[k] = column_index(csv, expected[k], shown);
  std::vector<ProfilePoint> profiles;
  profiles.reserve(csv.rows.size());
  std::set<std::pair<double, double>> keys;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::string where = shown + " line " + std::to_string(csv.line_numbers[r]);
    const double flag = row[col[1]];
    if (flag != 0.0 && flag != 1.0)
      throw IngestError(where + " column from_final_state: " + std::to_string(flag) + " (expected 0 or 1)");
    if (!keys.insert({row[col[0]], row[col[2]]}).second)
      throw IngestError(where + ": the point (t_tau_c, x_m) appears twice");
    profiles.push_back({row[col[0]], flag == 1.0, row[col[2]], row[col[3]]});
  }
  return profiles;
}

namespace {

/// The columns `expected`, in any order; any other column or a missing one is an IngestError.
std::vector<std::size_t> require_columns(const Csv& csv, const std::vector<const char*>& expected,
                                         const std::string& shown) {
  std::string names;
  for (const char* e : expected) names += (names.empty() ? "" : ",") + std::string(e);
  if (csv.header.size() != expected.size())
    throw IngestError(shown + " line 1: expected the columns " + names);
  std::vector<std::size_t> col;
  for (const char* e : expected) col.push_back(column_index(csv, e, shown));
  return col;
}

}  // namespace

std::vector<GrainSnapshotPoint> parse_grain_snapshot_csv(const std::string& text, const std::string& shown) {
  const Csv csv = parse_csv(text, shown);
  const auto col = require_columns(csv, {"t_tau_c", "grain", "x_m", "y_m", "r_m", "speed_m_s"}, shown);
  std::vector<GrainSnapshotPoint> points;
  std::set<std::pair<double, long long>> keys;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::string where = shown + " line " + std::to_string(csv.line_numbers[r]);
    const double grain = row[col[1]];
    if (grain != std::floor(grain) || grain < 0)
      throw IngestError(where + " column grain: " + std::to_string(grain) + " (expected an atom id)");
    if (row[col[4]] <= 0.0)
      throw IngestError(where + " column r_m: " + std::to_string(row[col[4]]) + " <= 0");
    const auto id = static_cast<long long>(grain);
    if (!keys.insert({row[col[0]], id}).second)
      throw IngestError(where + ": grain " + std::to_string(id) + " appears twice at one time");
    points.push_back({row[col[0]], id, row[col[2]], row[col[3]], row[col[4]], row[col[5]]});
  }
  return points;
}

std::vector<FluidSnapshotPoint> parse_fluid_snapshot_csv(const std::string& text, const std::string& shown) {
  const Csv csv = parse_csv(text, shown);
  const auto col =
      require_columns(csv, {"t_tau_c", "x_m", "y_m", "ux_m_s", "uy_m_s", "fluid_fraction"}, shown);
  std::vector<FluidSnapshotPoint> points;
  std::set<std::tuple<double, double, double>> keys;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::string where = shown + " line " + std::to_string(csv.line_numbers[r]);
    if (row[col[5]] < 0.0 || row[col[5]] > 1.0)
      throw IngestError(where + " column fluid_fraction: " + std::to_string(row[col[5]]) +
                        " (expected [0, 1])");
    if (!keys.insert({row[col[0]], row[col[1]], row[col[2]]}).second)
      throw IngestError(where + ": the block (t_tau_c, x_m, y_m) appears twice");
    points.push_back({row[col[0]], row[col[1]], row[col[2]], row[col[3]], row[col[4]], row[col[5]]});
  }
  return points;
}

namespace {

/// Appends the snapshots of one file (grain sets or fluid grids, one per time) to a run's; a time another
/// file already gave is an IngestError (the table holds one row per run and time).
template <typename Snapshot>
void append_new_times(std::vector<Snapshot>& run, std::vector<Snapshot> from_file, const char* kind,
                      const fs::path& file) {
  for (Snapshot& s : from_file) {
    for (const Snapshot& earlier : run)
      if (earlier.t_tau_c == s.t_tau_c)
        throw IngestError(file.string() + ": a second " + kind + " snapshot at t_tau_c " +
                          std::to_string(s.t_tau_c));
    run.push_back(std::move(s));
  }
}

}  // namespace

RunFiles read_run_files(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec))
    throw IngestError("run directory " + run_dir.string() + " does not exist");
  RunFiles files;
  const fs::path metrics = run_dir / run_layout::kMetricsFile, series = run_dir / run_layout::kSeriesFile,
                 profiles = run_dir / run_layout::kProfilesFile,
                 provenance = run_dir / run_layout::kProvenanceFile;
  files.metrics = parse_metrics_json(read_text(metrics), metrics.string());
  files.series = parse_series_csv(read_text(series), series.string());
  files.profiles = parse_profiles_csv(read_text(profiles), profiles.string());
  const json prov = parse_json_text(read_text(provenance), provenance.string());
  if (!prov.is_object()) throw IngestError(provenance.string() + ": expected an object");
  files.provenance_json = prov.dump();
  const fs::path snapshots = run_dir / run_layout::kSnapshotsDir;
  if (fs::is_directory(snapshots, ec)) {
    std::vector<fs::path> paths;
    for (const auto& entry : fs::directory_iterator(snapshots))
      if (entry.is_regular_file() && entry.path().extension() == run_layout::kSnapshotExtension)
        paths.push_back(entry.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      const std::string name = p.filename().string();
      if (name.rfind(run_layout::kGrainSnapshotPrefix, 0) == 0) {
        append_new_times(
            files.grain_snapshots,
            grain_sets_from_points(parse_grain_snapshot_csv(read_text(p), p.string()), p.string()), "grain",
            p);
      } else if (name.rfind(run_layout::kFluidSnapshotPrefix, 0) == 0) {
        append_new_times(
            files.fluid_snapshots,
            fluid_grids_from_points(parse_fluid_snapshot_csv(read_text(p), p.string()), p.string()), "fluid",
            p);
      }
    }
  }
  return files;
}

}  // namespace runout::db
