#include "case/crosscheck.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "case/text_fields.hpp"
#include "common/errors.hpp"
#include "common/math_constants.hpp"

namespace runout::crosscheck {
namespace {

double parse_number(const std::string& field, const std::string& where) {
  double v = 0.0;
  if (!text::parse_number(field, v)) throw InputError(where, field.empty() ? "\"\"" : field, "a number");
  return v;
}

std::vector<std::string> split(const std::string& line, bool csv) {
  return csv ? text::split(line, ',') : text::split_ws(line);
}

void push(State& s, double x, double y, double r, double vx, double vy, double omega, double fx, double fy,
          const std::string& where) {
  if (!(r > 0.0)) throw InputError(where, std::to_string(r), "a radius > 0");
  s.x.push_back(x);
  s.y.push_back(y);
  s.r.push_back(r);
  s.vx.push_back(vx);
  s.vy.push_back(vy);
  s.omega.push_back(omega);
  s.fx.push_back(fx);
  s.fy.push_back(fy);
}

}  // namespace

std::vector<measure::Disc> State::discs() const {
  std::vector<measure::Disc> d(size());
  for (std::size_t i = 0; i < size(); ++i) d[i] = {x[i], y[i], r[i]};
  return d;
}

State read_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("state file", path, "a readable file");
  State s;
  std::string line;
  std::size_t line_no = 0;
  std::map<std::string, std::size_t> header;  // our CSV: column name -> index
  bool authors = false, first = true;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    if (first) {
      first = false;
      if (line.find(',') != std::string::npos) {
        const auto names = split(line, true);
        for (std::size_t k = 0; k < names.size(); ++k) header[names[k]] = k;
        for (const char* need : {"x_m", "y_m", "r_m", "vx_m_s", "vy_m_s"})
          if (!header.count(need))
            throw InputError(where, line.substr(0, 60), std::string("a column ") + need);
        continue;
      }
      authors = true;
    }
    const auto f = split(line, !authors);
    if (authors) {
      // i r x1 x2 x3 v1 v2 v3 a1 a2 a3 fhf1 fhf2 fhf3 p s ESE fr ifr ice slip rw fm M11 M12 M21 M22 z
      if (f.size() != 28) throw InputError(where, std::to_string(f.size()) + " columns", "28 columns");
      const auto n = [&](std::size_t k) { return parse_number(f[k], where); };
      push(s, n(2), n(3), n(1), n(5), n(6), n(7), n(11), n(12), where);
    } else {
      const auto n = [&](const char* name, bool required) {
        const auto it = header.find(name);
        if (it == header.end()) {
          if (required) throw InputError(where, "", std::string("a column ") + name);
          return 0.0;
        }
        if (it->second >= f.size())
          throw InputError(where, line.substr(0, 60), std::string("a value for ") + name);
        return parse_number(f[it->second], where);
      };
      push(s, n("x_m", true), n("y_m", true), n("r_m", true), n("vx_m_s", true), n("vy_m_s", true),
           n("omega_rad_s", false), n("fx_hydro_N_m", false), n("fy_hydro_N_m", false), where);
    }
  }
  if (s.size() == 0) throw InputError("state file", path, "at least one grain");
  return s;
}

Initial initial_of(const State& s, double density, double g) {
  Initial ini;
  double d_sum = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    ini.L_i = std::max(ini.L_i, s.x[i] + s.r[i]);
    ini.H_i = std::max(ini.H_i, s.y[i] + s.r[i]);
    ini.E_0 += density * kPi * s.r[i] * s.r[i] * g * s.y[i];
    d_sum += 2.0 * s.r[i];
  }
  ini.mean_diameter = d_sum / static_cast<double>(s.size());
  return ini;
}

Contacts count_contacts(const State& s, double gap_tolerance) {
  const auto discs = s.discs();
  const measure::ContactGraph graph = measure::build_contacts(discs);
  const measure::ContactGraph near = measure::build_contacts(discs, gap_tolerance);
  Contacts c;
  c.main = measure::main_cluster(near);
  c.grains.resize(s.size());
  c.main_grains.resize(s.size());
  c.walls.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    c.grains[i] = static_cast<int>(graph.degree(i));
    int to_main = 0;
    for (std::size_t k = near.offsets[i]; k < near.offsets[i + 1]; ++k)
      to_main += c.main[static_cast<std::size_t>(near.neighbours[k])] ? 1 : 0;
    c.main_grains[i] = c.main[i] ? to_main : 0;
    c.walls[i] = (s.y[i] < s.r[i] ? 1 : 0) + (s.x[i] < s.r[i] ? 1 : 0);
  }
  return c;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double ks_distance(std::vector<double> a, std::vector<double> b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    const double t = std::min(a[i], b[j]);  // step both empirical CDFs past every value equal to t
    while (i < a.size() && a[i] <= t) ++i;
    while (j < b.size() && b[j] <= t) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / a.size() - static_cast<double>(j) / b.size()));
  }
  return d;
}

