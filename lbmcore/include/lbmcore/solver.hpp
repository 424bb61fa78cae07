// The D2Q9 solver: structure-of-arrays populations, fused pull-stream + collide, per-side boundaries,
// bounce-back obstacles with momentum-exchange forces, optional partially saturated cells (PSM).
//
// Geometry: cell (i, j) spans [i, i+1] x [j, j+1] in lattice units and its node sits at the centre; half-way
// walls lie on the domain faces x = 0, x = nx, y = 0, y = ny (so a channel between bottom and top walls has
// width H = ny). Zou-He boundaries act on the first/last node column or row (node at x = 0.5 or nx - 0.5).
//
// Streaming is a two-grid pull (read neighbours from grid A, write the cell in grid B, swap). On large grids
// the bulk kernel writes grid B with non-temporal stores, which removes the write-allocate read of grid B
// (216 -> 144 B moved per update in double precision) as an in-place scheme (AA pattern / esoteric pull)
// would, at the price of twice the memory; in-place streaming is not implemented (see README.md).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "lbmcore/aligned_allocator.hpp"
#include "lbmcore/collision.hpp"
#include "lbmcore/config.hpp"
#include "lbmcore/psm.hpp"

namespace runout::lbm {

using PopulationVector = std::vector<double, CacheAlignedAllocator<double>>;
using PopulationVectorF = std::vector<float, CacheAlignedAllocator<float>>;

class Solver {
 public:
  /// Validates the configuration (sizes, periodic pairs, tau, profile lengths); throws ParameterError.
  explicit Solver(SolverConfig config);

  int nx() const { return cfg_.nx; }
  int ny() const { return cfg_.ny; }
  long step_count() const { return step_; }
  const SolverConfig& config() const { return cfg_; }
  Precision precision() const { return cfg_.precision; }

  // --- Geometry -------------------------------------------------------------------------------------------
  /// Marks a cell as a bounce-back obstacle belonging to obstacle id (>= 0), or back to fluid (id = -1).
  /// A cell turned back into fluid is refilled with the equilibrium at rho = 1, u = 0.
  void set_solid(int i, int j, int obstacle_id = 0);
  /// Marks every cell whose centre lies inside the disc as obstacle `obstacle_id` (staircase cylinder).
  /// With interpolated = true the links cut by the circle use the linear interpolated bounce-back of
  /// Bouzidi, Firdaouss & Lallemand 2001 (Phys. Fluids 13, 3452, Eqs. 5-6) with the exact wall distance,
  /// which makes the wall second-order accurate and removes the staircase error.
  void add_solid_disc(double cx, double cy, double r, int obstacle_id = 0, bool interpolated = false);
  bool is_solid(int i, int j) const { return solid_[index(i, j)] >= 0; }
  /// Momentum-exchange force on an obstacle during the last step (Ladd 1994; half-way links).
  std::array<double, 2> obstacle_force(int obstacle_id) const;

  // --- State ----------------------------------------------------------------------------------------------
  void init_equilibrium(double rho, double ux, double uy);
  void init_equilibrium(const std::function<CellMoments(int i, int j)>& field);
  /// Population f_q of a cell (post-collision), in double whatever the storage precision.
  double population(int q, int i, int j) const { return value(q, index(i, j)); }
  /// Sets f_q of a cell (rounded to the storage precision, f_q - w_q in single precision).
  void set_population(int q, int i, int j, double v) { set_value(q, index(i, j), v); }
  /// Per-cell force density (only when config.per_cell_force); added to the uniform body force.
  std::vector<double>& cell_force_x() { return cell_fx_; }
  std::vector<double>& cell_force_y() { return cell_fy_; }

  // --- Partially saturated cells --------------------------------------------------------------------------
  /// Enables PSM; the returned field is cleared and refilled by the caller before each step.
  PsmField& enable_psm(PsmWeighting weighting);
  bool psm_enabled() const { return static_cast<bool>(psm_); }
  PsmField& psm();
  const PsmField& psm() const;

  // --- Time stepping --------------------------------------------------------------------------------------
  /// One fused stream-collide step; runs the stability check every config.check_interval steps.
  void step();
  void run(long steps);
  /// Throws InstabilityError (step, cell, value) on a non-finite density or |u| > max_lattice_velocity.
  void check_stability() const;

