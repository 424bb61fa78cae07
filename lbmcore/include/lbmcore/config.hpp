// Run-time configuration of a Solver: operator, boundaries, forcing, stability checks.
// Everything is chosen at run time (no #defines), so one binary serves every scene.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace runout::lbm {

enum class Operator { kBgk, kTrt, kMrt };

std::string to_string(Operator op);
/// Parses "bgk", "trt", "mrt"; throws ParameterError naming the value otherwise.
Operator operator_from_string(const std::string& name);

/// MRT relaxation rates of the non-hydrodynamic moments (Lallemand & Luo 2000 basis, as used by
/// Du, Shi & Chen 2006). Numbered as in the paper's code: s2 (energy e), s3 (energy square eps),
/// s5 = s7 (heat fluxes q_x, q_y). s8 = s9 = 1/tau (stresses) follow from tau and are not set here.
struct MrtRates {
  double s_e = 1.5;
  double s_eps = 1.4;
  double s_q = 1.5;
};

struct CollisionConfig {
  Operator op = Operator::kTrt;
  /// Relaxation time of the shear moments: nu = (tau - 1/2) / 3 in lattice units.
  double tau = 0.8;
  /// TRT magic parameter Lambda = (tau+ - 1/2)(tau- - 1/2) (Ginzburg, Verhaeghe & d'Humieres 2008).
  /// 1/4: best stability; 3/16: half-way bounce-back walls exactly at mid-link for Poiseuille flow.
  double trt_magic = 0.25;
  MrtRates mrt;
  /// Smagorinsky LES on top of any operator (Hou, Sterling, Chen & Doolen 1996): effective tau from the
  /// local non-equilibrium momentum flux.
  bool les = false;
  double smagorinsky = 0.1;
};

/// Storage of the populations. kFloat32 stores f_q - w_q as float (shifted by the weights so that the
/// 24-bit mantissa resolves the small deviations from rest; Lehmann et al. 2022, Phys. Rev. E 106, 015308,
/// "DDF shifting") and does
/// all arithmetic in double: half the bytes per update (72 instead of 144 B with streaming stores).
enum class Precision { kFloat64, kFloat32 };

std::string to_string(Precision p);
/// Parses "f64", "f32"; throws ParameterError naming the value otherwise.
Precision precision_from_string(const std::string& name);

/// How populations stream. kInPlace: the AA pattern (Bailey, Myre, Walsh, Lilja & Saar 2009, "Accelerating
/// lattice Boltzmann fluid flow simulations using graphics processors", ICPP 2009): one population grid,
/// updated in place by alternating a local step (read and write a cell's own populations, the directions
/// swapped) and a streaming step (pull from the neighbours and push back to them); each step moves every
/// population once each way (144 B per update in double precision), with half the memory of two grids.
/// kTwoGrid: pull from grid A into grid B, then swap. Obstacles with interpolated bounce-back
/// (Solver::add_solid_disc with interpolated = true) need the two-grid kernel and switch the solver to it.
/// Both give the same populations (test AaStreaming.*).
enum class Streaming { kInPlace, kTwoGrid };

std::string to_string(Streaming s);
/// Parses "in-place", "two-grid"; throws ParameterError naming the value otherwise.
Streaming streaming_from_string(const std::string& name);

enum class Side { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };

enum class BoundaryType {
  kPeriodic,
  /// Half-way bounce-back wall at the cell face; a moving wall adds Ladd's (1994) momentum term.
  kWall,
  /// Zou & He 1997 velocity boundary on the first/last node row or column (wet node).
  kVelocity,
  /// Zou & He 1997 pressure (density) boundary; the tangential velocity is set to zero.
  kPressure,
  /// Specular reflection at the cell face (no normal flux, no shear stress).
  kFreeSlip,
};

struct SideBoundary {
  BoundaryType type = BoundaryType::kPeriodic;
  /// kWall: wall velocity (tangential component used). kVelocity: uniform velocity if profile empty.
  double ux = 0.0;
  double uy = 0.0;
  /// kPressure: imposed density (p = rho / 3 in lattice units).
  double rho = 1.0;
  /// kVelocity: optional velocity per node along the side (ny values for left/right, nx for bottom/top).
  std::vector<double> profile_ux;
  std::vector<double> profile_uy;
};

struct SolverConfig {
  int nx = 0;
  int ny = 0;
  CollisionConfig collision;
  /// Indexed by Side: left, right, bottom, top. Periodic must come in opposite pairs.
  std::array<SideBoundary, 4> boundary;
  /// Uniform body force density (lattice units, force per cell), Guo forcing.
  double force_x = 0.0;
  double force_y = 0.0;
  /// Allocate a per-cell force field (added to the uniform force), e.g. for a coupling.
  bool per_cell_force = false;
  /// Stability check every this many steps (0: never). Scans density and velocity of every fluid cell.
  int check_interval = 100;
  /// The check throws InstabilityError when |u| exceeds this (lattice units) or a density is not finite.
  double max_lattice_velocity = 0.35;
  /// Population storage (default double; see Precision).
  Precision precision = Precision::kFloat64;
  /// Streaming pattern (default in place; see Streaming).
  Streaming streaming = Streaming::kInPlace;
  /// Reject tau - 1/2 below this at construction (the Units layer applies the operator-specific limits).
  double min_tau_minus_half = 1e-4;
  /// A block of a lattice decomposed along x (one MPI rank's): ghost_column[0] (left) / [1] (right) makes
  /// the first / last column a ghost of the neighbouring block's edge column. A ghost cell is never updated
  /// nor observed; the halo exchange (Solver::pack_halo / unpack_halo) fills it before each step and, in
  /// place, returns what the edge cells pushed into it. The boundary of that side is not used.
  std::array<bool, 2> ghost_column{false, false};
};

}  // namespace runout::lbm
