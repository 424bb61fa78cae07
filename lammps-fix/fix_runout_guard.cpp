#include "lammps-fix/fix_runout_guard.h"

#include <mpi.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "update.h"

namespace runout {

using namespace LAMMPS_NS;

namespace {
double parse_positive(Error* error, const std::string& keyword, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
    error->all(FLERR,
               "fix runout/guard: keyword " + keyword + " needs a positive number, got '" + text + "'");
  return v;
}
}  // namespace

FixRunoutGuard::FixRunoutGuard(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  nevery = 100;
  for (int i = 3; i < narg; i += 2) {
    const std::string keyword = arg[i];
    if (i + 1 >= narg) error->all(FLERR, "fix runout/guard: keyword " + keyword + " needs a value");
    if (keyword == "every") {
      nevery = static_cast<int>(parse_positive(error, keyword, arg[i + 1]));
    } else if (keyword == "vmax") {
      speed_limit_ = parse_positive(error, keyword, arg[i + 1]);
    } else {
      error->all(FLERR, "fix runout/guard: unknown keyword '" + keyword + "' (known: every, vmax)");
    }
  }
  if (speed_limit_ <= 0.0) error->all(FLERR, std::string("fix runout/guard: keyword vmax is required"));
}

int FixRunoutGuard::setmask() { return FixConst::END_OF_STEP; }

void FixRunoutGuard::end_of_step() {
  // Worst offender on this rank: non-finite values rank above any finite speed.
  struct {
    double badness;
    int rank;
  } local{-1.0, comm->me}, global{};
  int worst = -1;
  double** x = atom->x;
  double** v = atom->v;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double speed = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    const bool finite = std::isfinite(speed) && std::isfinite(x[i][0]) && std::isfinite(x[i][1]);
    const double badness = finite ? speed / speed_limit_ : 1e300;
    if (badness > 1.0 && badness > local.badness) {
      local.badness = badness;
      worst = i;
    }
  }
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  if (global.badness <= 1.0) return;
  // The owner describes the offender; everyone stops with the same message.
  double info[6] = {0, 0, 0, 0, 0, 0};
  if (comm->me == global.rank && worst >= 0) {
    info[0] = static_cast<double>(atom->tag[worst]);
    info[1] = x[worst][0];
    info[2] = x[worst][1];
    info[3] = v[worst][0];
    info[4] = v[worst][1];
    info[5] = std::sqrt(v[worst][0] * v[worst][0] + v[worst][1] * v[worst][1]);
  }
  MPI_Bcast(info, 6, MPI_DOUBLE, global.rank, world);
  std::ostringstream msg;
  msg.precision(6);
  msg << "numerical instability at step " << update->ntimestep << ": grain " << static_cast<long>(info[0])
      << " at (" << info[1] << ", " << info[2] << ") m has velocity (" << info[3] << ", " << info[4]
      << ") m/s, speed " << info[5] << " m/s exceeds the limit " << speed_limit_
      << " m/s (or is not finite); reduce the DEM time step (dem.dt_factor)";
  error->all(FLERR, msg.str());
}

}  // namespace runout
