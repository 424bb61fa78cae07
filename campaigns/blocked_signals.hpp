// SIGINT/SIGTERM/SIGHUP blocked and polled by a process that waits on work (the runner, the Slurm
// submitter): no handler, no global flag.
#pragma once

#include <signal.h>

namespace runout::campaigns {

/// Blocks SIGINT/SIGTERM/SIGHUP for the runner's lifetime (they are polled, not handled asynchronously:
/// no handler, no global flag); restores the mask on exit.
class BlockedSignals {
 public:
  BlockedSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGHUP);
    sigprocmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockedSignals() {
    // Discard what arrived, so that unblocking does not kill us after a clean shutdown.
    timespec zero{0, 0};
    while (sigtimedwait(&set_, nullptr, &zero) > 0) {
    }
    sigprocmask(SIG_SETMASK, &old_, nullptr);
  }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;
  /// The pending signal, if any (consumed).
  int pending() {
    timespec zero{0, 0};
    const int s = sigtimedwait(&set_, nullptr, &zero);
    return s > 0 ? s : 0;
  }

 private:
  sigset_t set_{}, old_{};
};

}  // namespace runout::campaigns
