// Darcy permeability of a window of a grain packing, for either grain-fluid coupling of the collapse (PSM or
// interpolated bounce-back on a hydrodynamic radius), the discs fixed (`runout fluid permeability`,
// docs/VALIDATION.md, "Permeability of prepared columns").
//
// Set-up (lattice units, cell (i, j) = [i, i+1] x [j, j+1]): the window, nx x ny cells, between two fluid
// buffers of `buffer` cells each along x; x periodic, free-slip at the window's bottom and top. A uniform
// body force g along x acts on the fluid (Guo forcing; in a PSM cell on its fluid part, weight 1 - B).
// - y: free slip is a mirror plane, so the domain is the window mirrored about its bottom and top edges:
//   discs crossing those edges are cut exactly there (the lattice ends at the edge), as the window cuts them.
// - x: a cut window is not periodic (the grains at its left and right edges do not match). The grains whose
//   centres lie inside the window are kept whole (they protrude into the buffers); plug flow in a buffer
//   between free-slip walls has no viscous resistance, so the buffers only carry the fluid round. Their
//   fluid's share of the body force reaches the packing as a pressure drop: the total force on the fluid,
//   g F_total (F_total the fluid weight of the domain: fluid nodes, or sum of 1 - B), is taken by the grains'
//   drag, which in a homogeneous packing is proportional to the number of grains, i.e. to the window's length
//   (centres counted). The equivalent body force on the packing alone is therefore
//     g_eq = g F_total / (F_total - 2 buffer ny),
//   and k_whole = nu U / g_eq, U the superficial velocity of the window plus buffers (the flux per height
//   is the same through every cross-section). That leaves the faces: the flow contracts from the buffer's
//   plug flow into the pores and expands again, a resistance of the faces, not of the packing (k_whole is
//   3.5-11 % low on a square array 4-8 unit cells long, docs/VALIDATION.md).
//   So k is measured on the interior only, as a pressure-tap experiment does: the macroscopic pressure
//   gradient dp/dx is the least-squares slope of the fluid-averaged pressure of the node columns more than
//   `interior_margin` cells inside either face, and k = nu U / (g - dp/dx) (Darcy with body force and
//   pressure gradient, rho = 1).
// - Superficial velocity: the mean over all cells of the fluid velocity, (1 - B) u in a PSM cell (the PSM
//   mixture velocity with the solid at rest), 0 in a covered ibb node.
// - Steady state: U changes by less than `steady_tolerance` (relative) over `steady_interval` steps.
#pragma once

#include <string>
#include <vector>

#include "lbmcore/config.hpp"

namespace runout::fluid {

enum class PermeabilityCoupling { kPsm, kIbb };
std::string to_string(PermeabilityCoupling c);

/// A disc in lattice units (cells), relative to the window's lower-left corner.
struct LatticeDisc {
  double x = 0.0;
  double y = 0.0;
  double r = 0.0;
};

struct PermeabilityOptions {
  PermeabilityCoupling coupling = PermeabilityCoupling::kPsm;
  /// Hydrodynamic radius / grain radius (the covered disc of either coupling); no default here: the
  /// caller gives it (runout fluid permeability takes the case table's, water.hydrodynamic_radius_factor).
  double radius_ratio = 0.0;
  lbm::CollisionConfig collision;  ///< operator, tau, MRT rates, LES
  /// Body force density along x (lattice units). Small: the pore Reynolds number must stay << 1 (Darcy).
  double body_force = 1e-8;
  /// Fluid buffer on each side of the window along x (cells); 0 with `periodic_window` only.
  int buffer = 0;
  /// The window itself is periodic along x (a periodic array): no buffers, the discs wrap around.
  bool periodic_window = false;
  /// Columns left out of the interior pressure gradient at each face of the window (cells).
  double interior_margin = 0.0;
  /// Free slip (mirror) at the window's bottom and top; false: periodic along y (a periodic array).
  bool free_slip_y = true;
  double steady_tolerance = 1e-5;
  long steady_interval = 500;
  long max_steps = 2000000;
};

struct PermeabilityResult {
  double k = 0.0;                  ///< permeability from the interior gradient, cells^2
  double k_whole = 0.0;            ///< nu U / g_eq: the whole window, faces included, cells^2
  double pressure_gradient = 0.0;  ///< interior dp/dx (0 for a periodic window)
  double interior_force = 0.0;     ///< g - dp/dx
  int interior_columns = 0;
  double superficial_velocity = 0.0;         ///< U, lattice
  double equivalent_force = 0.0;             ///< g_eq (= g without buffers)
  double nu = 0.0;                           ///< lattice viscosity (tau - 1/2) / 3
  double fluid_weight = 0.0;                 ///< F_total: fluid nodes, or sum over cells of 1 - B
  double hydrodynamic_solid_fraction = 0.0;  ///< 1 - fluid weight / cells, over the window alone
  double reynolds = 0.0;                     ///< U 2 R_mean / nu (R_mean the mean hydrodynamic radius)
  long steps = 0;
  bool steady = false;
  double last_change = 0.0;  ///< relative change of U over the last interval
  int domain_nx = 0, domain_ny = 0;
  double wall_s = 0.0;
};

/// Runs the measurement on discs given relative to the window (nx x ny cells). Throws
/// std::invalid_argument on a bad set-up (sizes, radius ratio, no discs) and lbm::InstabilityError when the
/// run blows up.
PermeabilityResult measure_permeability(const std::vector<LatticeDisc>& discs, int nx, int ny,
                                        const PermeabilityOptions& options);

/// The grains of a window, metres in, lattice out: those whose centre lies in [x0, x0 + w) along x and whose
/// disc reaches into [y0, y0 + h) along y, shifted to the window's corner and divided by dx.
struct WindowGrains {
  std::vector<LatticeDisc> discs;
  int nx = 0, ny = 0;           ///< window cells (w / dx and h / dx, rounded)
  double solid_fraction = 0.0;  ///< area of the grains (full radius) inside the window / window area
  double mean_radius = 0.0;     ///< mean radius of the grains whose centre is inside, cells
};
struct GrainDisc {
  double x = 0.0, y = 0.0, r = 0.0;  ///< metres
};
WindowGrains window_grains(const std::vector<GrainDisc>& grains, double x0, double y0, double w, double h,
                           double dx);

}  // namespace runout::fluid
