// Partially saturated cells (Noble & Torczynski 1998, Int. J. Mod. Phys. C 9, 1189): the per-step solid
// coverage that a coupling supplies, and the hydrodynamic force and torque the Solver returns per particle.
//
// Collision in a covered cell (NT 1998, Eqs. 8-9 in the usual notation):
//   f_q* = f_q + (1 - B) Omega_q^fluid + B Omega_q^s,
//   Omega_q^s = f_{-q} - f_q + f_q^eq(rho, u_s) - f_{-q}^eq(rho, u),
// and the force on the solid is minus the momentum B Omega^s gives the fluid (NT 1998, Eq. 11).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "lbmcore/aligned_allocator.hpp"
#include "lbmcore/disc_coverage.hpp"
#include "lbmcore/rigid_disc.hpp"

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
/// B(eps, tau) of the chosen weighting (inline: the fused kernel evaluates it per covered cell).
inline double psm_weight(PsmWeighting w, double eps, double tau) {
  if (w == PsmWeighting::kLinear) return eps;
  const double t = tau - 0.5;
  return eps * t / ((1.0 - eps) + t);
}

/// Hydrodynamic load on one particle (lattice units: force per unit depth, torque about its centre).
struct ParticleLoad {
  double fx = 0.0;
  double fy = 0.0;
  double torque = 0.0;
};

/// Solid coverage of the grid for one step. Particles are dense indices 0..n-1 chosen by the caller (a
/// coupling maps its own ids, e.g. LAMMPS atom tags, to these). A cell can be shared by at most two particles
/// (contacts); their fractions add (capped at 1) and the cell's force is split in proportion.
///
/// Per step: clear(), add_disc() for every particle, finalize() (Solver::step calls it when the caller has
/// not). add_disc only records the disc; finalize() sweeps the grid row by row: each row takes the discs
/// that span it (a disc-row incidence list), accumulates their exact fractions into a row buffer, and emits
/// the row's covered cells in column order, which is the order the fused stream-collide pass walks them in.
/// Nothing of the size of the grid is touched and no list of all (disc, cell) pairs is built: the cost is
/// the covered cells' arithmetic and one write of each cell record (issue 5: the mapping must cost little
/// next to the fluid step).
class PsmField {
 public:
  /// A covered cell: 32 bytes (aligned, so finalize() can write it with one streaming store). It holds the
  /// coverage only: the solid velocity is evaluated from the owners' rigid-body state where the kernel needs
  /// it (solid_velocity), and the cell's force goes straight into the per-particle loads (add_cell_load),
  /// so the record is written once by finalize() and read once by the stream-collide pass. finalize() sets
  /// every field; there are no default member initialisers, so that appending a record does not write it
  /// first (see CellVector).
  struct alignas(32) Cell {
    int i;
    int j;
    std::int32_t particle[2];  ///< owners (particle[1] = -1 when one disc covers the cell)
    double eps;                ///< total solid fraction, <= 1
    double share0;             ///< owner 0's fraction of the cell, eps_0 / (eps_0 + eps_1) (1 when alone)
  };
  /// Default-initialising allocator: emplace_back() leaves the new record unwritten. Aligned and on huge
  /// pages like the population arrays (~18 MB of records per step on the paper's grid).
  template <class T>
  struct DefaultInitAllocator : CacheAlignedAllocator<T> {
    template <class U>
    struct rebind {
      using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
      ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
  };
  using CellVector = std::vector<Cell, DefaultInitAllocator<Cell>>;

  PsmField(int nx, int ny, bool periodic_x, bool periodic_y, PsmWeighting weighting);

  /// Forget all coverage.
  void clear();
  /// Adds a disc of radius r (already multiplied by the hydrodynamic radius factor) centred at (cx, cy),
  /// moving with (vx, vy) and angular velocity omega; cell (i, j) spans [i, i+1] x [j, j+1] (lattice units).
  /// The solid velocity of a cell is the rigid-body velocity at the cell centre, v + omega x r.
  void add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega);
  /// Builds the covered cells from the discs added since clear() (no-op when nothing was added since the
  /// last call).
  void finalize();
  bool finalized() const { return finalized_; }

