// Library-level benchmarks (the CLI `runout bench lbm` wraps these): lattice updates per second of the solver
// and a STREAM-like memory bandwidth, so that a roofline fraction can be reported in the same run.
#pragma once

#include <cstddef>

#include "lbmcore/config.hpp"

namespace runout::lbm {

struct BenchmarkConfig {
  int nx = 2048;
  int ny = 2048;
  long steps = 50;
  long warmup_steps = 2;
  Operator op = Operator::kTrt;
  bool les = false;
  double tau = 0.6;
  /// With psm_discs > 0: that many discs of radius psm_radius (cells) packed in rows from the bottom-left
  /// corner (centre spacing 2.6 radii), moving slowly, remapped (PsmField::clear + add_disc) before every
  /// step (Noble-Torczynski weighting); the mapping is timed apart from the step.
  int psm_discs = 0;
  double psm_radius = 5.6;
};

struct BenchmarkResult {
  double mlups = 0.0;    ///< million lattice updates per second (fluid cells x steps / time)
  double seconds = 0.0;  ///< timed part only
  long updates = 0;
  int threads = 1;
  double mapping_seconds = 0.0;  ///< PSM coverage mapping over the timed steps (0 without PSM)
  long psm_cells = 0;            ///< covered cells in the last step
  /// Bytes read + written per update by the kernel as counted for the roofline (9 loads + 9 stores of
  /// doubles = 144 B). With non-temporal stores (default on grids > 32 MiB per population grid) that is also
  /// what moves; with ordinary stores the write-allocate read of the destination adds 72 B (216 B).
  double bytes_per_update = 144.0;
  bool nontemporal_stores = false;
};

/// Runs a doubly periodic nx x ny shear flow for warmup + steps steps with the chosen operator (and PSM discs
/// when psm_discs > 0). mlups counts every cell of the grid.
BenchmarkResult benchmark_lbm(const BenchmarkConfig& config);

struct BandwidthResult {
  double gbs = 0.0;  ///< best of the repetitions, bytes read + written per second / 1e9
  /// The same copy with non-temporal stores (no write-allocate; x86 only, else 0): the bandwidth that the
  /// kernel's streaming-store path can use, so the right one for its roofline bound.
  double gbs_nontemporal = 0.0;
  std::size_t array_bytes = 0;  ///< size of each of the two arrays
  std::size_t llc_bytes = 0;    ///< last-level cache size reported by the OS (0 if unknown)
  int threads = 1;
};

/// STREAM-like copy b[i] = a[i] over two arrays of array_bytes each (0: 4 x the last-level cache, at least
/// 256 MiB, at most 1/8 of physical memory), counting 16 bytes per element (read + write; the write-allocate
/// read is not counted, as in STREAM), once with ordinary and once with non-temporal stores. OpenMP threads
/// as set by the caller (OMP_NUM_THREADS).
BandwidthResult measure_bandwidth(std::size_t array_bytes = 0, int repetitions = 5);

}  // namespace runout::lbm
