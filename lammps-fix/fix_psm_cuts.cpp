#include "lammps-fix/fix_psm_cuts.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "lammps-fix/fix_lbm_psm.h"
#include "lbmcore/solver.hpp"
#include "modify.h"
#include "neighbor.h"
#include "timer.h"
#include "update.h"
#include "utils.h"

namespace runout {

using namespace LAMMPS_NS;

namespace {
/// The ratio in use lies on a grid of half octaves from the fix's starting ratio R (R 2^(k/2)) and moves to
/// the grid point nearest the measured ratio only when the measurement lies more than kHysteresisLog2
/// octaves from it: the timers vary by a few % from run to run (much more on a loaded machine), the cuts
/// must not, so that the same run gives the same result twice unless a measurement falls within ~10 % of
/// a switching point (R 2^(k/2 +- 0.375)).
constexpr double kGridStepLog2 = 0.5, kHysteresisLog2 = 0.375;
constexpr const char* kUsage =
    "fix runout/psm_cuts: expected 'every N fluid FIX_ID ratio R [threshold T] [measure yes|no]'";

double positive_number(Error* error, const char* key, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v <= 0.0)
    error->all(FLERR, std::string("fix runout/psm_cuts: ") + key + " needs a number > 0, got '" + text + "'");
  return v;
}

}  // namespace

FixPsmCuts::FixPsmCuts(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  bool have_every = false, have_ratio = false;
  for (int i = 3; i < narg; i += 2) {
    if (i + 1 >= narg) error->all(FLERR, std::string(kUsage));
    const std::string key = arg[i];
    if (key == "every") {
      const double v = positive_number(error, "every", arg[i + 1]);
      if (v != std::floor(v) || v > 1e9)
        error->all(FLERR, std::string("fix runout/psm_cuts: every needs a whole number of DEM steps, got '") +
                              arg[i + 1] + "'");
      every_ = static_cast<int>(v);
      have_every = true;
    } else if (key == "fluid") {
      fluid_id_ = arg[i + 1];
    } else if (key == "ratio") {
      start_ratio_ = stats_.ratio_in_use = positive_number(error, "ratio", arg[i + 1]);
      have_ratio = true;
    } else if (key == "measure") {
      const std::string v = arg[i + 1];
      if (v != "yes" && v != "no")
        error->all(FLERR, "fix runout/psm_cuts: measure needs yes or no, got '" + v + "'");
      measure_ = v == "yes";
    } else if (key == "threshold") {
      threshold_ = positive_number(error, "threshold", arg[i + 1]);
      if (threshold_ <= 1.0)
        error->all(FLERR, std::string("fix runout/psm_cuts: threshold needs a number > 1 (max/mean), got '") +
                              arg[i + 1] + "'");
    } else {
      error->all(FLERR, std::string(kUsage) + ", got '" + key + "'");
    }
  }
  if (!have_every || !have_ratio || fluid_id_.empty()) error->all(FLERR, std::string(kUsage));
  // As fix balance: a reneighbour step when a check is due, and a box whose subdomains change (the
  // integrator then redoes comm->setup and the neighbour bins after pre_exchange).
  force_reneighbor = 1;
  next_reneighbor = -1;
  box_change = BOX_CHANGE_DOMAIN;
}

int FixPsmCuts::setmask() { return FixConst::PRE_EXCHANGE | FixConst::POST_RUN; }

void FixPsmCuts::init() {
  const int f = modify->find_fix(fluid_id_);
  fluid_ = f >= 0 ? dynamic_cast<FixLbmPsm*>(modify->fix[f]) : nullptr;
  if (!fluid_) error->all(FLERR, "fix runout/psm_cuts: no fix lbm/psm with ID " + fluid_id_);
  // Modify calls pre_exchange in the order of the fix list: the pair's history must be in the atoms'
  // arrays (NEIGH_HISTORY's pre_exchange) before the atoms migrate to their new owners.
  const int history = modify->find_fix("NEIGH_HISTORY_GRANULAR");
  if (history >= 0 && modify->find_fix(id) < history)
    error->all(FLERR, std::string("fix runout/psm_cuts must be defined after the pair style"));
  // This LAMMPS's timers record CPU time at level full only (`timer full`; normal records wall time alone).
  if (!timer->has_full())
    error->all(FLERR, std::string("fix runout/psm_cuts needs `timer full` (the CPU times of pair, neighbour "
                                  "and fixes it measures the grains' cost by)"));
  if (comm->layout == Comm::LAYOUT_TILED || comm->procgrid[1] != 1 || comm->procgrid[2] != 1)
    error->all(FLERR, std::string("fix runout/psm_cuts needs a Px x 1 x 1 processor grid of bricks"));
}

