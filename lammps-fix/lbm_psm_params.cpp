#include "lammps-fix/lbm_psm_params.hpp"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "lbmcore/errors.hpp"

namespace runout {

namespace {

using Words = std::vector<std::string>;

[[noreturn]] void bad(const std::string& keyword, const std::string& need, const std::string& got) {
  throw std::invalid_argument("keyword " + keyword + ": needs " + need + ", got '" + got + "'");
}

double number(const std::string& keyword, const std::string& text, double lo, bool lo_open,
              const std::string& need) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)))
    bad(keyword, need, text);
  return v;
}

int integer(const std::string& keyword, const std::string& text, int lo, const std::string& need) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > 1000000000L) bad(keyword, need, text);
  return static_cast<int>(v);
}

bool yes_no(const std::string& keyword, const std::string& text) {
  if (text == "yes") return true;
  if (text == "no") return false;
  bad(keyword, "yes or no", text);
}

/// The words of a choice keyword and the values they stand for: read and written from the same list.
template <class E>
struct Choice {
  const char* word;
  E value;
};
template <class E, std::size_t N>
E choose(const std::string& keyword, const Choice<E> (&choices)[N], const std::string& need,
         const std::string& text) {
  for (const Choice<E>& c : choices)
    if (text == c.word) return c.value;
  bad(keyword, need, text);
}
template <class E, std::size_t N>
std::string word_of(const Choice<E> (&choices)[N], E value) {
  for (const Choice<E>& c : choices)
    if (c.value == value) return c.word;
  return "?";  // not reached: every enumerator has its word
}
constexpr Choice<lbm::Operator> kCollisions[] = {
    {"bgk", lbm::Operator::kBgk}, {"trt", lbm::Operator::kTrt}, {"mrt", lbm::Operator::kMrt}};
constexpr Choice<FluidBound> kBounds[] = {{"wall", FluidBound::wall}, {"periodic", FluidBound::periodic}};
constexpr Choice<lbm::PsmWeighting> kWeightings[] = {{"nt", lbm::PsmWeighting::kNobleTorczynski},
                                                     {"linear", lbm::PsmWeighting::kLinear}};
constexpr Choice<FluidCoupling> kCouplings[] = {{"psm", FluidCoupling::psm}, {"ibb", FluidCoupling::ibb}};
constexpr Choice<lbm::Precision> kPrecisions[] = {{"f64", lbm::Precision::kFloat64},
                                                  {"f32", lbm::Precision::kFloat32}};

