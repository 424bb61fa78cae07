// Partially saturated cells (Noble & Torczynski 1998, Int. J. Mod. Phys. C 9, 1189): the per-step solid
// coverage that a coupling supplies, and the hydrodynamic force and torque the Solver returns per particle.
//
// Collision in a covered cell (NT 1998, Eqs. 8-9 in the usual notation):
//   f_q* = f_q + (1 - B) Omega_q^fluid + B Omega_q^s,
//   Omega_q^s = f_{-q} - f_q + f_q^eq(rho, u_s) - f_{-q}^eq(rho, u),
// and the force on the solid is minus the momentum B Omega^s gives the fluid (NT 1998, Eq. 11).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace runout::lbm {

enum class PsmWeighting {
  /// B = eps (tau - 1/2) / ((1 - eps) + (tau - 1/2)) (NT 1998, Eq. 9). Tends to 0 in partly covered cells as
  /// tau -> 1/2 (a half-covered cell has B = 0.008 at tau = 0.504), yet measured in steady Stokes flow at
  /// tau = 0.504 it gives the drag of an interpolated bounce-back disc to 0.2 % (test
  /// Psm.PaperOperatingPointStokesDrag): the recommended choice at the paper's operating point.
  kNobleTorczynski,
  /// B = eps, independent of tau (the simple weighting NT 1998 compare against). Over-predicts the drag by
  /// 8-16 % at tau = 0.504 (8-16 cells per diameter); within 2 % at tau = 1.
  kLinear,
};

std::string to_string(PsmWeighting w);
double psm_weight(PsmWeighting w, double eps, double tau);

/// Hydrodynamic load on one particle (lattice units: force per unit depth, torque about its centre).
struct ParticleLoad {
  double fx = 0.0;
  double fy = 0.0;
  double torque = 0.0;
};

/// Solid coverage of the grid for one step. Particles are dense indices 0..n-1 chosen by the caller (a
/// coupling maps its own ids, e.g. LAMMPS atom tags, to these). A cell can be shared by at most two particles
/// (contacts); their fractions add (capped at 1) and the cell's force is split in proportion.
class PsmField {
 public:
  struct Owner {
    std::int32_t particle = -1;
    double eps = 0.0;
    double usx = 0.0;
    double usy = 0.0;
  };
  struct Cell {
    int i = 0;
    int j = 0;
    double eps = 0.0;  ///< total solid fraction, <= 1
    Owner owner[2];
    double fx = 0.0;  ///< hydrodynamic force on the solid in this cell, last step
    double fy = 0.0;
  };

  PsmField(int nx, int ny, bool periodic_x, bool periodic_y, PsmWeighting weighting);

  /// Forget all coverage (cost proportional to the number of covered cells).
  void clear();
  /// Adds a disc of radius r (already multiplied by the hydrodynamic radius factor) centred at (cx, cy),
  /// moving with (vx, vy) and angular velocity omega; cell (i, j) spans [i, i+1] x [j, j+1] (lattice units).
  /// The solid velocity of a cell is the rigid-body velocity at the cell centre, v + omega x r.
  void add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega);

  PsmWeighting weighting() const { return weighting_; }
  void set_weighting(PsmWeighting w) { weighting_ = w; }
  const std::vector<Cell>& cells() const { return cells_; }
  std::vector<Cell>& cells() { return cells_; }
  /// Covered-cell index for a grid cell, or -1.
  int cell_entry(int i, int j) const { return entry_[static_cast<std::size_t>(j) * nx_ + i]; }
  /// Per-particle loads of the last step (index = particle). Filled by Solver::step().
  const std::vector<ParticleLoad>& loads() const { return loads_; }
  /// Sums the per-cell forces of the last step into per-particle force and torque.
  void accumulate_loads();
  std::size_t num_particles() const { return centres_.size() / 2; }

 private:
  int nx_, ny_;
  bool periodic_x_, periodic_y_;
  PsmWeighting weighting_;
  std::vector<Cell> cells_;
  std::vector<int> entry_;       // nx * ny, -1 where uncovered
  std::vector<double> centres_;  // 2 per particle, for torques
  std::vector<ParticleLoad> loads_;
};

}  // namespace runout::lbm
