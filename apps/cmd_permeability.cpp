// `runout fluid permeability --column FILE --dx-m DX ...`: Darcy permeability of windows of a grain list
// (any layout column.from_file reads) for each coupling, hydrodynamic radius ratio and tau asked for
// (fluid/permeability.hpp for the set-up, docs/VALIDATION.md for the measured table). Bad input -> exit 2
// naming the option and the value, nothing written.
#include "apps/cmd_permeability.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "case/column_file.hpp"
#include "common/errors.hpp"
#include "fluid/permeability.hpp"
#include "lammps-fix/lbm_psm_params.hpp"
#include "lbmcore/errors.hpp"

namespace runout::cli {
namespace {

struct PermeabilityCli {
  std::string column;
  double dx_m = 0.0;
  std::vector<std::string> windows;  // "x0,y0,w,h"
  bool fractions = false;
  std::vector<std::string> couplings{"psm", "ibb"};
  std::vector<double> radius_ratios{lbm_psm_defaults().hradius};  // the case table's (the paper's 0.8)
  std::vector<double> taus{0.504};
  bool les = false;
  double smagorinsky = lbm_psm_defaults().smagorinsky;
  double buffer_radii = 2.0;
  double margin_radii = 2.0;
  double body_force = 2e-9;
  double tolerance = 1e-5;
  long interval = 500;
  long max_steps = 2000000;
  std::string json_path;
};

struct Window {
  double x0, y0, w, h;  // metres
  std::string text;
};

Window parse_window(const std::string& text, bool fractions, double length, double height) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x))
      throw InputError("--window", text, "four numbers x0,y0,w,h");
    v.push_back(x);
  }
  if (v.size() != 4) throw InputError("--window", text, "four numbers x0,y0,w,h");
  if (v[2] <= 0 || v[3] <= 0) throw InputError("--window", text, "w and h > 0");
  if (fractions) {
    for (double x : v)
      if (x < 0 || x > 1) throw InputError("--window", text, "fractions of the column's L_i, H_i in [0, 1]");
    return {v[0] * length, v[1] * height, v[2] * length, v[3] * height, text};
  }
  return {v[0], v[1], v[2], v[3], text};
}