/// A double as a command word: 17 significant digits (%.17g), which strtod reads back to the same double.
/// The collapse's other LAMMPS commands use the same form (num in case/dem_setup.cpp).
std::string digits17(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// When to_args writes a keyword: always, or only when its value differs from the fix's default (tau and
/// substeps have none: written when given).
enum class Render { always, unless_default };

struct Entry {
  LbmPsmKeyword doc;
  int nvalues;
  std::function<void(LbmPsmParams&, const Words&)> apply;  // the values after the keyword
  std::function<Words(const LbmPsmParams&)> render;        // and back
  Render when;
};

// The keywords in the order to_args writes them. Defaults are the words after the meaning; the docs quote
// them (test LbmPsmParams.EveryKeywordIsDocumented).
const std::vector<Entry>& table() {
  static const std::vector<Entry> t = {
      {{"dx", "L (m)", "lattice spacing (required)", nullptr},
       1,
       [](LbmPsmParams& p, const Words& v) { p.dx = number("dx", v[0], 0.0, true, "a length > 0"); },
       [](const LbmPsmParams& p) { return Words{digits17(p.dx)}; },
       Render::always},
      {{"size", "nx ny", "cells along x and y (required)", nullptr},
       2,
       [](LbmPsmParams& p, const Words& v) {
         p.nx = integer("size", v[0], 2, "two integers >= 2");
         p.ny = integer("size", v[1], 2, "two integers >= 2");
       },
       [](const LbmPsmParams& p) {
         return Words{std::to_string(p.nx), std::to_string(p.ny)};
       },
       Render::always},
      {{"origin", "x0 y0 (m)", "position of the lattice's lower-left corner", "0 0"},
       2,
       [](LbmPsmParams& p, const Words& v) {
         p.x0 = number("origin", v[0], -1e300, false, "two numbers");
         p.y0 = number("origin", v[1], -1e300, false, "two numbers");
       },
       [](const LbmPsmParams& p) {
         return Words{digits17(p.x0), digits17(p.y0)};
       },
       Render::unless_default},
      {{"rho", "rho (kg/m^3)", "fluid density", "1000"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.rho = number("rho", v[0], 0.0, true, "a density > 0"); },
       [](const LbmPsmParams& p) { return Words{digits17(p.rho)}; },
       Render::always},
      {{"nu", "nu (m^2/s)", "kinematic viscosity", "1e-6"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.nu = number("nu", v[0], 0.0, true, "a viscosity > 0"); },
       [](const LbmPsmParams& p) { return Words{digits17(p.nu)}; },
       Render::always},
      {{"tau", "tau", "relaxation time; the fluid step is (tau - 1/2) dx^2 / (3 nu) (one of tau, substeps)",
        nullptr},
       1,
       [](LbmPsmParams& p, const Words& v) { p.tau = number("tau", v[0], 0.5, true, "a number > 0.5"); },
       [](const LbmPsmParams& p) { return Words{digits17(p.tau)}; },
       Render::unless_default},
      {{"substeps", "N", "DEM steps per fluid step; the fluid step is N dt_DEM and tau follows", nullptr},
       1,
       [](LbmPsmParams& p, const Words& v) { p.substeps = integer("substeps", v[0], 1, "an integer >= 1"); },
       [](const LbmPsmParams& p) { return Words{std::to_string(p.substeps)}; },
       Render::unless_default},
      {{"collision", "bgk|trt|mrt", "collision operator (the default is the paper's)", "mrt"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.op = lbm_psm_collision(v[0]); },
       [](const LbmPsmParams& p) { return Words{word_of(kCollisions, p.op)}; },
       Render::always},
      {{"les", "yes|no", "Smagorinsky subgrid model", "no"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.les = yes_no("les", v[0]); },
       [](const LbmPsmParams& p) { return Words{p.les ? "yes" : "no"}; },
       Render::always},
      {{"smagorinsky", "C", "Smagorinsky constant", "0.1"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.smagorinsky = number("smagorinsky", v[0], 0.0, true, "a number > 0");
       },
       [](const LbmPsmParams& p) { return Words{digits17(p.smagorinsky)}; },
       Render::always},
      {{"hradius", "f", "hydrodynamic radius / grain radius (the default is the paper's)", "0.8"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.hradius = number("hradius", v[0], 0.0, true, "a factor in (0, 1]");
         if (p.hradius > 1.0) bad("hradius", "a factor in (0, 1]", v[0]);
       },
       [](const LbmPsmParams& p) { return Words{digits17(p.hradius)}; },
       Render::always},
      {{"umax", "U (m/s)", "largest expected flow speed, refused above the operator's lattice-velocity limit",
        "0"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.umax = number("umax", v[0], 0.0, false, "a speed >= 0"); },
       [](const LbmPsmParams& p) { return Words{digits17(p.umax)}; },
       Render::always},
      {{"xbound", "wall|periodic", "fluid boundaries at x = x0 and x0 + nx dx", "wall"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.xbound = choose("xbound", kBounds, "wall or periodic", v[0]);
       },
       [](const LbmPsmParams& p) { return Words{word_of(kBounds, p.xbound)}; },
       Render::unless_default},
      {{"ybound", "wall|periodic", "fluid boundaries at y = y0 and y0 + ny dx", "wall"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.ybound = choose("ybound", kBounds, "wall or periodic", v[0]);
       },
       [](const LbmPsmParams& p) { return Words{word_of(kBounds, p.ybound)}; },
       Render::unless_default},
      {{"buoyancy", "g (m/s^2)", "adds rho pi r^2 g upward to every disc of the group (0: none)", "0"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.buoyancy_g = number("buoyancy", v[0], 0.0, false, "an acceleration >= 0");
       },
       [](const LbmPsmParams& p) { return Words{digits17(p.buoyancy_g)}; },
       Render::always},
      {{"weighting", "nt|linear", "PSM weighting (nt: Noble & Torczynski 1998)", "nt"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.weighting = lbm_psm_weighting(v[0]); },
       [](const LbmPsmParams& p) { return Words{word_of(kWeightings, p.weighting)}; },
       Render::always},
      {{"coupling", "psm|ibb",
        "psm: partially saturated cells (weighting applies); ibb: moving discs by interpolated bounce-back "
        "(the authors' coupling, with hradius 0.85 in their code)",
        "psm"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.coupling = lbm_psm_coupling(v[0]); },
       [](const LbmPsmParams& p) { return Words{word_of(kCouplings, p.coupling)}; },
       Render::unless_default},
      {{"check", "N", "stability check every N fluid steps", "100"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.check = integer("check", v[0], 1, "an integer >= 1"); },
       [](const LbmPsmParams& p) { return Words{std::to_string(p.check)}; },
       Render::always},
      {{"vlimit", "u", "lattice speed that stops the run as unstable", "0.35"},
       1,
       [](LbmPsmParams& p, const Words& v) {
         p.max_lattice_velocity = number("vlimit", v[0], 0.0, true, "a lattice speed in (0, 0.577)");
         if (p.max_lattice_velocity >= 1.0 / std::sqrt(3.0))
           bad("vlimit", "a lattice speed in (0, 0.577)", v[0]);
       },
       [](const LbmPsmParams& p) { return Words{digits17(p.max_lattice_velocity)}; },
       Render::unless_default},
      {{"precision", "f64|f32", "population storage", "f64"},
       1,
       [](LbmPsmParams& p, const Words& v) { p.precision = lbm_psm_precision(v[0]); },
       [](const LbmPsmParams& p) { return Words{word_of(kPrecisions, p.precision)}; },
       Render::always},
  };
  return t;
}

Words split(const std::string& text) {
  std::istringstream in(text);
  Words w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

const std::vector<LbmPsmKeyword>& lbm_psm_keywords() {
  static const std::vector<LbmPsmKeyword> docs = [] {
    std::vector<LbmPsmKeyword> d;
    for (const Entry& e : table()) d.push_back(e.doc);
    return d;
  }();
  return docs;
}

lbm::Operator lbm_psm_collision(const std::string& word) {
  return choose("collision", kCollisions, "bgk, trt or mrt", word);
}
lbm::PsmWeighting lbm_psm_weighting(const std::string& word) {
  return choose("weighting", kWeightings, "nt or linear", word);
}
lbm::Precision lbm_psm_precision(const std::string& word) {
  return choose("precision", kPrecisions, "f64 or f32", word);
}
FluidCoupling lbm_psm_coupling(const std::string& word) {
  return choose("coupling", kCouplings, "psm or ibb", word);
}

const LbmPsmParams& lbm_psm_defaults() {
  static const LbmPsmParams defaults = [] {
    LbmPsmParams p;
    for (const Entry& e : table())
      if (e.doc.default_words) e.apply(p, split(e.doc.default_words));
    return p;
  }();
  return defaults;
}

LbmPsmParams parse_lbm_psm_args(const std::vector<std::string>& words) {
  LbmPsmParams p = lbm_psm_defaults();
  bool seen_dx = false, seen_size = false;
  for (std::size_t k = 0; k < words.size();) {
    const std::string& key = words[k];
    const Entry* entry = nullptr;
    for (const Entry& e : table())
      if (key == e.doc.name) entry = &e;
    if (!entry) {
      std::string known;
      for (const Entry& e : table()) known += std::string(known.empty() ? "" : ", ") + e.doc.name;
      throw std::invalid_argument("unknown keyword '" + key + "' (known: " + known + ")");
    }
    if (k + static_cast<std::size_t>(entry->nvalues) >= words.size())
      throw std::invalid_argument("keyword " + key + ": needs " + std::to_string(entry->nvalues) +
                                  " value(s) (" + entry->doc.values + ")");
    const Words values(words.begin() + static_cast<long>(k) + 1,
                       words.begin() + static_cast<long>(k) + 1 + entry->nvalues);
    entry->apply(p, values);
    seen_dx = seen_dx || key == "dx";
    seen_size = seen_size || key == "size";
    k += 1 + static_cast<std::size_t>(entry->nvalues);
  }
  if (!seen_dx) throw std::invalid_argument("keyword dx is required");
  if (!seen_size) throw std::invalid_argument("keyword size is required");
  if ((p.tau > 0.0) == (p.substeps > 0))
    throw std::invalid_argument("give exactly one of the keywords tau and substeps");
  return p;
}

std::vector<std::string> to_args(const LbmPsmParams& p) {
  Words out;
  for (const Entry& e : table()) {
    const Words values = e.render(p);
    if (e.when == Render::unless_default && values == e.render(lbm_psm_defaults())) continue;
    out.push_back(e.doc.name);
    out.insert(out.end(), values.begin(), values.end());
  }
  return out;
}

double dem_step_for_fluid(double tau, double dx, double nu, double dt_dem_max, int* substeps) {
  const double dt_fluid = (tau - 0.5) * dx * dx / (3.0 * nu);
  const int n = std::max(1, static_cast<int>(std::ceil(dt_fluid / dt_dem_max * (1.0 - 1e-12))));
  if (substeps) *substeps = n;
  return dt_fluid / n;
}

LbmPsmSetup make_lbm_psm_setup(const LbmPsmParams& p, double dt_dem) {
  if (!(dt_dem > 0.0)) throw std::invalid_argument("the DEM time step must be > 0, got " + num(dt_dem));
  lbm::UnitsRequest req;
  req.dx = p.dx;
  req.nu = p.nu;
  req.rho = p.rho;
  req.u_max_phys = p.umax;
  int substeps = p.substeps;
  if (p.tau > 0.0) {
    const double dt_fluid = (p.tau - 0.5) * p.dx * p.dx / (3.0 * p.nu);
    const double ratio = dt_fluid / dt_dem;
    substeps = static_cast<int>(std::llround(ratio));
    if (substeps < 1 || std::abs(ratio - substeps) > 1e-9 * ratio) {
      int n = 0;
      const double fit = dem_step_for_fluid(p.tau, p.dx, p.nu, dt_dem, &n);
      throw std::invalid_argument("keyword tau: the fluid step " + num(dt_fluid) + " s (tau " + num(p.tau) +
                                  ") is not a whole number of DEM steps (" + num(dt_dem) + " s, ratio " +
                                  num(ratio) + "); use timestep " + num(fit) + " (" + std::to_string(n) +
                                  " substeps) or the keyword substeps");
    }
    req.dt = dt_fluid;  // N dt_dem to 1e-9: tau exactly as given (0.504 must not round below the limit)
  } else {
    req.dt = substeps * dt_dem;
  }
  LbmPsmSetup s;
  try {
    s.units = lbm::Units::make(req, p.op, p.les);
  } catch (const lbm::ParameterError& e) {
    throw std::invalid_argument(std::string(p.tau > 0.0 ? "keyword tau" : "keyword substeps") +
                                " or umax outside the stability limits of " + lbm::to_string(p.op) +
                                (p.les ? "+LES" : "") + ": " + e.what());
  }
  s.substeps = substeps;
  lbm::SolverConfig& c = s.config;
  c.nx = p.nx;
  c.ny = p.ny;
  c.collision.op = p.op;
  c.collision.tau = s.units.tau();
  c.collision.les = p.les;
  c.collision.smagorinsky = p.smagorinsky;
  const lbm::BoundaryType bx =
      p.xbound == FluidBound::wall ? lbm::BoundaryType::kWall : lbm::BoundaryType::kPeriodic;
  const lbm::BoundaryType by =
      p.ybound == FluidBound::wall ? lbm::BoundaryType::kWall : lbm::BoundaryType::kPeriodic;
  c.boundary[static_cast<int>(lbm::Side::kLeft)].type = bx;
  c.boundary[static_cast<int>(lbm::Side::kRight)].type = bx;
  c.boundary[static_cast<int>(lbm::Side::kBottom)].type = by;
  c.boundary[static_cast<int>(lbm::Side::kTop)].type = by;
  c.check_interval = p.check;
  c.max_lattice_velocity = p.max_lattice_velocity;
  c.precision = p.precision;
  return s;
}

}  // namespace runout
