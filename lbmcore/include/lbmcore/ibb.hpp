// Moving discs by interpolated bounce-back: the per-step solid geometry a coupling supplies (like PsmField),
// its cut links, and the hydrodynamic force and torque the Solver returns per particle.
//
// Per fluid step the nodes whose centre lies inside a disc are solid (out of the collision). Every link from
// a fluid node x_f to a solid node x_b = x_f + c_p is cut by the circle at x_w = x_f + q c_p, q in (0, 1].
// The population that returns to x_f, f_{-p}(x_f, t+1), is Bouzidi, Firdaouss & Lallemand's (2001, Phys.
// Fluids 13, 3452, Eqs. 5-6) linear interpolation with the moving-wall term of Lallemand & Luo (2003, Phys.
// Rev. E 68, 036706, Eq. 16), m = 2 w_p rho c_{-p} . u_w / c_s^2, u_w = v + omega x (x_w - X) the disc's
// surface velocity at the wall point and rho the density of x_f:
//   q < 1/2:  f_{-p}(x_f) = 2q f*_p(x_f) + (1 - 2q) f*_p(x_f - c_p) + m,
//   q >= 1/2: f_{-p}(x_f) = f*_p(x_f) / (2q) + (2q - 1)/(2q) f*_{-p}(x_f) + m / (2q).
// Narrow gaps: where q < 1/2 and x_f - c_p is not a fluid node (beyond a non-periodic side, a fixed obstacle
// or another disc), Eq. 5's f*_p(x_f - c_p) is taken as what the half-way bounce-back at the face between
// the two nodes returns into x_f, f*_{-p}(x_f) (Ladd 1994, J. Fluid Mech. 271, 285):
//   f_{-p}(x_f) = 2q f*_p(x_f) + (1 - 2q) f*_{-p}(x_f) + m.
// At a side wall that is the wall's own rule (a node beyond a half-way wall holds the mirror of x_f's
// population), and it is the value the authors' code reads there: its wall row holds the bounce-back of the
// fluid node's own population. Why not the plain half-way bounce-back f*_p(x_f) + m (the rule until issue
// 16): a node closed along c_p on both sides (the one-node layer between the base and a disc resting on it,
// or between two discs) then returns its momentum along c_p reversed and undamped every step, a neutral
// mode (eigenvalue -1) that viscosity does not damp at tau -> 1/2. A free disc closes a loop on it: the
// disc's velocity feeds the mode through m, the mode's alternating momentum exchange accelerates the disc,
// and the coupled mode grew by 0.2-0.5% per fluid step until the fluid went unstable under grains resting on
// the base (docs/FIDELITY.md). With the rule above the mode decays by |1 - 2 (q_1 + q_2)| per step, q_1 and
// q_2 the cuts on either side (q = 1/2 for a side wall): < 1 in any gap shorter than one link.
//
// Force on the disc: the Galilean-invariant momentum exchange of Wen, Zhang, Tu, Wang & Fang (2014, J.
// Comput. Phys. 266, 161, Eq. 13), per cut link F = f*_p (c_p - u_w) - f_{-p} (c_{-p} - u_w), torque
// (x_w - X) x F. The plain exchange (f*_p + f_{-p}) c_p, what the fluid actually loses through the links, is
// also kept (exchange()) so that a test can close the momentum balance.
//
// Nodes uncovered this step (solid last step, fluid now) are refilled before the step with the equilibrium
// at the disc's rigid-body velocity at the node and the mean density of the neighbouring nodes that were
// fluid last step (rho = 1 where there is none): the node was inside the disc, so its fluid moves with the
// disc, and the neighbours' density keeps the pressure continuous. Covered nodes are reset every step to the
// equilibrium at rho = 1 and their rigid-body velocity (as the authors do), so that they stay finite; no
// fluid node reads them.
//
// A disc may be added with a key that names it across steps (fix lbm/psm: the atom's tag). The previous
// owner of a node is then this step's index of the same disc, whatever order the discs were added in: a
// decomposed lattice's blocks add their discs in the order of their owned and ghost atoms, which changes
// whenever LAMMPS moves or sorts atoms, and the refill must take the velocity of the disc that covered the
// node. Without keys the index of the previous step is taken as it is.
#pragma once

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "lbmcore/psm.hpp"  // ParticleLoad

