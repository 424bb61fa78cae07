#include "case/column_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unordered_map>

#include "case/case_identity.hpp"
#include "case/text_fields.hpp"
#include "common/errors.hpp"
#include "common/param_table.hpp"

namespace runout {
namespace {

constexpr const char* kField = "column.from_file";
constexpr int kAuthorsStateColumns = 28;  // write_DEM's "i r x1 x2 x3 v1 v2 v3 a1 ... M22 z"

[[noreturn]] void bad(const std::string& path, int line, const std::string& value, const std::string& what) {
  throw InputError(kField, path + " line " + std::to_string(line) + ": " + value, what);
}

using text::parse_number;
using text::split;
using text::split_ws;
using text::trim;

struct Line {
  int number;
  std::string text;
};

/// The file's non-blank lines with their numbers.
std::vector<Line> content_lines(const std::string& bytes) {
  std::vector<Line> lines;
  std::istringstream in(bytes);
  std::string text;
  for (int n = 1; std::getline(in, text); ++n)
    if (!trim(text).empty()) lines.push_back({n, trim(text)});
  return lines;
}

void add_disc(ColumnFile& f, const std::string& path, int line, const std::string& r_text, double x, double y,
              double r) {
  if (!(r > 0.0)) bad(path, line, "r = " + r_text, "a radius > 0");
  f.discs.push_back({x, y, r});
  f.lines.push_back(line);
}

double number_at(const std::string& path, int line, const std::string& name, const std::string& text) {
  double v = 0.0;
  if (!parse_number(text, v)) bad(path, line, name + " = \"" + text + "\"", "a finite number");
  return v;
}

void read_csv(ColumnFile& f, const std::string& path, const std::vector<Line>& lines) {
  const std::vector<std::string> header = split(lines[0].text, ',');
  int ix = -1, iy = -1, ir = -1;
  for (int k = 0; k < static_cast<int>(header.size()); ++k) {
    if (header[k] == "x") ix = k;
    if (header[k] == "y") iy = k;
    if (header[k] == "r") ir = k;
  }
  const int needed = std::max({ix, iy, ir}) + 1;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const Line& l = lines[k];
    if (l.text[0] == '#') continue;
    const std::vector<std::string> cells = split(l.text, ',');
    if (static_cast<int>(cells.size()) < needed)
      bad(path, l.number, "\"" + l.text + "\"",
          "a value in each of the header's columns x, y and r (" + std::to_string(cells.size()) + " of " +
              std::to_string(header.size()) + " columns)");
    const double x = number_at(path, l.number, "x", cells[ix]);
    const double y = number_at(path, l.number, "y", cells[iy]);
    const double r = number_at(path, l.number, "r", cells[ir]);
    add_disc(f, path, l.number, cells[ir], x, y, r);
  }
}

void read_authors_state(ColumnFile& f, const std::string& path, const std::vector<Line>& lines) {
  for (const Line& l : lines) {
    const std::vector<std::string> cells = split_ws(l.text);
    if (static_cast<int>(cells.size()) != kAuthorsStateColumns)
      bad(path, l.number, "\"" + l.text.substr(0, 80) + "\"",
          std::to_string(kAuthorsStateColumns) + " columns \"i r x1 x2 ...\" of the authors' grain state (" +
              std::to_string(cells.size()) + " found)");
    const double r = number_at(path, l.number, "r", cells[1]);
    const double x = number_at(path, l.number, "x1", cells[2]);
    const double y = number_at(path, l.number, "x2", cells[3]);
    add_disc(f, path, l.number, cells[1], x, y, r);
  }
}

void read_authors_sample(ColumnFile& f, const std::string& path, const std::vector<Line>& lines) {
  double count = 0.0;
  if (!parse_number(lines[1].text, count) || count != std::floor(count) || count < 1)
    bad(path, lines[1].number, "\"" + lines[1].text + "\"", "the grain count of the authors' sample file");
  const std::size_t n = static_cast<std::size_t>(count);
  if (lines.size() - 2 != n)
    bad(path, lines[1].number, lines[1].text,
        "the number of grain lines that follow (" + std::to_string(lines.size() - 2) + ")");
  for (std::size_t k = 2; k < lines.size(); ++k) {
    const Line& l = lines[k];
    std::string text = l.text;
    if (text.back() == ';') text.pop_back();
    const std::vector<std::string> cells = split_ws(text);
    if (cells.size() != 3)
      bad(path, l.number, "\"" + l.text + "\"",
          "\"r x y;\" (3 numbers, " + std::to_string(cells.size()) + " found)");
    const double r = number_at(path, l.number, "r", cells[0]) * kAuthorsSampleUnit_m;
    const double x = number_at(path, l.number, "x", cells[1]) * kAuthorsSampleUnit_m;
    const double y = number_at(path, l.number, "y", cells[2]) * kAuthorsSampleUnit_m;
    add_disc(f, path, l.number, cells[0], x, y, r);
  }
}

/// Discs against the walls and each other: edges at most the tolerance beyond x = 0 and y = 0, pair overlaps
/// at most the tolerance of the smaller radius (a cell list of side 2 r_max: only neighbouring cells).
void check_geometry(const ColumnFile& f, const std::string& path) {
  double r_max = 0.0;
  for (std::size_t i = 0; i < f.discs.size(); ++i) {
    const measure::Disc& d = f.discs[i];
    const double tol = kColumnFileOverlapTolerance * d.r;
    if (d.x - d.r < -tol || d.y - d.r < -tol)
      bad(path, f.lines[i],
          "x = " + format_number(d.x) + ", y = " + format_number(d.y) + ", r = " + format_number(d.r),
          "a grain inside the domain: its edge at x - r >= 0 and y - r >= 0 (the left wall and the base), "
          "within " +
              format_number(kColumnFileOverlapTolerance) + " r");
    r_max = std::max(r_max, d.r);
  }
  const double cell = 2.0 * r_max;
  auto key = [](long long i, long long j) { return (i << 32) ^ (j & 0xffffffffLL); };
  std::unordered_map<long long, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < f.discs.size(); ++i) {
    const measure::Disc& a = f.discs[i];
    const long long ci = static_cast<long long>(std::floor(a.x / cell));
    const long long cj = static_cast<long long>(std::floor(a.y / cell));
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj) {
        const auto it = cells.find(key(ci + di, cj + dj));
        if (it == cells.end()) continue;
        for (std::size_t j : it->second) {
          const measure::Disc& b = f.discs[j];
          const double overlap = a.r + b.r - std::hypot(a.x - b.x, a.y - b.y);
          if (overlap > kColumnFileOverlapTolerance * std::min(a.r, b.r))
            bad(path, f.lines[i],
                "x = " + format_number(a.x) + ", y = " + format_number(a.y) + ", r = " + format_number(a.r),
                "no overlap beyond " + format_number(kColumnFileOverlapTolerance) +
                    " of the smaller radius; it overlaps the grain of line " + std::to_string(f.lines[j]) +
                    " by " + format_number(overlap) + " m");
        }
      }
    cells[key(ci, cj)].push_back(i);
  }
}

}  // namespace

