#include "lbmcore/benchmark.hpp"

#include <unistd.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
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
  BenchmarkResult r;
  std::vector<std::array<double, 2>> discs;
  if (bc.psm_discs > 0) {
    const double h = 2.6 * bc.psm_radius;
    const int per_row = std::max(1, static_cast<int>((bc.nx - h) / h));
    for (int k = 0; k < bc.psm_discs; ++k) {
      discs.push_back({0.5 * h + (k % per_row) * h + 0.13, 0.5 * h + (k / per_row) * h + 0.07});
    }
    s.enable_psm(PsmWeighting::kNobleTorczynski);
  }
  double mapping = 0.0;
  const auto one_step = [&](long n) {
    if (!discs.empty()) {
      const double t0 = now();
      PsmField& f = s.psm();
      f.clear();
      for (std::size_t k = 0; k < discs.size(); ++k) {
        f.add_disc(static_cast<int>(k), discs[k][0] + 1e-3 * n, discs[k][1], bc.psm_radius, 0.01, 0.0, 1e-3);
      }
      mapping += now() - t0;
    }
    s.step();
  };
  for (long n = 0; n < bc.warmup_steps; ++n) one_step(n);
  mapping = 0.0;
  const double t0 = now();
  for (long n = 0; n < bc.steps; ++n) one_step(n);
  const double t1 = now();
  r.mapping_seconds = mapping;
  r.psm_cells = discs.empty() ? 0 : static_cast<long>(s.psm().cells().size());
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
#if defined(__SSE2__)
  double best_nt = 1e300;
  for (int rep = 0; rep < std::max(1, repetitions); ++rep) {
    const double t0 = now();
    double* pb = b.data();
    const double* pa = a.data();
    const long m = static_cast<long>(n / 2);
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (long i = 0; i < m; ++i) _mm_stream_pd(pb + 2 * i, _mm_loadu_pd(pa + 2 * i));
      _mm_sfence();
    }
    best_nt = std::min(best_nt, now() - t0);
    a[rep % n] += b[(rep * 7) % n];
  }
  r.gbs_nontemporal = 2.0 * 16.0 * static_cast<double>(n / 2) / best_nt / 1e9;
#endif
  r.threads = max_threads();
  return r;
}

}  // namespace runout::lbm
