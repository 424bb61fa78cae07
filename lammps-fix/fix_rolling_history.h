// fix ID group runout/rolling_history index K
//
// Keeps the rolling history of pair_style granular (`rolling sds`) the same on both sides of a contact.
// Between neighbor-list builds (and at the end of every run, i.e. before a restart is written) this
// LAMMPS's fix NEIGH_HISTORY copies each contact's history from the pair list into the partner lists of
// both grains, the second one negated (the Jan 2022 pair granular has no transfer rule for rolling). The
// rolling displacement is not antisymmetric: v_roll = R_eff (omega_i - omega_j) x n_ij is the same seen
// from j (both factors flip; Wang et al., Particuology 23, 49 (2015), eq. 31). So whenever the next list
// holds the pair the other way round (another grain order after an atom sort, a grain in another bin, a
// contact across a rank boundary, a restart read on another rank count), its rolling spring restarts with
// the wrong sign, and the rolling torque reverses. Runs right after NEIGH_HISTORY_GRANULAR's pre_exchange,
// post_run and write_restart (which does the transfer once more before the atoms are written) and negates the
// rolling entries (history indices K..K+2) that it wrote for the second grain, so both grains hold the
// contact's rolling displacement as it is. Must be defined after the pair style (checked at init).
#pragma once

#include <cstdio>
#include <vector>

#include "fix.h"

namespace runout {

class FixRunoutRollingHistory : public LAMMPS_NS::Fix {
 public:
  FixRunoutRollingHistory(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  int setmask() override;
  void init() override;
  void pre_exchange() override;
  void post_run() override;
  void write_restart(FILE* fp) override;

  /// Partner entries whose rolling history this fix has negated since it was created (this rank).
  long long corrected() const { return corrected_; }

 private:
  void make_rolling_entries_symmetric();

  LAMMPS_NS::Fix* history_ = nullptr;  // the pair's NEIGH_HISTORY_GRANULAR (owned by LAMMPS's Modify)
  int first_ = 0;                      // index of the first rolling component in a contact's history
  std::vector<double> buffer_;
  long long corrected_ = 0;
};

}  // namespace runout