ColumnFile read_column_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(kField, path, "an existing grain-list file (relative paths: to the working directory)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (!in) throw InputError(kField, path, "a readable grain-list file");
  const std::string bytes = buffer.str();
  ColumnFile f;
  f.sha256 = sha256_hex(bytes);
  const std::vector<Line> lines = content_lines(bytes);
  if (lines.empty())
    throw InputError(kField, path, "a grain list with at least one grain (the file is empty)");
  const std::vector<std::string> header = split(lines[0].text, ',');
  const bool csv = std::find(header.begin(), header.end(), "x") != header.end() &&
                   std::find(header.begin(), header.end(), "y") != header.end() &&
                   std::find(header.begin(), header.end(), "r") != header.end();
  const std::vector<std::string> first = split_ws(lines[0].text);
  double ignored = 0.0;
  const bool state =
      !csv && static_cast<int>(first.size()) == kAuthorsStateColumns &&
      std::all_of(first.begin(), first.end(), [&](const std::string& c) { return parse_number(c, ignored); });
  if (csv) {
    f.format = "csv";
    read_csv(f, path, lines);
  } else if (state) {
    f.format = "authors_state";
    read_authors_state(f, path, lines);
  } else if (lines.size() >= 2 && split_ws(lines[1].text).size() == 1) {
    f.format = "authors_sample";
    read_authors_sample(f, path, lines);
  } else {
    bad(path, lines[0].number, "\"" + lines[0].text.substr(0, 80) + "\"",
        "a grain list: a CSV with a header naming x, y and r, the authors' grain state (28 columns) or their "
        "sample file (a comment line, the grain count, then \"r x y;\" lines)");
  }
  if (f.discs.empty()) throw InputError(kField, path, "a grain list with at least one grain (none found)");
  check_geometry(f, path);
  for (const measure::Disc& d : f.discs) {
    f.length = std::max(f.length, d.x + d.r);
    f.height = std::max(f.height, d.y + d.r);
  }
  return f;
}

}  // namespace runout
