// fix ID group runout/psm_cuts every N fluid FLUID_ID ratio R [threshold T] [measure yes|no]
//   (docs/fix_lbm_psm.md)
//
// Re-sets the x cuts of a submerged run on several MPI ranks during the run, by measured cost, without a
// `balance` command (each of which re-inits the system, and this LAMMPS's fix wall/gran then converts its
// Tsuji damping input again). Every N DEM steps, on a reneighbour step it forces (pre_exchange, as LAMMPS's
// fix balance does), it
//   1. counts the grains of the group by lattice column (centre in the column) over all ranks,
//   2. measures the cost of a grain against a lattice column, over the intervals so far, on every rank: fluid
//      CPU seconds per stepped column (fix lbm/psm's Solver::step) and grain CPU seconds per owned grain (fix
//      lbm/psm's mapping + LAMMPS's pair and neighbour parts), summed over the ranks,
//   3. predicts each rank's cost with its current cuts (a column costs 1, a grain `ratio` columns) and,
//      when max/mean exceeds the threshold, cuts the lattice at equal shares: comm->xsplit,
//      domain->set_local_box(); the following comm->exchange migrates the atoms (a cut moves by at most
//      what keeps every atom within one slab of its new owner), fix lbm/psm's blocks follow at its next
//      fluid step.
// The ratio in use starts at R (the one of the static cuts set before) and moves on a grid of half octaves
// (R 2^(k/2)) to the point nearest the measured one only when that lies more than 0.375 octave away
// (hysteresis): cuts that follow the grains at a fixed ratio are a function of the state, so that the same
// run on the same rank count gives the same result twice; a ratio read off the timers at each check would
// not. Re-sets and ratio changes are written to the LAMMPS log.
// Needs `timer full` (this LAMMPS records CPU times at that level only). measure no keeps R for the whole run
// (tests: cuts that depend on the grains alone). Default threshold 1.05. One rank: nothing to do (runout
// defines the fix on several ranks only). LAMMPS headers used: fix.h, comm.h (xsplit, layout), domain.h
// (set_local_box), timer.h, modify.h, atom.h, neighbor.h, error.h; irregular.h is not installed, so atoms
// migrate by the step's own comm->exchange.
#pragma once

#include <string>
#include <vector>

#include "fix.h"

namespace runout {

class FixLbmPsm;

class FixPsmCuts : public LAMMPS_NS::Fix {
 public:
  FixPsmCuts(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void post_run() override;

  /// What the re-sets did so far (the same on every rank).
  struct Stats {
    long checks = 0;                // cost evaluations (every N DEM steps)
    long resets = 0;                // of which moved the cuts
    double ratio_in_use = 0.0;      // a grain's cost in lattice columns used for the cuts
    double ratio_measured = 0.0;    // measured over the run so far (0 before the first interval)
    double imbalance_before = 1.0;  // predicted max/mean of the cuts found at the last check
    double imbalance_after = 1.0;   // predicted max/mean of the cuts left at the last check
    std::vector<int> cuts;          // the x cuts in lattice columns after the last check (Px + 1)
  };
  const Stats& stats() const { return stats_; }

  /// The cuts at equal shares of `cost` (one entry per lattice column) for `slabs` slabs, each cut kept in
  /// [lo[k], hi[k]] (k = 1 .. slabs - 1; lo, hi of size slabs + 1).
  static std::vector<int> equal_share_cuts(const std::vector<double>& cost, int slabs,
                                           const std::vector<int>& lo, const std::vector<int>& hi);
  /// max/mean of the slabs' summed cost for these cuts.
  static double imbalance(const std::vector<double>& cost, const std::vector<int>& cuts);

 private:
  void check_cuts();
  /// This rank's grain CPU seconds (lbm/psm mapping, LAMMPS pair + neighbour) and fluid CPU seconds now.
  void read_timers(double& grain_s, double& fluid_s) const;
  /// LAMMPS's pair + neighbour + fix CPU seconds of the current run.
  double lammps_cpu_now() const;

  int every_ = 0;
  double threshold_ = 1.05;
  double start_ratio_ = 0.0;  // R: the grid of ratios in use is R 2^(k/2)
  bool measure_ = true;
  LAMMPS_NS::bigint next_ = 0;
  FixLbmPsm* fluid_ = nullptr;  // owned by LAMMPS's Modify
  std::string fluid_id_;
  double grain_s0_ = 0.0, fluid_s0_ = 0.0;  // timers at the start of the interval
  double lammps_cpu_done_ = 0.0;            // lammps_cpu_now() summed over the finished runs
  double measured_[4] = {};  // rank 0: grain s, fluid s, grains, columns summed over ranks and intervals
  Stats stats_;
};

}  // namespace runout
