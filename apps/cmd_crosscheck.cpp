// `runout crosscheck --ours STATE.csv --theirs FILE.dat --initial INI`: two grain states at one time side
// by side (issue 16, point 3; case/crosscheck.hpp, docs/METRICS.md "Cross-check of two states"), and the
// Froude number of each over a grid of constructions (point 7). Either state may be ours or the authors'.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/commands.hpp"
#include "case/crosscheck.hpp"
#include "common/errors.hpp"

namespace runout::cli {
namespace {

struct Args {
  std::string ours, theirs, initial;
  bool json = false, froude_grid = false;
  double mean_diameter = 0.0;  // > 0: instead of the initial state's
  crosscheck::Options options;
};

nlohmann::json summary_json(const crosscheck::Summary& s) {
  return {{"grains", s.grains},
          {"front_walls_norm", s.front_walls},
          {"front_main_norm", s.front_main},
          {"furthest_norm", s.furthest},
          {"ke_norm", s.ke_norm},
          {"speed_q10_m_s", s.speed_q10},
          {"speed_q50_m_s", s.speed_q50},
          {"speed_q90_m_s", s.speed_q90},
          {"speed_q99_m_s", s.speed_q99},
          {"front_fx_hydro_N_m", s.front_fx},
          {"front_fy_hydro_N_m", s.front_fy},
          {"front_grains", s.front_grains}};
}

nlohmann::json froude_json(const crosscheck::State& s, const crosscheck::Initial& ini,
                           const crosscheck::Options& o) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& c : crosscheck::froude_grid()) {
    const measure::FroudeSample f = crosscheck::froude_of(s, ini, c, o);
    rows.push_back({{"window_diameters", c.window_diameters},
                    {"velocity", crosscheck::to_string(c.velocity)},
                    {"height", crosscheck::to_string(c.height)},
                    {"density", c.reduced_density ? "reduced" : "mixture"},
                    {"U_m_s", f.velocity},
                    {"H_m", f.thickness},
                    {"rho_d_kg_m3", f.mixture_density},
                    {"froude", f.froude}});
  }
  return rows;
}

int run(const Args& a) {
  nlohmann::json out;
  try {
    const crosscheck::State ini_state = crosscheck::read_state(a.initial);
    crosscheck::Initial ini = crosscheck::initial_of(ini_state, a.options.density, a.options.g);
    if (a.mean_diameter > 0.0) ini.mean_diameter = a.mean_diameter;
    out["initial"] = {{"file", a.initial},
                      {"L_i_m", ini.L_i},
                      {"H_i_m", ini.H_i},
                      {"E_0_J", ini.E_0},
                      {"E_0", "sum m g y at t = 0, full weight"},
                      {"mean_diameter_m", ini.mean_diameter}};
    std::vector<std::pair<std::string, std::string>> sides;
    if (!a.ours.empty()) sides.emplace_back("ours", a.ours);
    if (!a.theirs.empty()) sides.emplace_back("theirs", a.theirs);
    std::vector<std::vector<double>> speeds;
    for (const auto& [name, path] : sides) {
      const crosscheck::State s = crosscheck::read_state(path);
      const crosscheck::Summary m = crosscheck::summarise(s, ini, a.options);
      out[name] = summary_json(m);
      out[name]["file"] = path;
      if (a.froude_grid) out[name]["froude"] = froude_json(s, ini, a.options);
      speeds.push_back(m.speeds);
    }
    if (speeds.size() == 2) out["speed_ks_distance"] = crosscheck::ks_distance(speeds[0], speeds[1]);
  } catch (const InputError& e) {
    std::cerr << "runout: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  const char* names[][2] = {{"front_walls_norm", "front, >= 3 contacts, walls counted ((x - L_i)/L_i)"},
                            {"front_main_norm", "front, >= 3 main-mass grain contacts ((x - L_i)/L_i)"},
                            {"furthest_norm", "furthest grain ((x - L_i)/L_i)"},
                            {"ke_norm", "KE / E_0 (E_0 full weight)"},
                            {"speed_q10_m_s", "grain speed, 10 % quantile [m/s]"},
                            {"speed_q50_m_s", "grain speed, median [m/s]"},
                            {"speed_q90_m_s", "grain speed, 90 % quantile [m/s]"},
                            {"speed_q99_m_s", "grain speed, 99 % quantile [m/s]"},
                            {"front_fx_hydro_N_m", "mean hydrodynamic fx, front window [N/m]"},
                            {"front_fy_hydro_N_m", "mean hydrodynamic fy, front window [N/m]"},
                            {"front_grains", "grains in the front window"}};
  std::printf("%-56s %14s %14s\n", "quantity", "ours", "theirs");
  for (const auto& n : names) {
    std::printf("%-56s", n[1]);
    for (const char* side : {"ours", "theirs"})
      if (out.contains(side))
        std::printf(" %14.6g", out[side][n[0]].get<double>());
      else
        std::printf(" %14s", "-");
    std::printf("\n");
  }
  if (out.contains("speed_ks_distance"))
    std::printf("%-56s %14.6g\n", "two-sample KS distance of the grain speeds",
                out["speed_ks_distance"].get<double>());
  if (a.froude_grid)
    for (const char* side : {"ours", "theirs"}) {
      if (!out.contains(side)) continue;
      std::printf("\nFroude number, %s (window [d], U, H, density: Fr_d  U [m/s]  H [m])\n", side);
      for (const auto& r : out[side]["froude"])
        std::printf("%4.0f %-13s %-5s %-8s %8.4f %9.4f %9.5f\n", r["window_diameters"].get<double>(),
                    r["velocity"].get<std::string>().c_str(), r["height"].get<std::string>().c_str(),
                    r["density"].get<std::string>().c_str(), r["froude"].get<double>(),
                    r["U_m_s"].get<double>(), r["H_m"].get<double>());
    }
  return kExitOk;
}

}  // namespace

Command add_crosscheck(CLI::App& app) {
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("crosscheck",
                             "Two grain states side by side (ours: OUT/grain_states/*.csv; the authors' "
                             "28-column state), and their Froude numbers by construction");
  c.app->add_option("--ours", a->ours, "a grain state (our CSV or the authors' format)");
  c.app->add_option("--theirs", a->theirs, "a second grain state (our CSV or the authors' format)");
  c.app->add_option("--initial", a->initial, "the t = 0 state both started from (L_i, H_i, E_0)")->required();
  c.app->add_flag("--json", a->json, "JSON instead of the table");
  c.app->add_flag(
      "--froude-grid", a->froude_grid,
      "Fr_d by window (5-40 d) x U (mean, front_grain, max, mass_weighted) x H (mean, max, rear) x "
      "density ratio (mixture rho_d/rho_w, reduced rho_d/rho_w - 1)");
  c.app->add_option("--density", a->options.density, "grain density [kg/m^3]")
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  c.app
      ->add_option("--mean-diameter", a->mean_diameter,
                   "mean grain diameter [m] of the windows (default: the initial state's; a run uses its "
                   "radius distribution's mean, 1.4 mm for beta(4,4) on 0.5-0.9 mm)")
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  c.app
      ->add_option("--force-window", a->options.force_window_diameters,
                   "window behind the front for the mean hydrodynamic force [mean diameters]")
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  c.needs_mpi = false;
  c.run = [a] {
    if (a->ours.empty() && a->theirs.empty()) {
      std::cerr << "runout: error: crosscheck: give --ours and/or --theirs\n";
      return kExitBadInput;
    }
    return run(*a);
  };
  return c;
}

}  // namespace runout::cli