int run_permeability(const PermeabilityCli& o) {
  using nlohmann::json;
  ColumnFile column;
  std::vector<Window> windows;
  std::vector<fluid::PermeabilityCoupling> couplings;
  try {
    if (o.column.empty()) throw InputError("--column", "(missing)", "a grain list (CSV x,y,r in metres)");
    if (!(o.dx_m > 0)) throw InputError("--dx-m", std::to_string(o.dx_m), "> 0");
    for (const std::string& c : o.couplings) {
      if (c == "psm") {
        couplings.push_back(fluid::PermeabilityCoupling::kPsm);
      } else if (c == "ibb") {
        couplings.push_back(fluid::PermeabilityCoupling::kIbb);
      } else {
        throw InputError("--coupling", c, "psm or ibb");
      }
    }
    for (double r : o.radius_ratios)
      if (!(r > 0 && r <= 1)) throw InputError("--radius-ratio", std::to_string(r), "in (0, 1]");
    for (double t : o.taus)
      if (!(t > 0.5001 && t <= 10)) throw InputError("--tau", std::to_string(t), "in (0.5001, 10]");
    try {
      column = read_column_file(o.column);
    } catch (const InputError& e) {
      throw InputError("--column", o.column, e.what());
    }
    if (o.windows.empty()) throw InputError("--window", "(missing)", "at least one window x0,y0,w,h");
    for (const std::string& w : o.windows) {
      windows.push_back(parse_window(w, o.fractions, column.length, column.height));
      if (std::lround(windows.back().w / o.dx_m) < 8 || std::lround(windows.back().h / o.dx_m) < 8)
        throw InputError("--window", w, "at least 8 x 8 cells at --dx-m");
    }
  } catch (const InputError& e) {
    std::cerr << "runout: error: fluid permeability: " << e.what() << "\n";
    return kExitBadInput;
  }

  std::vector<fluid::GrainDisc> grains;
  for (const auto& d : column.discs) grains.push_back({d.x, d.y, d.r});
  json out = {
      {"column", o.column},
      {"column_sha256", column.sha256},
      {"grains", grains.size()},
      {"dx_m", o.dx_m},
      {"set_up",
       "window between fluid buffers of " + std::to_string(o.buffer_radii) +
           " mean radii along x (x periodic), free slip at its bottom and top; discs fixed; MRT; body "
           "force g along x; k = nu U / (g - dp/dx), dp/dx the pressure gradient of the interior, " +
           std::to_string(o.margin_radii) + " mean radii inside the faces (fluid/permeability.hpp)"},
      {"body_force", o.body_force},
      {"steady_tolerance", o.tolerance},
      {"steady_interval", o.interval},
      {"les", o.les},
      {"windows", json::array()}};
  std::cout << "window            phi    R_mean  coupling ratio tau     k[cells^2]  k/R^2     phi_h  Re      "
               "steps   steady\n";
  int status = kExitOk;
  for (const Window& w : windows) {
    const fluid::WindowGrains wg = fluid::window_grains(grains, w.x0, w.y0, w.w, w.h, o.dx_m);
    json jw = {{"window", w.text},
               {"x0_m", w.x0},
               {"y0_m", w.y0},
               {"w_m", w.w},
               {"h_m", w.h},
               {"nx", wg.nx},
               {"ny", wg.ny},
               {"grains", wg.discs.size()},
               {"solid_fraction", wg.solid_fraction},
               {"mean_radius_cells", wg.mean_radius},
               {"runs", json::array()}};
    for (const auto coupling : couplings)
      for (const double tau : o.taus)
        for (const double ratio : o.radius_ratios) {
          fluid::PermeabilityOptions po;
          po.coupling = coupling;
          po.radius_ratio = ratio;
          po.collision.op = lbm::Operator::kMrt;
          po.collision.tau = tau;
          po.collision.les = o.les;
          po.collision.smagorinsky = o.smagorinsky;
          po.body_force = o.body_force;
          po.buffer = static_cast<int>(std::ceil(o.buffer_radii * wg.mean_radius));
          po.interior_margin = o.margin_radii * wg.mean_radius;
          po.steady_tolerance = o.tolerance;
          po.steady_interval = o.interval;
          po.max_steps = o.max_steps;
          try {
            const fluid::PermeabilityResult r = fluid::measure_permeability(wg.discs, wg.nx, wg.ny, po);
            const double r2 = wg.mean_radius * wg.mean_radius;
            std::cout << std::left << std::setw(17) << w.text << " " << std::fixed << std::setprecision(3)
                      << wg.solid_fraction << "  " << std::setprecision(2) << std::setw(6) << wg.mean_radius
                      << "  " << std::setw(8) << fluid::to_string(coupling) << " " << ratio << "  "
                      << std::setprecision(3) << tau << "  " << std::scientific << std::setprecision(4) << r.k
                      << "  " << r.k / r2 << "  " << std::fixed << std::setprecision(3)
                      << r.hydrodynamic_solid_fraction << "  " << std::scientific << std::setprecision(1)
                      << r.reynolds << "  " << std::defaultfloat << r.steps << "  " << r.steady << std::endl;
            if (!r.steady) status = kExitFailed;
            jw["runs"].push_back({{"coupling", fluid::to_string(coupling)},
                                  {"radius_ratio", ratio},
                                  {"tau", tau},
                                  {"k_cells2", r.k},
                                  {"k_R2", r.k / r2},
                                  {"k_m2", r.k * o.dx_m * o.dx_m},
                                  {"k_whole_cells2", r.k_whole},
                                  {"pressure_gradient", r.pressure_gradient},
                                  {"interior_columns", r.interior_columns},
                                  {"superficial_velocity", r.superficial_velocity},
                                  {"equivalent_force", r.equivalent_force},
                                  {"hydrodynamic_solid_fraction", r.hydrodynamic_solid_fraction},
                                  {"reynolds", r.reynolds},
                                  {"steps", r.steps},
                                  {"steady", r.steady},
                                  {"last_change", r.last_change},
                                  {"buffer_cells", po.buffer},
                                  {"domain", {r.domain_nx, r.domain_ny}},
                                  {"wall_s", r.wall_s}});
          } catch (const std::invalid_argument& e) {
            std::cerr << "runout: error: fluid permeability: --window = " << w.text << ": " << e.what()
                      << "\n";
            return kExitBadInput;
          } catch (const lbm::InstabilityError& e) {
            std::cerr << "runout: fluid permeability: unstable (" << w.text << ", "
                      << fluid::to_string(coupling) << ", ratio " << ratio << ", tau " << tau
                      << "): " << e.what() << "\n";
            return kExitFailed;
          }
        }
    out["windows"].push_back(jw);
  }
  if (!o.json_path.empty()) {
    std::ofstream f(o.json_path);
    f << out.dump(2) << "\n";
    if (!f) {
      std::cerr << "runout: fluid permeability: cannot write " << o.json_path << "\n";
      return kExitFailed;
    }
  }
  return status;
}

}  // namespace