void FixPsmCuts::read_timers(double& grain_s, double& fluid_s) const {
  const FixLbmPsm::Timers& t = fluid_->timers();
  // CPU time, not wall time: on a shared machine the wall time of a part holds whatever the scheduler gave
  // to other processes meanwhile (on small_wet under load the ratio read off wall times swung by a factor
  // 10 between intervals). A grain's work: the mapping and everything LAMMPS times as pair, neighbour and
  // fixes (integration, walls, gravity, the loads added each step) less the coupled step's own time (the
  // fluid step and its messages, fix lbm/psm's end_of_step). Pair, neighbour and these fixes do no MPI.
  // LAMMPS's timers restart at every run command: the finished runs' readings are kept (post_run).
  grain_s = t.mapping_cpu_s - t.step_cpu_s + lammps_cpu_done_ + lammps_cpu_now();
  fluid_s = t.fluid_cpu_s;
}

double FixPsmCuts::lammps_cpu_now() const {
  return timer->get_cpu(Timer::PAIR) + timer->get_cpu(Timer::NEIGH) + timer->get_cpu(Timer::MODIFY);
}

void FixPsmCuts::post_run() { lammps_cpu_done_ += lammps_cpu_now(); }

void FixPsmCuts::setup_pre_exchange() {
  // The interval starts here; no re-set at a setup (the cuts of the run's start are the caller's).
  read_timers(grain_s0_, fluid_s0_);
  next_ = (update->ntimestep / every_) * every_ + every_;
  next_reneighbor = next_;
}

void FixPsmCuts::pre_exchange() {
  if (update->ntimestep < next_) return;
  next_ = (update->ntimestep / every_) * every_ + every_;
  next_reneighbor = next_;
  if (comm->nprocs == 1) return;
  check_cuts();
}

std::vector<int> FixPsmCuts::equal_share_cuts(const std::vector<double>& cost, int slabs,
                                              const std::vector<int>& lo, const std::vector<int>& hi) {
  const int nx = static_cast<int>(cost.size());
  std::vector<double> prefix(cost.size() + 1, 0.0);  // prefix[c]: the cost of the columns left of face c
  for (int c = 0; c < nx; ++c) prefix[c + 1] = prefix[c] + cost[c];
  std::vector<int> cuts(static_cast<std::size_t>(slabs) + 1, 0);
  cuts[slabs] = nx;
  int c = 0;
  for (int k = 1; k < slabs; ++k) {
    const double target = prefix[nx] * k / slabs;
    while (c < nx && prefix[c + 1] < target) ++c;  // face c + 1 is the first at or past the target
    const int face = c + 1 <= nx && prefix[c + 1] - target < target - prefix[c] ? c + 1 : c;
    cuts[k] = lo[k] <= hi[k] ? std::clamp(face, lo[k], hi[k]) : face;
  }
  return cuts;
}

double FixPsmCuts::imbalance(const std::vector<double>& cost, const std::vector<int>& cuts) {
  const int slabs = static_cast<int>(cuts.size()) - 1;
  double total = 0.0, worst = 0.0;
  for (int k = 0; k < slabs; ++k) {
    double slab = 0.0;
    for (int c = cuts[k]; c < cuts[k + 1]; ++c) slab += cost[c];
    total += slab;
    worst = std::max(worst, slab);
  }
  return total > 0.0 ? worst / (total / slabs) : 1.0;
}

