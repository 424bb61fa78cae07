#include "lammps-fix/register_styles.hpp"

#include "lammps-fix/fix_lbm_psm.h"
#include "lammps-fix/fix_psm_cuts.h"
#include "lammps-fix/fix_rolling_history.h"
#include "lammps-fix/fix_runout_guard.h"
#include "lammps.h"
#include "modify.h"

namespace runout {

namespace {
template <class FixType>
LAMMPS_NS::Fix* create_fix(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg) {
  return new FixType(lmp, narg, arg);  // ownership passes to LAMMPS's Modify, which deletes it
}
}  // namespace

void register_styles(LAMMPS_NS::LAMMPS* lmp) {
  (*lmp->modify->fix_map)["runout/guard"] = &create_fix<FixRunoutGuard>;
  (*lmp->modify->fix_map)["lbm/psm"] = &create_fix<FixLbmPsm>;
  (*lmp->modify->fix_map)["runout/rolling_history"] = &create_fix<FixRunoutRollingHistory>;
  (*lmp->modify->fix_map)["runout/psm_cuts"] = &create_fix<FixPsmCuts>;
}

}  // namespace runout