Command add_fluid_permeability(CLI::App& fluid) {
  auto o = std::make_shared<PermeabilityCli>();
  Command c;
  c.app = fluid.add_subcommand(
      "permeability",
      "Darcy permeability of windows of a grain list by coupling, hydrodynamic radius and tau (discs fixed; "
      "docs/VALIDATION.md)");
  c.app->add_option("--column", o->column, "grain list (CSV x,y,r in m, or the authors' layouts)")
      ->required();
  c.app->add_option("--dx-m", o->dx_m, "lattice spacing [m] (the case's water.dx_m)")
      ->required()
      ->check(finite_number());
  c.app->add_option("--window", o->windows, "x0,y0,w,h in m (or fractions with --fractions); repeatable")
      ->required();
  c.app->add_flag("--fractions", o->fractions, "--window values are fractions of the column's L_i and H_i");
  c.app->add_option("--coupling", o->couplings, "psm and/or ibb")->delimiter(',');
  c.app->add_option("--radius-ratio", o->radius_ratios, "hydrodynamic radius / grain radius, list")
      ->delimiter(',')
      ->check(finite_number());
  c.app->add_option("--tau", o->taus, "relaxation times, list (MRT)")->delimiter(',')->check(finite_number());
  c.app->add_flag("--les", o->les, "Smagorinsky LES on top of MRT (as the quick study's runs)");
  c.app->add_option("--smagorinsky", o->smagorinsky, "Smagorinsky constant")->check(finite_number());
  c.app->add_option("--buffer-radii", o->buffer_radii, "fluid buffer each side along x, in mean radii")
      ->check(finite_number())
      ->check(CLI::Range(1.0, 100.0));
  c.app
      ->add_option("--margin-radii", o->margin_radii,
                   "columns left out of the interior pressure gradient at each face, in mean radii")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 100.0));
  c.app->add_option("--body-force", o->body_force, "body force density along x (lattice units)")
      ->check(finite_number())
      ->check(CLI::Range(1e-14, 1e-4));
  c.app->add_option("--tolerance", o->tolerance, "steady: relative change of U over --interval steps")
      ->check(finite_number())
      ->check(CLI::Range(1e-12, 0.1));
  c.app->add_option("--interval", o->interval, "steps between steady checks")
      ->check(CLI::Range(1L, 1000000L));
  c.app->add_option("--max-steps", o->max_steps, "step limit (exit 1 when not steady by then)")
      ->check(CLI::Range(1L, 1000000000L));
  c.app->add_option("--json", o->json_path, "write the results as JSON to this file");
  c.needs_mpi = false;
  c.run = [o] { return run_permeability(*o); };
  return c;
}

}  // namespace runout::cli
