// Library-level benchmarks (the CLI `runout bench lbm` wraps these): lattice updates per second of the
// solver, the machine's memory bandwidth and floating-point peak measured in the same process, and the
// kernel's bytes and flops per update, so that a roofline bound and the fraction reached can be reported
// together.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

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
  Precision precision = Precision::kFloat64;
  Streaming streaming = Streaming::kInPlace;
  /// OpenMP threads for this benchmark (0: the OpenMP default, e.g. OMP_NUM_THREADS).
  int threads = 0;
  /// With psm_discs > 0: that many discs of radius psm_radius (cells) packed in rows from the bottom-left
  /// corner (centre spacing 2.6 radii), moving slowly, remapped (PsmField::clear + add_disc) before every
  /// step (Noble-Torczynski weighting); the mapping is timed apart from the step.
  int psm_discs = 0;
  double psm_radius = 5.6;
};

struct BenchmarkResult {
  double mlups = 0.0;    ///< million lattice updates per second (cells x steps / time of the steps)
  double seconds = 0.0;  ///< timed steps, PSM mapping excluded
  /// Process CPU time of the timed steps and mapping (all threads). On a shared machine updates /
  /// (cpu_seconds / threads) is the speed while scheduled: a diagnostic of contention, not a substitute for
  /// mlups.
  double cpu_seconds = 0.0;
  long updates = 0;
  int threads = 1;
  double mapping_seconds = 0.0;  ///< PSM coverage mapping over the timed steps (0 without PSM)
  long psm_cells = 0;            ///< covered cells in the last step
  /// Bytes read + written per update by the kernel as counted for the roofline: 9 loads + 9 stores of
  /// doubles = 144 B (72 B in single precision). With non-temporal stores (default on grids > 32 MiB per
  /// population grid) that is also what moves; with ordinary stores the write-allocate read of the
  /// destination adds half again (216 B, 108 B). With PSM, plus the covered cells' records (see
  /// kernel_cost()).
  double bytes_per_update = 144.0;
  bool nontemporal_stores = false;
  /// In-place (AA) streaming: 144 B (72 B) per update, the stores going to lines just read.
  bool in_place_streaming = false;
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

/// Memory bandwidth for a roofline: several STREAM-like kernels over arrays of array_bytes in total per
/// side (0: 4 x the last-level cache, at least 1 GiB, at most 1/8 of physical memory), each counting the
/// bytes that actually cross the memory interface. best_gbs, the largest, is the bound's bandwidth.
struct MemoryBandwidth {
  /// b[i] = a[i], ordinary stores: 24 B per element where the write-allocate read of b is observed (see
  /// write_allocate_observed), else 16 B.
  double copy_gbs = 0.0;
  double copy_nt_gbs = 0.0;  ///< the same with non-temporal stores: 16 B per element (x86, else 0)
  /// 9 source arrays to 9 destination arrays with non-temporal stores, 16 B per element: the access pattern
  /// of the two-grid structure-of-arrays kernel (x86, else 0).
  double copy9_nt_gbs = 0.0;
  /// 9 arrays scaled in place, 16 B per element (read + write-back): the pattern of in-place streaming.
  double update9_gbs = 0.0;
  /// Write-allocate probe (x86): b[i] = s * i with ordinary and with non-temporal stores, 8 B per element
  /// counted. Where ordinary stores read each line first the plain fill moves twice the counted bytes and
  /// runs at about half the non-temporal fill's counted rate; some processors skip that read for whole-line
  /// writes (measured on the AMD EPYC development VM: the plain copy ran at 53.7 GB/s with 24 B counted
  /// against 33-37 GB/s for every non-temporal kernel). write_allocate_observed = fill_gbs < 0.75 x
  /// fill_nt_gbs; elsewhere (no SSE2) the read is assumed.
  double fill_gbs = 0.0;
  double fill_nt_gbs = 0.0;
  bool write_allocate_observed = true;
  double best_gbs = 0.0;  ///< max of the kernels above (the fills excluded: they only read nothing)
  std::string best_kernel;
  std::size_t array_bytes = 0;  ///< bytes per side (source or destination)
  std::size_t llc_bytes = 0;    ///< last-level cache size reported by the OS (0 if unknown)
  int threads = 1;
};
MemoryBandwidth measure_memory_bandwidth(int threads = 0, std::size_t array_bytes = 0, int repetitions = 3);

/// Floating-point peak: every thread runs independent chains of fused multiply-adds on vectors of 8 doubles
/// (as wide as the build's SIMD), counting 2 flops per FMA per lane.
struct FlopPeak {
  double gflops = 0.0;
  int threads = 1;
  int fma_chains = 0;
};
FlopPeak measure_fma_peak(int threads = 0, double seconds = 0.2);

/// Bytes and flops per fluid-cell update of the bulk kernel for a configuration. Flops are counted in
/// source: the collision operator (the same template the kernel runs, collision.hpp) is instantiated on a
/// counting number type that counts every +, -, *, / and sqrt on per-cell values (per-step constants such as
/// 1/tau are not counted; an FMA counts 2; a division or a square root counts 1). Single precision adds the
/// 9 + 9 shift additions (f = g + w_q on load, g = f - w_q on store). With PSM, covered_fraction of the
/// cells additionally pay the PSM collision's extra flops and their record's bytes.
struct KernelCost {
  double flops_per_update = 0.0;
  double bytes_per_update = 0.0;
  double collision_flops = 0.0;  ///< per fluid cell, without PSM
  double psm_extra_flops = 0.0;  ///< per covered cell, on top of collision_flops
  double psm_extra_bytes = 0.0;  ///< per covered cell: its record read
};
/// no_write_allocate: the stores move only their own bytes (non-temporal stores, or in-place streaming
/// whose stores hit lines just read): 2 x 9 populations; otherwise 3 x 9 (the write-allocate read).
KernelCost kernel_cost(Operator op, bool les, bool forced, Precision precision, bool no_write_allocate,
                       double covered_fraction = 0.0);

/// Everything `runout bench lbm` reports: one benchmark with the bandwidth and FMA peak measured in the same
/// process (bandwidth before and after the run; the larger is used), the bound
/// min(bandwidth / bytes per update, peak / flops per update) and the fraction of it reached.
struct RooflineReport {
  BenchmarkConfig config;
  BenchmarkResult result;
  MemoryBandwidth bandwidth;  ///< the better of the measurements before and after the run
  double bandwidth_before_gbs = 0.0;
  double bandwidth_after_gbs = 0.0;
  FlopPeak peak;
  KernelCost cost;
  double memory_bound_mlups = 0.0;
  double compute_bound_mlups = 0.0;
  double bound_mlups = 0.0;
  double fraction_of_bound = 0.0;
  std::vector<double> mlups_runs;  ///< every repeat, in order
};
/// repeats > 1 runs the benchmark that many times and keeps the fastest (mlups_runs records all).
RooflineReport run_roofline(const BenchmarkConfig& config, int repeats = 1);

}  // namespace runout::lbm
