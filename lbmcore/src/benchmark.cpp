#include "lbmcore/benchmark.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "lbmcore/solver.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace runout::lbm {
namespace {

int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

BenchmarkResult benchmark_lbm(const BenchmarkConfig& bc) {
  SolverConfig cfg;
  cfg.nx = bc.nx;
  cfg.ny = bc.ny;
  cfg.collision.op = bc.op;
  cfg.collision.les = bc.les;
  cfg.collision.tau = bc.tau;
  cfg.check_interval = 0;
  Solver s(cfg);
  const double k = 2.0 * M_PI / bc.ny;
  s.init_equilibrium([&](int, int j) { return CellMoments{1.0, 0.05 * std::sin(k * (j + 0.5)), 0.0}; });
  s.run(bc.warmup_steps);
  const double t0 = now();
  s.run(bc.steps);
  const double t1 = now();
  BenchmarkResult r;
  r.seconds = t1 - t0;
  r.updates = static_cast<long>(bc.nx) * bc.ny * bc.steps;
  r.mlups = r.updates / r.seconds / 1e6;
  r.threads = max_threads();
  r.nontemporal_stores = s.nontemporal_stores();
  return r;
}

BandwidthResult measure_bandwidth(std::size_t array_bytes, int repetitions) {
  BandwidthResult r;
  const long llc = sysconf(_SC_LEVEL3_CACHE_SIZE);
  r.llc_bytes = llc > 0 ? static_cast<std::size_t>(llc) : 0;
  if (array_bytes == 0) {
    const double phys =
        static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
    array_bytes = std::max<std::size_t>(4 * r.llc_bytes, std::size_t{256} << 20);
    if (phys > 0) array_bytes = std::min(array_bytes, static_cast<std::size_t>(phys / 8));
  }
  const std::size_t n = array_bytes / sizeof(double);
  r.array_bytes = n * sizeof(double);
  std::vector<double> a(n), b(n);
  // First touch in parallel so pages land where the threads run.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(n); ++i) {
    a[i] = 1.0 + 1e-9 * i;
    b[i] = 0.0;
  }
  double best = 1e300;
  for (int rep = 0; rep < std::max(1, repetitions); ++rep) {
    const double t0 = now();
    double* __restrict pb = b.data();
    const double* __restrict pa = a.data();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(n); ++i) pb[i] = pa[i];
    best = std::min(best, now() - t0);
    a[rep % n] += b[(rep * 7) % n];  // keep the copies observable
  }
  r.gbs = 2.0 * r.array_bytes / best / 1e9;
  r.threads = max_threads();
  return r;
}

}  // namespace runout::lbm