  // --- Observables (lattice units) ------------------------------------------------------------------------
  /// Density and velocity (with half the force, Guo et al. 2002) of a fluid cell, from the stored
  /// post-collision populations: u = (sum_q f*_q c_q - F/2) / rho.
  CellMoments moments(int i, int j) const;
  /// Fills rho, ux, uy (nx * ny, row-major j * nx + i); solid cells get rho = 1, u = 0 (bounce-back
  /// obstacles) or the PSM-weighted fluid value.
  void fields(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const;
  /// Vorticity du_y/dx - du_x/dy by central differences (one-sided at non-periodic edges).
  std::vector<double> vorticity(const std::vector<double>& ux, const std::vector<double>& uy) const;
  double max_velocity() const;
  /// Sum over fluid cells of rho, resp. of sum_q f_q c_q (no half-force term).
  double total_mass() const;
  std::array<double, 2> total_momentum() const;

  // --- Checkpoint -----------------------------------------------------------------------------------------
  /// Writes configuration, step, populations, obstacle flags and per-cell forces (binary, versioned).
  /// PSM coverage is not stored: the coupling supplies it before every step.
  void save_checkpoint(const std::string& path) const;
  static Solver load_checkpoint(const std::string& path);

  /// Streaming (non-temporal) stores of the bulk kernel's destination grid (x86 only). Default: on when one
  /// population grid exceeds 32 MiB (it cannot stay in cache anyway). Results agree to round-off (FMA
  /// contraction may differ between the two loops; test Solver.NontemporalStoresMatchPlainStores).
  void set_nontemporal_stores(bool on) { nontemporal_ = on; }
  bool nontemporal_stores() const { return nontemporal_; }

  /// Cell classification counts (bulk fast path, generic boundary path, idle solid) for diagnostics.
  struct CellCounts {
    long bulk = 0;
    long generic = 0;
    long solid = 0;
  };
  CellCounts cell_counts();

 private:
  struct Run {
    int j;
    int i0;
    int i1;  // inclusive
  };

  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * cfg_.nx + i; }
  std::size_t pop(int q, std::size_t idx) const { return static_cast<std::size_t>(q) * stride_ + idx; }
  void classify();
  double value(int q, std::size_t idx) const {
    return single_ ? static_cast<double>(g_[cur_][pop(q, idx)]) + d2q9::kW[q] : f_[cur_][pop(q, idx)];
  }
  void set_value(int q, std::size_t idx, double v) {
    if (single_) {
      g_[cur_][pop(q, idx)] = static_cast<float>(v - d2q9::kW[q]);
    } else {
      f_[cur_][pop(q, idx)] = v;
    }
  }
  template <class Op>
  void step_with(const Op& op);
  template <class Op, class T>
  void step_with_storage(const Op& op, const T* src, T* dst);
  template <class Op, bool kCellForce, bool kForce, class T>
  void bulk_kernel(const Op& op, const T* src, T* dst);
  template <class Op, class T>
  void generic_kernel(const Op& op, const T* src, T* dst);
  template <class Op, class T>
  void psm_kernel(const Op& op, const T* src, T* dst);
  /// Pulls the 9 incoming populations of cell (i, j) applying the boundary rules; adds momentum exchange with
  /// obstacles to obs (2 per obstacle id) when obs is not null. Applies Zou-He on the boundary node rows.
  template <class T>
  void gather(const T* src, int i, int j, double* f, double* obs) const;
  void zou_he(Side side, int i, int j, double* f) const;
  double force_x(std::size_t idx) const { return cfg_.force_x + (cell_fx_.empty() ? 0.0 : cell_fx_[idx]); }
  double force_y(std::size_t idx) const { return cfg_.force_y + (cell_fy_.empty() ? 0.0 : cell_fy_[idx]); }

  SolverConfig cfg_;
  std::size_t n_ = 0;       // cells
  std::size_t stride_ = 0;  // distance between population arrays (n_ rounded up to a 64-byte line)
  bool nontemporal_ = false;
  bool single_ = false;                 // cfg_.precision == kFloat32: g_ holds f - w, f_ is empty
  std::array<PopulationVector, 2> f_;   // double storage
  std::array<PopulationVectorF, 2> g_;  // single-precision storage, shifted by the weights
  int cur_ = 0;
  long step_ = 0;
  std::vector<std::int32_t> solid_;  // -1 fluid, else obstacle id
  std::vector<double> cell_fx_, cell_fy_;
  bool dirty_ = true;
  std::vector<Run> runs_;
  std::vector<int> generic_;        // cell indices needing the boundary-aware path
  std::vector<std::uint8_t> bulk_;  // 1 where the cell takes the bulk fast path
  int num_obstacles_ = 0;
  std::vector<double> obstacle_force_;  // 2 per obstacle
  std::unique_ptr<PsmField> psm_;
  // Fraction q in (0, 1] of the link from a fluid cell (key idx * 9 + p, p pointing into the obstacle) to the
  // wall, for interpolated bounce-back. Sparse: only cut links of curved obstacles.
  std::unordered_map<std::size_t, double> link_q_;
};

}  // namespace runout::lbm