namespace runout::lbm {

class IbbField {
 public:
  /// One cut link: fluid node `fluid` (grid index), direction p into the solid, wall fraction q.
  struct Link {
    std::uint32_t fluid;
    std::int32_t particle;
    std::int8_t p;
    double q;
  };
  /// Momentum bookkeeping of the last step (lattice units, summed over all discs).
  struct Exchange {
    double link[2] = {0.0, 0.0};      ///< plain momentum exchange over the cut links, sum (f*_p + f_{-p}) c_p
    double covered[2] = {0.0, 0.0};   ///< momentum of the nodes covered this step (removed from the fluid)
    double refilled[2] = {0.0, 0.0};  ///< momentum given to the nodes uncovered this step
    long covered_nodes = 0;
    long refilled_nodes = 0;
  };

  IbbField(int nx, int ny, bool periodic_x, bool periodic_y);

  /// Forget the discs of the last step (the solid nodes stay until finalize()).
  void clear();
  /// Adds a disc of radius r (already multiplied by the hydrodynamic radius factor) centred at (cx, cy),
  /// moving with (vx, vy) and angular velocity omega. particle is a dense index >= 0 chosen by the caller.
  /// Where discs overlap, a node belongs to the disc added first. key >= 0 names the disc across steps
  /// (previous_owner()); -1: none.
  void add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega,
                long key = -1);
  /// Builds this step's solid nodes and cut links from the discs added since clear(); `blocked` (nx * ny,
  /// >= 0 where a fixed obstacle lies) excludes fixed solids. Remembers the previous solid nodes for the
  /// refill. Called by Solver::step().
  void finalize(const std::vector<std::int32_t>& blocked);
  bool finalized() const { return finalized_; }

  /// Owning particle of a grid node this step, or -1 (fluid).
  std::int32_t owner(std::size_t idx) const { return owner_.empty() ? -1 : owner_[idx]; }
  /// Owner of the node in the previous step (-1: fluid then): this step's index of that disc where both
  /// steps gave keys, kAbsent where that disc is not among this step's.
  std::int32_t previous_owner(std::size_t idx) const { return previous_owner_[idx]; }
  static constexpr std::int32_t kAbsent = 0x7fffffff;
  const std::vector<std::uint32_t>& solid_nodes() const { return solid_nodes_; }
  const std::vector<std::uint32_t>& previous_solid_nodes() const { return previous_solid_nodes_; }
  /// Cut links grouped by fluid node (in direction order within a node); boundary_nodes()[k] owns links
  /// [link_start()[k], link_start()[k+1]).
  const std::vector<Link>& links() const { return links_; }
  const std::vector<std::uint32_t>& boundary_nodes() const { return boundary_nodes_; }
  const std::vector<std::uint32_t>& link_start() const { return link_start_; }

  /// Per-particle loads of the last step (index = particle; Wen et al. 2014). Filled by Solver::step().
  const std::vector<ParticleLoad>& loads() const { return loads_; }
  std::vector<ParticleLoad>& mutable_loads() { return loads_; }
  const Exchange& exchange() const { return exchange_; }
  Exchange& mutable_exchange() { return exchange_; }
  std::size_t num_particles() const { return state_.size(); }
  bool has_particle(int p) const {
    return p >= 0 && static_cast<std::size_t>(p) < state_.size() && state_[p].r > 0;
  }

  /// Lever arm from particle p's centre to point (x, y), minimum image on periodic axes.
  void arm(std::int32_t p, double x, double y, double& rx, double& ry) const {
    lever_arm(state_[static_cast<std::size_t>(p)], x, y, nx_, ny_, periodic_x_, periodic_y_, rx, ry);
  }
  /// Rigid-body velocity v + omega x r of particle p at lever arm (rx, ry).
  void rigid_velocity(std::int32_t p, double rx, double ry, double& ux, double& uy) const {
    surface_velocity(state_[static_cast<std::size_t>(p)], rx, ry, ux, uy);
  }

 private:
  struct Particle : RigidDisc {
    double r = 0.0;  // covered radius (cells)
    long key = -1;
  };
  int nx_, ny_;
  bool periodic_x_, periodic_y_;
  bool finalized_ = true;
  std::vector<std::int32_t> order_;  // particles in the order they were added this step
  std::vector<Particle> state_;
  std::vector<std::int32_t> owner_, previous_owner_;  // nx * ny
  std::vector<std::uint32_t> solid_nodes_, previous_solid_nodes_;
  std::vector<Link> links_;
  std::vector<std::uint32_t> boundary_nodes_, link_start_;
  std::vector<std::uint32_t> stamp_;  // nx * ny: == epoch_ where finalize() visited the node this step
  std::uint32_t epoch_ = 0;
  std::vector<long> keys_;  // keys by index of the last finalize() (-1: none)
  std::unordered_map<long, std::int32_t> index_of_key_;
  std::vector<std::int32_t> now_index_;  // by index of the last finalize(): this step's index (or kAbsent)
  std::vector<ParticleLoad> loads_;
  Exchange exchange_;
};

}  // namespace runout::lbm
