// fix ID group runout/guard every N vmax V
//
// Stops a run that has gone numerically unstable before it can produce numbers: every N steps it checks
// that every grain of the group has finite position and velocity and a speed below V (m/s), and otherwise
// ends the run with the step, the atom tag, its position and the offending value. A DEM step too large
// for the contact stiffness shows up as exploding grain speeds long before anything else.
#pragma once

#include "fix.h"

namespace runout {

class FixRunoutGuard : public LAMMPS_NS::Fix {
 public:
  FixRunoutGuard(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  int setmask() override;
  void end_of_step() override;

 private:
  double speed_limit_ = 0.0;
};

}  // namespace runout