  PsmWeighting weighting() const { return weighting_; }
  void set_weighting(PsmWeighting w) { weighting_ = w; }
  /// Covered cells sorted by grid index (finalized first).
  CellVector& cells() {
    finalize();
    return cells_;
  }
  /// The same, read-only; throws std::logic_error when discs were added after the last finalize().
  const CellVector& cells() const;
  /// cells()[row_start()[j] .. row_start()[j + 1]) are the covered cells of row j (ny + 1 entries).
  const std::vector<std::uint32_t>& row_start() const;
  /// Covered-cell index for a grid cell, or -1 (binary search in its row).
  int cell_entry(int i, int j) const;
  /// Total solid fraction of every grid cell (nx * ny, row-major j * nx + i; 0 where uncovered).
  std::vector<double> solid_fraction() const;
  /// Per-particle loads of the last step (index = particle). Filled by Solver::step().
  const std::vector<ParticleLoad>& loads() const { return loads_; }
  std::size_t num_particles() const { return state_.size(); }

  /// Solid velocity at the centre of covered cell c: the owners' rigid-body velocities v + omega x r,
  /// weighted by their fractions (share0, 1 - share0).
  void solid_velocity(const Cell& c, double& usx, double& usy) const {
    double rx, ry;
    arm(c.particle[0], c.i, c.j, rx, ry);
    rigid_velocity(c.particle[0], rx, ry, usx, usy);
    if (c.particle[1] < 0) return;
    double ux1, uy1;
    arm(c.particle[1], c.i, c.j, rx, ry);
    rigid_velocity(c.particle[1], rx, ry, ux1, uy1);
    usx = c.share0 * usx + (1.0 - c.share0) * ux1;
    usy = c.share0 * usy + (1.0 - c.share0) * uy1;
  }
  /// Adds (fx, fy), the force on the solid in covered cell c, to its owners in `loads` (indexed by
  /// particle): split by share0, with the torque of each part about its owner's centre.
  void add_cell_load(ParticleLoad* loads, const Cell& c, double fx, double fy) const {
    for (int k = 0; k < 2; ++k) {
      const std::int32_t p = c.particle[k];
      if (p < 0) continue;
      const double share = k == 0 ? c.share0 : 1.0 - c.share0;
      double rx, ry;
      arm(p, c.i, c.j, rx, ry);
      const double sfx = share * fx, sfy = share * fy;
      ParticleLoad& l = loads[static_cast<std::size_t>(p)];
      l.fx += sfx;
      l.fy += sfy;
      l.torque += rx * sfy - ry * sfx;
    }
  }
  /// Per-thread load accumulation for a parallel pass over the cells: begin_loads(n) zeroes n partial
  /// arrays, thread t adds into partial_loads(t), end_loads() sums them into loads() in thread order (so the
  /// loads are reproducible for a given thread count; with one thread they are the cells' sum in grid
  /// order).
  void begin_loads(int threads);
  ParticleLoad* partial_loads(int thread) {
    return partial_loads_.data() + static_cast<std::size_t>(thread) * state_.size();
  }
  void end_loads();

 private:
  using Particle = RigidDisc;
  struct Disc {
    std::int32_t particle;
    DiscRaster raster;
  };
  struct Incidence {  // disc d spans row j (unwrapped; the bucket is the wrapped row)
    std::int32_t disc;
    std::int32_t j;
  };
  struct RowAccumulator {  // one column of the row being swept
    std::int32_t particle[2] = {-1, -1};
    double eps[2] = {0.0, 0.0};
  };
  void require_finalized(const char* what) const;
  /// Lever arm from particle p's centre to the centre of cell (i, j), minimum image on periodic axes.
  void arm(std::int32_t p, int i, int j, double& rx, double& ry) const {
    lever_arm(state_[static_cast<std::size_t>(p)], i + 0.5, j + 0.5, nx_, ny_, periodic_x_, periodic_y_, rx,
              ry);
  }
  /// Rigid-body velocity v + omega x r of particle p at lever arm (rx, ry).
  void rigid_velocity(std::int32_t p, double rx, double ry, double& ux, double& uy) const {
    surface_velocity(state_[static_cast<std::size_t>(p)], rx, ry, ux, uy);
  }

  int nx_, ny_;
  bool periodic_x_, periodic_y_;
  PsmWeighting weighting_;
  bool finalized_ = true;
  std::vector<Disc> discs_;  // added since clear(); rasters keep their capacity across steps
  std::size_t num_discs_ = 0;
  std::vector<Incidence> incidence_;            // bucketed by row (scratch)
  std::vector<std::uint32_t> incidence_start_;  // ny + 1 (scratch)
  std::vector<RowAccumulator> row_;             // nx, empty outside the sweep of a row
  CellVector cells_;
  std::vector<std::uint32_t> row_start_;  // ny + 1
  std::vector<Particle> state_;
  std::vector<ParticleLoad> loads_;
  std::vector<ParticleLoad> partial_loads_;  // threads x particles (scratch of the stream-collide pass)
  int partial_threads_ = 0;
};

}  // namespace runout::lbm
