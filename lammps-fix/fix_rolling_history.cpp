#include "lammps-fix/fix_rolling_history.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unordered_set>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "neigh_list.h"
#include "pair.h"

namespace runout {

using namespace LAMMPS_NS;

namespace {
constexpr const char* kPairHistoryFix = "NEIGH_HISTORY_GRANULAR";

std::uint64_t pair_key(tagint i, tagint j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}
}  // namespace

FixRunoutRollingHistory::FixRunoutRollingHistory(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  if (narg != 5 || std::string(arg[3]) != "index")
    error->all(
        FLERR,
        std::string("fix runout/rolling_history: expected 'index K' (the first rolling history entry)"));
  char* end = nullptr;
  const long k = std::strtol(arg[4], &end, 10);
  if (end == arg[4] || *end != '\0' || k < 0)
    error->all(FLERR,
               std::string("fix runout/rolling_history: index needs an integer >= 0, got '") + arg[4] + "'");
  first_ = static_cast<int>(k);
  // NEIGH_HISTORY's write_restart (a global restart entry) redoes the transfer before the atoms are packed:
  // a global entry of ours, written after its (fix order), corrects the entries again.
  restart_global = 1;
}

int FixRunoutRollingHistory::setmask() { return FixConst::PRE_EXCHANGE; }

void FixRunoutRollingHistory::init() {
  const int history = modify->find_fix(kPairHistoryFix);
  if (history < 0)
    error->all(FLERR, std::string("fix runout/rolling_history: no fix NEIGH_HISTORY_GRANULAR (pair_style "
                                  "granular with a history must be defined)"));
  // Modify calls pre_exchange and post_run in the order of the fix list: ours must run after the pair's.
  if (modify->find_fix(id) < history)
    error->all(FLERR, std::string("fix runout/rolling_history must be defined after the pair style"));
  history_ = modify->fix[history];
}

void FixRunoutRollingHistory::pre_exchange() { make_rolling_entries_symmetric(); }

void FixRunoutRollingHistory::post_run() { make_rolling_entries_symmetric(); }

void FixRunoutRollingHistory::write_restart(FILE* fp) {
  make_rolling_entries_symmetric();
  if (comm->me == 0) {
    const int size = 0;  // no state of our own: an empty entry, as NEIGH_HISTORY writes
    std::fwrite(&size, sizeof(int), 1, fp);
  }
}

void FixRunoutRollingHistory::make_rolling_entries_symmetric() {
  NeighList* list = force->pair ? force->pair->list : nullptr;
  if (!history_ || !list) return;
  const tagint* tag = atom->tag;
  // NEIGH_HISTORY wrote each contact of the list as it is for i (the list's owner of the pair) and negated
  // for j. With newton on, a contact is in exactly one rank's list, its i owned there: an owned grain's
  // entry is i's iff this rank lists the pair (this grain, partner).
  std::unordered_set<std::uint64_t> listed;
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const int* jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; ++jj)
      listed.insert(pair_key(tag[i], tag[jlist[jj] & NEIGHMASK]));
  }
  // pack_exchange / unpack_exchange: the one public way to read and rewrite an atom's partner list
  // (npartner, then per partner its tag and its history values). maxsize_restart is NEIGH_HISTORY's
  // largest atom as of the pre_exchange it has just run, (values + 1) x partners + 2.
  const auto largest = static_cast<std::size_t>(history_->maxsize_restart());
  if (buffer_.size() < largest) buffer_.resize(largest);
  for (int a = 0; a < atom->nlocal; ++a) {
    const int size = history_->pack_exchange(a, buffer_.data());
    const int partners = static_cast<int>(buffer_[0]);
    if (partners == 0) continue;
    const int stride = (size - 1) / partners;  // the partner's tag and its history values
    if (stride - 1 < first_ + 3)
      error->one(FLERR, "fix runout/rolling_history: the pair history has " + std::to_string(stride - 1) +
                            " values, fewer than index + 3");
    bool changed = false;
    for (int k = 0; k < partners; ++k) {
      double* entry = &buffer_[static_cast<std::size_t>(1 + k * stride)];
      if (listed.count(pair_key(tag[a], static_cast<tagint>(entry[0])))) continue;
      for (int c = 0; c < 3; ++c) entry[1 + first_ + c] = -entry[1 + first_ + c];
      changed = true;
      ++corrected_;
    }
    if (changed) history_->unpack_exchange(a, buffer_.data());
  }
}

}  // namespace runout
