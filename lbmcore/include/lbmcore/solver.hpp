// The D2Q9 solver: structure-of-arrays populations, fused stream + collide, per-side boundaries,
// bounce-back obstacles with momentum-exchange forces, optional partially saturated cells (PSM).
//
// Geometry: cell (i, j) spans [i, i+1] x [j, j+1] in lattice units and its node sits at the centre; half-way
// walls lie on the domain faces x = 0, x = nx, y = 0, y = ny (so a channel between bottom and top walls has
// width H = ny). Zou-He boundaries act on the first/last node column or row (node at x = 0.5 or nx - 0.5).
//
// Streaming (SolverConfig::streaming): in place by default (the AA pattern: one grid; a streaming step that
// pulls each cell's incoming populations from its neighbours and pushes its outgoing ones back into the
// slots it read, alternating with a local step that reads and writes each cell's own slots with the
// directions swapped), or a two-grid pull (read neighbours from grid A, write the cell in grid B with
// non-temporal stores on large grids, swap). Both move 144 B per update in double precision; the in-place
// pattern runs 1.4-1.7x faster here because each step touches one array set once (docs/PERFORMANCE.md).
//
// Layouts of the in-place grid A between steps (phase_):
//   0 (after a local step, or at the start): A[opp(q)][x] = f*_q(x), the post-collision populations with
//     the directions swapped; the next step streams.
//   1 (after a streaming step): every post-collision f*_q(x) sits where the next local step at its
//     destination reads it: A[q][x + c_q] in the bulk, the own cell's A[opp(q)][x] (plus the moving-wall
//     term) where it bounces back, reflected or wrapped at free-slip and periodic sides (pushed_slot()).
// population(), the observables and the checkpoint read through this mapping, so callers see post-collision
// populations either way.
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
#include "lbmcore/ibb.hpp"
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

  // --- Moving discs by interpolated bounce-back ------------------------------------------------------------
  /// Enables moving interpolated bounce-back discs (ibb.hpp; not together with PSM); switches to the
  /// two-grid kernel. The caller clears the returned field and adds every disc before each step; step()
  /// builds the solid nodes and cut links, refills uncovered nodes and returns the loads in it.
  IbbField& enable_ibb();
  bool ibb_enabled() const { return static_cast<bool>(ibb_); }
  IbbField& ibb();
  const IbbField& ibb() const;
  /// Builds the moving discs' solid nodes from the discs in the field now, without a step: after a restore,
  /// so that the next step sees the saved step's geometry as the previous one (its refill as uninterrupted).
  void map_ibb();
  /// The first part of the next step() with moving discs, on its own: this step's solid nodes and cut
  /// links from the discs in the field, the covered nodes' momentum and the refill of the uncovered ones.
  /// A decomposed lattice's block calls it between the kWhole and the kEdge halo (the refill reads the
  /// ghost's density, the neighbour's edge cells read the refilled nodes); step() then goes on from it.
  void prepare_ibb_step();
  /// True where a fixed obstacle or (this step) a moving disc covers the node.
  bool is_covered(int i, int j) const { return excluded(index(i, j)); }

  // --- Time stepping --------------------------------------------------------------------------------------
  /// One fused stream-collide step; runs the stability check every config.check_interval steps.
  void step();
  void run(long steps);
  /// Throws InstabilityError (step, cell, value) on a non-finite density or |u| > max_lattice_velocity;
  /// returns the largest lattice speed of the fluid cells (max_velocity(), from the same scan).
  double check_stability() const;
  /// The step count after which step() last ran its stability scan (-1: never), and the largest lattice
  /// speed that scan found: a caller sampling the speed at those steps need not scan again.
  long scanned_step() const { return scanned_step_; }
  double scanned_max_velocity() const { return scanned_max_velocity_; }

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

  // --- Halo of a block (SolverConfig::ghost_column) -------------------------------------------------------
  /// What crosses one side between this block and its neighbour there, in the order of a step:
  ///   kEdge:   before every step, the edge column's populations that the neighbour's cells stream in from
  ///            its ghost (packed here from the edge, unpacked there into the ghost on the opposite side);
  ///   kPushed: after an in-place streaming step (halo_return_due()), what this block's edge cells pushed
  ///            into the ghost column, given back to the neighbour's edge column (where its next local step
  ///            reads it).
  ///   kWhole:  moving discs (ibb, two grids): before prepare_ibb_step(), all 9 populations of the edge
  ///            column into the neighbour's ghost, so that the refill of an uncovered node next to the cut
  ///            averages the ghost's density as one undivided lattice does (kEdge follows the refill).
  /// Each is halo_size(part) doubles (kEdge, kPushed: the 3 directions crossing the side, per row; kWhole:
  /// 9 per row), the stored bits exactly.
  enum class HaloPart { kEdge, kPushed, kWhole };
  int halo_size(HaloPart part = HaloPart::kEdge) const {
    return (part == HaloPart::kWhole ? 9 : 3) * cfg_.ny;
  }
  /// kEdge is due before every two-grid step and before every in-place streaming step (a local step reads
  /// only its own cell); kPushed after every in-place streaming step.
  bool halo_edge_due() const { return !in_place_ || phase_ == 0; }
  bool halo_return_due() const { return in_place_ && phase_ == 1; }
  /// side: left or right, a side with a ghost column. kEdge and kWhole pack the owned edge column next to
  /// that side's ghost, kPushed the ghost column itself.
  void pack_halo(Side side, HaloPart part, double* out) const;
  /// Unpacks what the neighbour on `side` packed on its opposite side: kEdge and kWhole into this ghost
  /// column, kPushed into the edge column next to it.
  void unpack_halo(Side side, HaloPart part, const double* in);
  /// True for a ghost column.
  bool is_ghost_column(int i) const {
    return (cfg_.ghost_column[0] && i == 0) || (cfg_.ghost_column[1] && i == cfg_.nx - 1);
  }

  /// Post-collision populations of the columns [i0, i0 + n), 9 per cell (direction fastest, then row, then
  /// column), whatever the layout: to move blocks between a decomposed lattice and a whole one.
  void copy_columns_out(int i0, int n, double* out) const;
  void copy_columns_in(int i0, int n, const double* in);
  /// The step count of a lattice assembled from blocks (the check interval counts from it).
  void set_step_count(long step) { step_ = step; }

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

  /// True while the in-place (AA) pattern is in use; false for the two-grid kernel (configured, or switched
  /// to by interpolated bounce-back obstacles).
  bool in_place_streaming() const { return in_place_; }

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
  /// Where the post-collision population f*_q of a cell is stored, and what was added to it there (the
  /// moving-wall term of a bounce-back), in the current layout.
  struct Slot {
    std::size_t pos;     // index into the population grid (q' * stride + cell)
    double added = 0.0;  // stored value - f*_q
    int obstacle = -1;   // the obstacle the population bounced from (in-place layout 1), else -1
  };
  Slot slot(int q, std::size_t idx) const {
    if (!in_place_) return {pop(q, idx)};
    if (phase_ == 0) return {pop(d2q9::kOpp[q], idx)};
    return pushed_slot(q, static_cast<int>(idx % cfg_.nx), static_cast<int>(idx / cfg_.nx));
  }
  /// In-place streaming step: where the outgoing f*_p of cell (i, j) goes (the inverse of gather()'s
  /// boundary rules, applied in the same order).
  Slot pushed_slot(int p, int i, int j) const;
  // Raw storage (f - w_q in single precision, w_q being the same for a direction and its images).
  double raw(int q, std::size_t pos) const {
    return single_ ? static_cast<double>(g_[cur_][pos]) + d2q9::kW[q] : f_[cur_][pos];
  }
  void set_raw(int q, std::size_t pos, double v) {
    if (single_) {
      g_[cur_][pos] = static_cast<float>(v - d2q9::kW[q]);
    } else {
      f_[cur_][pos] = v;
    }
  }
  double value(int q, std::size_t idx) const {
    const Slot s = slot(q, idx);
    return raw(q, s.pos) - s.added;
  }
  void set_value(int q, std::size_t idx, double v) {
    const Slot s = slot(q, idx);
    set_raw(q, s.pos, v + s.added);
  }
  /// In-place layout 1 -> 0 (before the geometry changes: layout 1 depends on it).
  void to_local_layout();
  /// Switches to the two-grid kernel (interpolated bounce-back needs it), keeping the state.
  void use_two_grid();
  template <class Op>
  void step_with(const Op& op);
  template <class Op, class T>
  void step_with_storage(const Op& op, T* src, T* dst);
  template <class Op, bool kCellForce, bool kForce, class T>
  void bulk_kernel(const Op& op, const T* src, T* dst, const std::ptrdiff_t* read_offset,
                   const std::ptrdiff_t* write_offset, bool nontemporal);
  template <class Op, class T>
  void generic_kernel(const Op& op, const T* src, T* dst);
  template <class Op, class T>
  void psm_kernel(const Op& op, const T* src, T* dst);
  /// In-place streaming step of the boundary-aware cells: pull (gather() from layout 0), Zou-He, collide
  /// (PSM where covered), push (pushed_slot()); momentum exchange of the pull into obstacle_force_, of the
  /// push into obstacle_force_next_ (the next step's).
  template <class Op, class T>
  void in_place_generic_stream(const Op& op, T* a);
  /// In-place local step of the boundary-aware cells: own slots, Zou-He, collide (PSM where covered).
  template <class Op, class T>
  void in_place_generic_local(const Op& op, T* a);
  /// Pulls the 9 incoming populations of cell (i, j) applying the boundary rules; adds momentum exchange with
  /// obstacles to obs (2 per obstacle id) when obs is not null. Applies Zou-He on the boundary node rows.
  /// slot_of maps a direction to the array that holds its post-collision population (identity for the two
  /// grids, kOpp for in-place layout 0).
  template <class T>
  void gather(const T* src, int i, int j, double* f, double* obs, const int* slot_of) const;
  void zou_he(Side side, int i, int j, double* f) const;
  /// Moving discs, before the fused pass: this step's geometry, the covered nodes' momentum, the refill of
  /// the uncovered nodes in the source grid.
  template <class T>
  void ibb_prepare(T* src);
  /// Moving discs, after it: recomputes every fluid node with a cut link from the source grid (Bouzidi's
  /// rule on those links, loads into the field) and resets the covered nodes.
  template <class Op, class T>
  void ibb_kernel(const Op& op, const T* src, T* dst);
  bool excluded(std::size_t idx) const { return solid_[idx] >= 0 || (ibb_ && ibb_->owner(idx) >= 0); }
  /// Not a fluid cell of this block: excluded, or a ghost column's.
  bool not_owned_fluid(std::size_t idx) const {
    return excluded(idx) || is_ghost_column(static_cast<int>(idx % cfg_.nx));
  }
  /// The three population arrays whose values cross `side` in a halo part (see HaloPart), for the ghost
  /// column on `ghost_side` of the receiving block.
  void halo_slots(Side ghost_side, HaloPart part, int* slots) const;
  /// The arrays of a halo part (kWhole: all 9), their count returned.
  int halo_part_slots(Side ghost_side, HaloPart part, int* slots) const;
  /// zou_he() on the Zou-He node rows and columns (a no-op elsewhere).
  void apply_zou_he(int i, int j, double* f) const;
  /// Collides one boundary-aware cell: PSM where covered (entry = its PsmField::cell_entry, >= 0; its load
  /// into loads), else (entry < 0) the operator with the cell's force. Shared by both streaming patterns.
  template <class Op>
  void collide_boundary_cell(const Op& op, std::size_t idx, double* f, ParticleLoad* loads, int entry) const;
  double force_x(std::size_t idx) const { return cfg_.force_x + (cell_fx_.empty() ? 0.0 : cell_fx_[idx]); }
  double force_y(std::size_t idx) const { return cfg_.force_y + (cell_fy_.empty() ? 0.0 : cell_fy_[idx]); }

  SolverConfig cfg_;
  std::size_t n_ = 0;       // cells
  std::size_t stride_ = 0;  // distance between population arrays (n_ rounded up to a 64-byte line)
  bool nontemporal_ = false;
  bool single_ = false;                 // cfg_.precision == kFloat32: g_ holds f - w, f_ is empty
  bool in_place_ = true;                // AA pattern on grid [0]; grid [1] stays empty
  int phase_ = 0;                       // in-place layout (see the top of this file)
  std::array<PopulationVector, 2> f_;   // double storage
  std::array<PopulationVectorF, 2> g_;  // single-precision storage, shifted by the weights
  int cur_ = 0;
  long step_ = 0;
  long scanned_step_ = -1;             // the last stability scan of step() (scanned_step())
  double scanned_max_velocity_ = 0.0;  // the largest lattice speed it found
  std::vector<std::int32_t> solid_;    // -1 fluid, else obstacle id
  std::vector<double> cell_fx_, cell_fy_;
  bool dirty_ = true;
  std::vector<Run> runs_;
  std::vector<int> generic_;        // cell indices needing the boundary-aware path
  std::vector<std::uint8_t> bulk_;  // 1 where the cell takes the bulk fast path
  int num_obstacles_ = 0;
  std::vector<double> obstacle_force_;       // 2 per obstacle
  std::vector<double> obstacle_force_next_;  // in place: the next step's, from this streaming step's push
  std::unique_ptr<PsmField> psm_;
  std::unique_ptr<IbbField> ibb_;
  bool ibb_prepared_ = false;  // prepare_ibb_step() ran for the coming step
  // Fraction q in (0, 1] of the link from a fluid cell (key idx * 9 + p, p pointing into the obstacle) to the
  // wall, for interpolated bounce-back. Sparse: only cut links of curved obstacles.
  std::unordered_map<std::size_t, double> link_q_;
};

}  // namespace runout::lbm
