// The keywords of `fix ID group lbm/psm keyword value ...` (docs/fix_lbm_psm.md) as one table, parsed
// into LbmPsmParams and rendered back (to_args), and the fluid set-up they imply (lattice units,
// sub-cycling ratio, solver configuration). Plain C++ over lbmcore: no LAMMPS here (target
// runout_fix_params), so the parsing, the rendering and the refusals are unit-tested without a LAMMPS
// instance and the LAMMPS-free case model (case/fluid_plan.hpp) builds its fix from the same table.
// Errors are std::invalid_argument naming the keyword and the value.
//
// Defaults: one source each. The keyword table (lbm_psm_params.cpp) holds the bare fix's defaults, what a
// LAMMPS user who omits a keyword gets (lbm_psm_defaults(); docs/fix_lbm_psm.md quotes them and a test
// checks it). A runout case sets every keyword it has a parameter for from the case table (case/case_spec)
// and takes the rest (origin, xbound, ybound, vlimit) from lbm_psm_defaults().
#pragma once

#include <string>
#include <vector>

#include "lbmcore/config.hpp"
#include "lbmcore/psm.hpp"
#include "lbmcore/units.hpp"

namespace runout {

enum class FluidBound { wall, periodic };
/// How grains and fluid are coupled: partially saturated cells (lbmcore psm.hpp) or moving discs by
/// interpolated bounce-back (lbmcore ibb.hpp, the authors' choice).
enum class FluidCoupling { psm, ibb };

/// The fix's parameters. A value-initialised LbmPsmParams is all zeros (and the first enumerators), not the
/// fix's defaults: start from lbm_psm_defaults() or parse_lbm_psm_args.
struct LbmPsmParams {
  double dx = 0.0;            // lattice spacing [m] (required)
  int nx = 0, ny = 0;         // cells (required)
  double x0 = 0.0, y0 = 0.0;  // physical position of the lattice's lower-left corner [m]
  double rho = 0.0;           // fluid density [kg/m^3]
  double nu = 0.0;            // kinematic viscosity [m^2/s]
  double tau = 0.0;           // relaxation time (the fluid step follows); 0: not given ...
  int substeps = 0;           // ... or the DEM steps per fluid step (tau follows); 0: not given
  lbm::Operator op{};
  bool les = false;
  double smagorinsky = 0.0;
  double hradius = 0.0;  // hydrodynamic radius / grain radius
  double umax = 0.0;     // largest expected flow speed [m/s], checked against the limit (0: not)
  FluidBound xbound{}, ybound{};
  double buoyancy_g = 0.0;  // g [m/s^2] of the buoyancy rho_w pi r^2 g (0: none)
  int check = 0;            // stability check every this many fluid steps
  lbm::PsmWeighting weighting{};
  lbm::Precision precision{};
  double max_lattice_velocity = 0.0;  // a lattice speed above this stops the run (instability)
  FluidCoupling coupling{};
};

/// One keyword: name, the values it takes (for messages and docs), what it means, and the words of its
/// default (nullptr: required, or one of tau/substeps).
struct LbmPsmKeyword {
  const char* name;
  const char* values;
  const char* meaning;
  const char* default_words;
};
const std::vector<LbmPsmKeyword>& lbm_psm_keywords();

/// The bare fix's defaults: every keyword's default words of the table, parsed (dx, size, tau and
/// substeps stay 0: not given).
const LbmPsmParams& lbm_psm_defaults();

/// Parses the keyword/value words after `fix ID group lbm/psm`, starting from lbm_psm_defaults(). Throws
/// std::invalid_argument, e.g. "keyword tau: needs a number > 0.5, got 'x'".
LbmPsmParams parse_lbm_psm_args(const std::vector<std::string>& words);

/// The keyword/value words of `p`, in the table's order, such that parse_lbm_psm_args(to_args(p)) == p for
/// every field. Numbers are written with 17 significant digits (num(), %.17g), which read back to the same
/// double. origin, xbound, ybound and vlimit are written only when they differ from the fix's default (the
/// parser restores the default), tau only when > 0, substeps only when > 0; every other keyword always,
/// so that the command of a case reads as it always has in the run's LAMMPS log.
std::vector<std::string> to_args(const LbmPsmParams& p);

/// The fix's words of its choice keywords (the same words parse_lbm_psm_args reads). Throw
/// std::invalid_argument naming the keyword and the word otherwise.
lbm::Operator lbm_psm_collision(const std::string& word);
lbm::PsmWeighting lbm_psm_weighting(const std::string& word);
lbm::Precision lbm_psm_precision(const std::string& word);
FluidCoupling lbm_psm_coupling(const std::string& word);

/// What the parameters and the DEM time step imply.
struct LbmPsmSetup {
  lbm::Units units;
  int substeps = 1;  // DEM steps per fluid step
  lbm::SolverConfig config;
};

/// Units from lbmcore (refusing tau or the lattice velocity of umax outside the operator's limits), the
/// sub-cycling ratio and the solver configuration. With tau, the fluid step must be a whole number of DEM
/// steps (to 1e-9); with substeps, the fluid step is substeps * dt_dem and tau follows.
LbmPsmSetup make_lbm_psm_setup(const LbmPsmParams& p, double dt_dem);

/// The DEM step to use below dt_dem_max so that a fluid step of relaxation time tau (dx, nu) is a whole
/// number of DEM steps: dt_fluid / ceil(dt_fluid / dt_dem_max). Sets *substeps.
double dem_step_for_fluid(double tau, double dx, double nu, double dt_dem_max, int* substeps);

}  // namespace runout