void FixPsmCuts::check_cuts() {
  const LbmPsmParams& p = fluid_->params();
  const int nx = p.nx, px = comm->procgrid[0];
  // 1. Grains by lattice column (centre), summed on rank 0 (counts: exact in doubles, any order).
  std::vector<double> mine(static_cast<std::size_t>(nx) + 4, 0.0), all(mine.size(), 0.0);
  long owned = 0;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double c = std::floor((atom->x[i][0] - p.x0) / p.dx);
    mine[static_cast<std::size_t>(std::clamp(c, 0.0, nx - 1.0))] += 1.0;
    ++owned;
  }
  // 2. This rank's seconds over the interval: grain work per owned grain, fluid work per stepped column.
  double grain_s = 0.0, fluid_s = 0.0;
  read_timers(grain_s, fluid_s);
  mine[nx] = grain_s - grain_s0_;
  mine[nx + 1] = fluid_s - fluid_s0_;
  mine[nx + 2] = static_cast<double>(owned);
  mine[nx + 3] = fluid_->prepared() ? fluid_->solver().nx() : 0.0;
  grain_s0_ = grain_s;
  fluid_s0_ = fluid_s;
  MPI_Reduce(mine.data(), all.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, 0, world);

  // 3. Rank 0 decides (one set of sums, one answer), everyone takes its cuts.
  const std::vector<int> now = fluid_->lammps_cuts();
  std::vector<int> cuts = now;
  double decision[4] = {stats_.ratio_in_use, 0.0, 1.0,
                        1.0};  // ratio in use, measured, imbalance before/after
  if (comm->me == 0) {
    // Over all intervals since the fix was created (one interval's reading swings by a factor 10 on a
    // loaded machine, measured on small_wet: the run's average is the estimate).
    for (int k = 0; k < 4; ++k) measured_[k] += all[nx + k];
    const double grain_per = measured_[2] > 0.0 ? measured_[0] / measured_[2] : 0.0;
    const double column_per = measured_[3] > 0.0 ? measured_[1] / measured_[3] : 0.0;
    double& ratio = decision[0];
    if (grain_per > 0.0 && column_per > 0.0) {
      decision[1] = grain_per / column_per;
      if (measure_ && std::abs(std::log2(decision[1] / ratio)) > kHysteresisLog2)
        ratio = start_ratio_ *
                std::exp2(kGridStepLog2 * std::round(std::log2(decision[1] / start_ratio_) / kGridStepLog2));
    }
    std::vector<double> cost(static_cast<std::size_t>(nx));
    for (int c = 0; c < nx; ++c) cost[c] = 1.0 + ratio * all[c];
    decision[2] = decision[3] = imbalance(cost, now);
    if (decision[2] > threshold_) {
      // A cut moves at most to where every atom stays within one slab of its new owner (atoms lie at most
      // half the skin outside their subdomain at a reneighbour step): the step's comm->exchange, which
      // hands atoms to the neighbouring slabs only, migrates them all.
      const int margin = static_cast<int>(std::ceil(neighbor->skin / p.dx)) + 1;
      std::vector<int> lo(now.size(), 0), hi(now.size(), nx);
      for (int k = 1; k < px; ++k) {
        lo[k] = std::max(now[k - 1] + margin, 1);
        hi[k] = std::min(now[k + 1] - margin, nx - 1);
      }
      std::vector<int> proposed = equal_share_cuts(cost, px, lo, hi);
      bool valid = true;
      for (int k = 0; k < px; ++k) valid = valid && proposed[k + 1] > proposed[k];
      for (int k = 1; k < px; ++k) {  // the lattice may reach beyond the box: a cut must lie inside it
        const double f = (p.x0 + proposed[k] * p.dx - domain->boxlo[0]) / domain->prd[0];
        valid = valid && f > 0.0 && f < 1.0;
      }
      const double after = valid ? imbalance(cost, proposed) : decision[2];
      if (valid && after < decision[2]) {
        cuts = proposed;
        decision[3] = after;
      }
    }
  }
  MPI_Bcast(decision, 4, MPI_DOUBLE, 0, world);
  MPI_Bcast(cuts.data(), px + 1, MPI_INT, 0, world);
  if (comm->me == 0 && (cuts != now || decision[0] != stats_.ratio_in_use)) {
    std::string columns;
    for (int c : cuts) columns += " " + std::to_string(c);
    utils::logmesg(lmp, "fix runout/psm_cuts: step " + std::to_string(update->ntimestep) +
                            ", grain cost measured " + std::to_string(decision[1]) + " columns, in use " +
                            std::to_string(decision[0]) + "; predicted max/mean " +
                            std::to_string(decision[2]) + " -> " + std::to_string(decision[3]) +
                            "; cuts at columns" + columns + "\n");
  }
  ++stats_.checks;
  stats_.ratio_in_use = decision[0];
  stats_.ratio_measured = decision[1];
  stats_.imbalance_before = decision[2];
  stats_.imbalance_after = decision[3];
  stats_.cuts = cuts;
  if (cuts == now) return;
  // 4. The new subdomains, at lattice faces (fix lbm/psm rounds them back to the same columns).
  comm->layout = Comm::LAYOUT_NONUNIFORM;
  for (int k = 1; k < px; ++k) comm->xsplit[k] = (p.x0 + cuts[k] * p.dx - domain->boxlo[0]) / domain->prd[0];
  domain->set_local_box();
  domain->subbox_too_small_check(neighbor->skin);
  ++stats_.resets;
}

}  // namespace runout
