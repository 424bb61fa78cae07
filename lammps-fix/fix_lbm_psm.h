// fix ID group lbm/psm keyword value ...   (docs/fix_lbm_psm.md)
//
// Couples the discs of the group to a D2Q9 lattice Boltzmann fluid (lbmcore) through partially saturated
// cells (Noble & Torczynski 1998). Every `substeps` DEM steps (end_of_step) the discs are mapped onto the
// lattice with the hydrodynamic radius hradius * r, the fluid takes one step, and the force and torque on
// each disc are stored by atom tag; post_force adds them on every DEM step until the next fluid step
// (explicit sub-cycling: the impulse a disc receives over the sub-steps equals the momentum the fluid
// lost in its step). The fluid carries no gravity; with `buoyancy g` every disc gets rho pi r^2 g upward,
// so that with fix gravity g the grains feel g (1 - rho/rho_s) and the fluid pressure is the excess over
// hydrostatic.
//
// Several MPI ranks (docs/fix_lbm_psm.md, "Several ranks"): on a Px x 1 x 1 processor grid each rank owns
// the lattice columns of its LAMMPS subdomain (cut at LAMMPS's comm->xsplit; when `balance` or `fix balance`
// moves the cuts, the blocks follow at the next fluid step), with
// one ghost column towards each neighbour, exchanged every fluid step (lbm::Solver::pack_halo). Every rank
// maps the discs of its owned and ghost atoms that overlap its block (the fix raises the ghost cutoff to
// the largest hydrodynamic radius + 2 cells + the skin); the loads of ghost atoms are summed to their
// owners by LAMMPS's reverse communication and sent back to the ghosts by its forward communication, so
// that an atom that migrates before the next fluid step keeps its load. PSM only (ibb, xbound periodic and
// Py or Pz > 1 are refused).
//
// Not restart-aware through LAMMPS: the program that owns the instance saves the lattice
// (lbm::Solver::save_checkpoint) and state(), and gives both back to a fresh fix with restore() (runout's
// collapse checkpoints, collapse/checkpoint.hpp).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fix.h"
#include "lammps-fix/lbm_psm_params.hpp"