Summary summarise(const State& s, const Initial& ini, const Options& o) {
  Summary m;
  m.grains = s.size();
  const Contacts c = count_contacts(s, o.gap_tolerance);
  double front_walls = 0.0, front_main = 0.0, furthest = 0.0, ke = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double edge = s.x[i] + s.r[i];
    if (c.grains[i] + c.walls[i] >= 3) front_walls = std::max(front_walls, edge);
    if (c.main_grains[i] >= 3) front_main = std::max(front_main, edge);
    furthest = std::max(furthest, edge);
    const double mass = o.density * kPi * s.r[i] * s.r[i];
    ke += 0.5 * mass * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) +
          0.5 * (0.5 * mass * s.r[i] * s.r[i]) * s.omega[i] * s.omega[i];
    m.speeds.push_back(std::hypot(s.vx[i], s.vy[i]));
  }
  m.front_walls = (front_walls - ini.L_i) / ini.L_i;
  m.front_main = (front_main - ini.L_i) / ini.L_i;
  m.furthest = (furthest - ini.L_i) / ini.L_i;
  m.ke_norm = ke / ini.E_0;
  m.speed_q10 = quantile(m.speeds, 0.10);
  m.speed_q50 = quantile(m.speeds, 0.50);
  m.speed_q90 = quantile(m.speeds, 0.90);
  m.speed_q99 = quantile(m.speeds, 0.99);
  // The front grains: those whose right edge lies within the window behind the main-mass contact front.
  const double x0 = front_main - o.force_window_diameters * ini.mean_diameter;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double edge = s.x[i] + s.r[i];
    if (edge < x0 || edge > front_main) continue;
    m.front_fx += s.fx[i];
    m.front_fy += s.fy[i];
    ++m.front_grains;
  }
  if (m.front_grains > 0) {
    m.front_fx /= static_cast<double>(m.front_grains);
    m.front_fy /= static_cast<double>(m.front_grains);
  }
  return m;
}

measure::FroudeSample froude_of(const State& s, const Initial& ini, const measure::FroudeConstruction& c,
                                const Options& o) {
  const auto discs = s.discs();
  const auto graph = measure::build_contacts(discs, o.gap_tolerance);
  const auto main = measure::main_cluster(graph);
  const auto front_x = measure::extent(discs, measure::qualifying_discs(graph, main, 3)).front_x;
  const double front = measure::flow_front(discs, main, front_x, ini.mean_diameter);
  const auto in_flow = measure::flow_grains(discs, main, front);
  return measure::front_froude(discs, s.vx, in_flow, front, c.window_diameters * ini.mean_diameter,
                               0.25 * ini.mean_diameter, c, o.density, o.rho_w, o.g);
}

std::vector<measure::FroudeConstruction> froude_grid() {
  std::vector<measure::FroudeConstruction> grid;
  for (bool reduced : {false, true})
    for (auto h : {measure::FroudeHeight::mean, measure::FroudeHeight::max, measure::FroudeHeight::rear})
      for (auto u : {measure::FroudeVelocity::mean, measure::FroudeVelocity::front_grain,
                     measure::FroudeVelocity::max, measure::FroudeVelocity::mass_weighted})
        for (double w : {5.0, 10.0, 15.0, 20.0, 30.0, 40.0}) grid.push_back({w, u, h, reduced});
  return grid;
}

std::string to_string(measure::FroudeVelocity v) {
  switch (v) {
    case measure::FroudeVelocity::mean:
      return "mean";
    case measure::FroudeVelocity::front_grain:
      return "front_grain";
    case measure::FroudeVelocity::max:
      return "max";
    case measure::FroudeVelocity::mass_weighted:
      return "mass_weighted";
  }
  return "?";
}

std::string to_string(measure::FroudeHeight h) {
  switch (h) {
    case measure::FroudeHeight::mean:
      return "mean";
    case measure::FroudeHeight::max:
      return "max";
    case measure::FroudeHeight::rear:
      return "rear";
  }
  return "?";
}

}  // namespace runout::crosscheck