namespace runout {

namespace lbm {
class Solver;
}

class FixLbmPsm : public LAMMPS_NS::Fix {
 public:
  FixLbmPsm(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  ~FixLbmPsm() override;
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;
  void end_of_step() override;
  void post_neighbor() override;
  void setup_post_neighbor() override { post_neighbor(); }
  // The loads of ghost atoms summed to their owners, then the sums copied back to the ghosts (3 per atom).
  int pack_reverse_comm(int n, int first, double* buf) override;
  void unpack_reverse_comm(int n, int* list, double* buf) override;
  int pack_forward_comm(int n, int* list, double* buf, int pbc_flag, int* pbc) override;
  void unpack_forward_comm(int n, int first, double* buf) override;

  /// Hydrodynamic load on one disc [N/m, N m/m], physical units, from the last fluid step.
  struct Load {
    double fx = 0.0, fy = 0.0, torque = 0.0;
  };
  /// Wall time spent in each part of the coupled step since the fix was created.
  struct Timers {
    double mapping_s = 0.0;   // PsmField::clear + add_disc + finalize (ibb: clear + add_disc only)
    double fluid_s = 0.0;     // Solver::step (ibb: with its solid nodes, cut links and refill)
    double exchange_s = 0.0;  // loads to tags, and adding them to the atoms every DEM step
    long fluid_steps = 0;
    double halo_s = 0.0;  // several ranks: the lattice's halo exchange (waiting for the neighbours included)
    double comm_s = 0.0;  // several ranks: loads to owners and back (LAMMPS reverse/forward comm), reductions
    // CPU seconds of the process in the mapping and in Solver::step (not saved by checkpoints; fix
    // runout/psm_cuts reads them: the work, whatever else the machine runs).
    double mapping_cpu_s = 0.0, fluid_cpu_s = 0.0;
    double step_cpu_s = 0.0;  // the whole coupled step (end_of_step: mapping, fluid, halo, loads, comm)
  };

  // For the program that owns the LAMMPS instance (the collapse driver, tests, the benchmark).
  const LbmPsmParams& params() const { return params_; }
  /// The solver, units and sub-cycling ratio; created on the first init (or by prepare()).
  void prepare();
  bool prepared() const { return static_cast<bool>(solver_); }
  lbm::Solver& solver();
  const lbm::Solver& solver() const;
  const lbm::Units& units() const { return setup_.units; }
  int substeps() const { return setup_.substeps; }
  double dt_fluid() const { return setup_.units.dt(); }
  const Timers& timers() const { return timers_; }
  /// Largest lattice speed found by the scans done every `check` fluid steps (over all ranks).
  double max_lattice_velocity_seen() const { return max_lattice_velocity_; }
  /// True on several ranks: solver() is this rank's block.
  bool decomposed() const { return decomposed_; }
  /// Global column of the block's local column 0 (0 on one rank).
  int block_origin() const { return block_.col0; }
  /// The whole lattice for readers (measurements, fields, checkpoints): solver() on one rank; on several,
  /// the copy that gather_lattice() last filled on rank 0 (populations, step count and the PSM coverage
  /// of the last fluid step), which other ranks do not hold.
  const lbm::Solver& lattice() const;
  /// Collective on several ranks (a no-op on one): gathers the blocks into rank 0's lattice().
  void gather_lattice();
  /// Load of the disc with this tag (zero if it has none).
  Load load_of(long tag) const;
  /// Total fluid momentum [kg m/s per m] and the impulse still to be given to the discs by the stored loads
  /// before the next fluid step (for momentum balances). Collective on several ranks (global sums).
  std::array<double, 2> fluid_momentum() const;
  std::array<double, 2> pending_impulse() const;
  /// Lattice coordinates of a physical point.
  double lattice_x(double x) const { return (x - params_.x0) / params_.dx; }
  double lattice_y(double y) const { return (y - params_.y0) / params_.dx; }
  /// LAMMPS's x cuts now, in lattice columns (procgrid[0] + 1; fix runout/psm_cuts reads them too).
  std::vector<int> lammps_cuts() const;

  /// A disc as the last fluid step mapped it (lattice units: centre, hydrodynamic radius, velocity, spin).
  struct MappedDisc {
    long tag = 0;
    double cx = 0.0, cy = 0.0, r = 0.0, vx = 0.0, vy = 0.0, omega = 0.0;
  };
  /// Everything post_force, end_of_step and the owner's readers use besides the lattice, between two DEM
  /// steps: with the lattice it continues a run exactly.
  struct State {
    std::vector<Load> by_tag;  // loads applied on the next sub-steps (index = atom tag)
    long remaining_substeps = 0;
    std::array<double, 2> stored_sum{}, applied_sum{};
    Timers timers;
    double max_lattice_velocity = 0.0;
    std::vector<MappedDisc> mapped;  // the last mapping: replayed into the PSM field (solid fractions)
  };
  State state() const;
  /// The run's state as one rank would hold it: on several ranks (collective; valid on rank 0) the loads
  /// of every atom by tag, the discs mapped by their owners in tag order, the global load sums.
  State global_state();
  /// Gives a fix that has not run yet the lattice and state of a saved run (the same fix command and DEM
  /// step; the lattice's grid, operator, precision and tau are checked against this fix's). The PSM coverage
  /// of the last fluid step is rebuilt from state.mapped, so that readers of the solid fraction see what the
  /// saved run saw. On several ranks `solver` and `state` are the whole lattice and the global_state() (read
  /// on every rank): each rank takes its block: the saved files serve any rank count.
  void restore(lbm::Solver&& solver, State state);

 private:
  /// Stops the run: on all ranks (error->all), or from this rank alone (error->one) where the others may
  /// not see the condition.
  void fail(const std::string& message, bool this_rank_only = false);
  void fluid_step();
  /// Several ranks: this rank's columns from LAMMPS's subdomain cuts; sets config.nx and its ghost columns.
  /// Refuses what the decomposition does not support (grid, periodic x, an empty block).
  void decompose(lbm::SolverConfig& config);
  /// Collective: when LAMMPS's cuts moved (balance, fix balance, change_box), the blocks follow them.
  void follow_cuts();
  /// Collective: the discs of the last mapping from every rank, in tag order, each once (a disc near a cut is
  /// mapped on both sides, with the same values). `owned_only`: each from its owner's copy only. On rank 0
  /// (`to_all` false; empty elsewhere) or on every rank.
  std::vector<MappedDisc> gathered_discs(bool owned_only, bool to_all);
  /// The ghost cutoff the mapping needs (several ranks): largest hydrodynamic radius + 2 cells + skin.
  void raise_ghost_cutoff();
  /// Several ranks: the halo part of the solver exchanged with both neighbours (nonblocking MPI).
  void exchange_halo(int part);
  /// PSM or moving interpolated bounce-back discs on s, as the keyword coupling says.
  void enable_coupling(lbm::Solver& s) const;
  /// The key of a disc in the ibb field (IbbField::add_disc): its tag, so that a refilled node takes the
  /// velocity of the disc that covered it whatever order the atoms come in (on several ranks it changes
  /// whenever atoms migrate or ghosts are rebuilt, on any rank count at every LAMMPS atom sort).
  static long ibb_key(long tag) { return tag; }

  LbmPsmParams params_;
  LbmPsmSetup setup_;
  double dt_dem_ = 0.0;
  std::unique_ptr<lbm::Solver> solver_;
  std::vector<Load> by_tag_;  // index = atom tag
  std::vector<long> tag_of_particle_;
  std::vector<MappedDisc> mapped_;       // the discs of the last mapping (state() saves them)
  long remaining_substeps_ = 0;          // DEM steps that will still receive the stored loads
  std::array<double, 2> stored_sum_{};   // sum of the stored loads (their total force)
  std::array<double, 2> applied_sum_{};  // total force added by the last post_force
  Timers timers_;
  double max_lattice_velocity_ = 0.0;

  // Several ranks.
  struct Block {
    int first = 0;              // first owned global column
    int owned = 0;              // owned columns
    int col0 = 0;               // global column of local column 0 (first - 1 with a left ghost)
    int left = -1, right = -1;  // neighbour ranks (-1: a global edge)
  };
  bool decomposed_ = false;
  Block block_;
  std::vector<int> cuts_;             // global column cuts of the x slabs (procgrid[0] + 1)
  std::vector<int> local_of_mapped_;  // local atom index of each mapped disc
  std::vector<double> hydro_;         // 3 per local atom (owned + ghost): loads for the reverse comm
  std::vector<double> halo_out_[2], halo_in_[2];  // left, right
  std::unique_ptr<lbm::Solver> whole_;            // rank 0: the gathered lattice (gather_lattice)
  std::vector<long> owned_tags_;                  // the atoms this rank owned at the last fluid step
  std::vector<int> load_cuts_;  // the cuts at the last fluid step (or load spread, post_neighbor)
};

}  // namespace runout
