#include "lbmcore/benchmark.hpp"

#include <unistd.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <vector>

#include "lbmcore/collision.hpp"
#include "lbmcore/errors.hpp"
#include "lbmcore/psm.hpp"
#include "lbmcore/simd.hpp"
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

/// Sets the OpenMP thread count for a scope (threads > 0) and restores the previous one.
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : previous_(max_threads()) {
    if (threads < 0) throw ParameterError("threads = " + std::to_string(threads) + " must be >= 0");
#ifdef _OPENMP
    if (threads > 0) omp_set_num_threads(threads);
#endif
  }
  ~ThreadScope() {
#ifdef _OPENMP
    omp_set_num_threads(previous_);
#endif
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
};

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::size_t llc_bytes() {
  const long llc = sysconf(_SC_LEVEL3_CACHE_SIZE);
  return llc > 0 ? static_cast<std::size_t>(llc) : 0;
}

double physical_memory() {
  return static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
}

// --- Flop counting -----------------------------------------------------------------------------------------
// A number that counts the arithmetic done on it: values derived from the cell's populations carry a pointer
// to the counter; plain doubles (per-step constants) convert with a null pointer and are not counted.
struct Counted {
  double v = 0.0;
  long* n = nullptr;
  Counted() = default;
  Counted(double x) : v(x) {}  // NOLINT: implicit, like a double
  Counted(double x, long* counter) : v(x), n(counter) {}
};
Counted counted_op(double v, const Counted& a, const Counted& b) {
  long* n = a.n ? a.n : b.n;
  if (n) ++*n;
  return {v, n};
}
Counted operator+(const Counted& a, const Counted& b) { return counted_op(a.v + b.v, a, b); }
Counted operator-(const Counted& a, const Counted& b) { return counted_op(a.v - b.v, a, b); }
Counted operator*(const Counted& a, const Counted& b) { return counted_op(a.v * b.v, a, b); }
Counted operator/(const Counted& a, const Counted& b) { return counted_op(a.v / b.v, a, b); }
Counted operator+(const Counted& a, double b) { return a + Counted(b); }
Counted operator-(const Counted& a, double b) { return a - Counted(b); }
[[maybe_unused]] Counted operator*(const Counted& a, double b) { return a * Counted(b); }
[[maybe_unused]] Counted operator/(const Counted& a, double b) { return a / Counted(b); }
Counted operator+(double a, const Counted& b) { return Counted(a) + b; }
Counted operator-(double a, const Counted& b) { return Counted(a) - b; }
Counted operator*(double a, const Counted& b) { return Counted(a) * b; }
Counted operator/(double a, const Counted& b) { return Counted(a) / b; }
Counted operator-(const Counted& a) { return {-a.v, a.n}; }  // a sign flip, not counted
Counted& operator+=(Counted& a, const Counted& b) { return a = a + b; }
Counted& operator-=(Counted& a, const Counted& b) { return a = a - b; }
[[maybe_unused]] Counted& operator*=(Counted& a, const Counted& b) { return a = a * b; }
[[maybe_unused]] Counted lbm_sqrt(const Counted& a) {
  if (a.n) ++*a.n;
  return {std::sqrt(a.v), a.n};
}

// A cell near rest with some non-equilibrium part, so that every branch-free path runs.
void counting_cell(long* counter, Counted* f) {
  for (int q = 0; q < d2q9::kQ; ++q) f[q] = Counted(d2q9::kW[q] * (1.0 + 0.01 * q), counter);
}

template <class Op>
long collision_flops(const Op& op, bool forced) {
  long n = 0;
  Counted f[d2q9::kQ];
  counting_cell(&n, f);
  const Counted fx(1e-5, &n), fy(-1e-5, &n);
  if (forced) {
    op.template collide<true>(f, fx, fy);
  } else {
    op.template collide<false>(f, fx, fy);
  }
  return n;
}

template <class Op>
long psm_flops(const Op& op, bool forced) {
  long n = 0;
  Counted f[d2q9::kQ];
  counting_cell(&n, f);
  const Counted fx(1e-5, &n), fy(-1e-5, &n), b(0.3, &n), usx(0.01, &n), usy(0.0, &n);
  Counted px, py;
  if (forced) {
    psm_collide<true>(op, f, fx, fy, b, usx, usy, px, py);
  } else {
    psm_collide<false>(op, f, fx, fy, b, usx, usy, px, py);
  }
  return n;
}

template <class F>
auto with_operator(Operator op, bool les, const F& fn) {
  const double tau = 0.6, cs = 0.1;
  switch (op) {
    case Operator::kBgk:
      return les ? fn(BgkCollision<true>{tau, cs}) : fn(BgkCollision<false>{tau, cs});
    case Operator::kTrt:
      return les ? fn(TrtCollision<true>{tau, 0.25, cs}) : fn(TrtCollision<false>{tau, 0.25, cs});
    case Operator::kMrt:
      break;
  }
  return les ? fn(MrtCollision<true>{tau, MrtRates{}, cs}) : fn(MrtCollision<false>{tau, MrtRates{}, cs});
}

// --- Bandwidth kernels
// ---------------------------------------------------------------------------------------
template <class F>
double best_seconds(int repetitions, const F& fn) {
  double best = 1e300;
  for (int rep = 0; rep < std::max(1, repetitions); ++rep) {
    const double t0 = now();
    fn();
    best = std::min(best, now() - t0);
  }
  return best;
}

}  // namespace

BenchmarkResult benchmark_lbm(const BenchmarkConfig& bc) {
  ThreadScope scope(bc.threads);
  SolverConfig cfg;
  cfg.nx = bc.nx;
  cfg.ny = bc.ny;
  cfg.collision.op = bc.op;
  cfg.collision.les = bc.les;
  cfg.collision.tau = bc.tau;
  cfg.precision = bc.precision;
  cfg.streaming = bc.streaming;
  cfg.check_interval = 0;
  if (bc.steps < 1) throw ParameterError("benchmark steps = " + std::to_string(bc.steps) + " must be >= 1");
  if (bc.psm_discs < 0)
    throw ParameterError("benchmark psm_discs = " + std::to_string(bc.psm_discs) + " must be >= 0");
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
  double mapping = 0.0, stepping = 0.0;
  const auto one_step = [&](long n) {
    const double t0 = now();
    if (!discs.empty()) {
      PsmField& f = s.psm();
      f.clear();
      for (std::size_t k = 0; k < discs.size(); ++k) {
        f.add_disc(static_cast<int>(k), discs[k][0] + 1e-3 * n, discs[k][1], bc.psm_radius, 0.01, 0.0, 1e-3);
      }
      f.finalize();
    }
    const double t1 = now();
    s.step();
    mapping += t1 - t0;
    stepping += now() - t1;
  };
  for (long n = 0; n < bc.warmup_steps; ++n) one_step(n);
  mapping = stepping = 0.0;
  const std::clock_t c0 = std::clock();
  for (long n = 0; n < bc.steps; ++n) one_step(n);
  r.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  r.mapping_seconds = mapping;
  r.psm_cells = discs.empty() ? 0 : static_cast<long>(s.psm().cells().size());
  r.seconds = stepping;
  r.updates = static_cast<long>(bc.nx) * bc.ny * bc.steps;
  r.mlups = r.updates / r.seconds / 1e6;
  r.threads = max_threads();
  r.in_place_streaming = s.in_place_streaming();
  r.nontemporal_stores = !r.in_place_streaming && s.nontemporal_stores();
  const double covered = static_cast<double>(r.psm_cells) / (static_cast<double>(bc.nx) * bc.ny);
  r.bytes_per_update =
      kernel_cost(bc.op, bc.les, false, bc.precision, r.nontemporal_stores || r.in_place_streaming, covered)
          .bytes_per_update;
  return r;
}

BandwidthResult measure_bandwidth(std::size_t array_bytes, int repetitions) {
  BandwidthResult r;
  r.llc_bytes = llc_bytes();
  if (array_bytes == 0) {
    const double phys = physical_memory();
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

MemoryBandwidth measure_memory_bandwidth(int threads, std::size_t array_bytes, int repetitions) {
  ThreadScope scope(threads);
  MemoryBandwidth r;
  r.llc_bytes = llc_bytes();
  if (array_bytes == 0) {
    array_bytes = std::max<std::size_t>(4 * r.llc_bytes, std::size_t{1} << 30);
    const double phys = physical_memory();
    if (phys > 0) array_bytes = std::min(array_bytes, static_cast<std::size_t>(phys / 8));
  }
  // 9 arrays per side, each a multiple of 8 doubles (64-byte lines) and 64-byte aligned.
  const std::size_t m = std::max<std::size_t>(8, array_bytes / sizeof(double) / 9 / 8 * 8);
  const std::size_t n = 9 * m;
  r.array_bytes = n * sizeof(double);
  std::vector<double, CacheAlignedAllocator<double>> a(n), b(n);
  double* pa = a.data();
  double* pb = b.data();
  const long ln = static_cast<long>(n), lm = static_cast<long>(m);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < lm; ++i) {
    for (int q = 0; q < 9; ++q) {
      pa[q * m + i] = 1.0 + 1e-9 * i;
      pb[q * m + i] = 0.0;
    }
  }
  const double bytes = static_cast<double>(n) * sizeof(double);
  // Plain copy: read a, write b, and the write-allocate read of b where the processor does it.
  double t = best_seconds(repetitions, [&] {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < ln; ++i) pb[i] = pa[i];
  });
  const double copy_seconds = t;
#if defined(__SSE2__)
  // The write-allocate probe: the same stores without loads (values not constant, so that the compiler
  // cannot turn the loop into memset, whose large-size path uses non-temporal stores).
  const double s = 1e-12;
  t = best_seconds(repetitions, [&] {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < ln; ++i) pb[i] = s * static_cast<double>(i);
  });
  r.fill_gbs = bytes / t / 1e9;
  t = best_seconds(repetitions, [&] {
#pragma omp parallel
    {
#pragma omp for schedule(static)
      // Whole 64-byte lines per store where the vector unit has them (narrower streams combine slowly on
      // some processors, which would make this reference, not the plain fill, the slow one).
      for (long i = 0; i < ln; i += 8) {
        const double x = s * static_cast<double>(i);
#if defined(__AVX512F__)
        _mm512_stream_pd(pb + i, _mm512_set_pd(x + 7 * s, x + 6 * s, x + 5 * s, x + 4 * s, x + 3 * s,
                                               x + 2 * s, x + s, x));
#else
        for (int l = 0; l < 8; l += 2) _mm_stream_pd(pb + i + l, _mm_set_pd(x + (l + 1) * s, x + l * s));
#endif
      }
      _mm_sfence();
    }
  });
  r.fill_nt_gbs = bytes / t / 1e9;
  r.write_allocate_observed = r.fill_gbs < 0.75 * r.fill_nt_gbs;
#endif
  r.copy_gbs = (r.write_allocate_observed ? 3.0 : 2.0) * bytes / copy_seconds / 1e9;
#if defined(__SSE2__)
  t = best_seconds(repetitions, [&] {
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (long i = 0; i < ln; i += 2) _mm_stream_pd(pb + i, _mm_load_pd(pa + i));
      _mm_sfence();
    }
  });
  r.copy_nt_gbs = 2.0 * bytes / t / 1e9;
  t = best_seconds(repetitions, [&] {
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (long i = 0; i < lm; i += 8) {
        for (int q = 0; q < 9; ++q) {
          const double* s = pa + q * m + i;
          double* d = pb + q * m + i;
          for (int l = 0; l < 8; l += 2) _mm_stream_pd(d + l, _mm_load_pd(s + l));
        }
      }
      _mm_sfence();
    }
  });
  r.copy9_nt_gbs = 2.0 * bytes / t / 1e9;
#endif
  t = best_seconds(repetitions, [&] {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < lm; ++i) {
      for (int q = 0; q < 9; ++q) pa[q * m + i] *= 1.0000001;
    }
  });
  r.update9_gbs = 2.0 * bytes / t / 1e9;
  const std::pair<double, const char*> all[] = {
      {r.copy_gbs,
       r.write_allocate_observed ? "copy (write-allocate counted)" : "copy (no write-allocate observed)"},
      {r.copy_nt_gbs, "copy, non-temporal stores"},
      {r.copy9_nt_gbs, "9-array copy, non-temporal stores"},
      {r.update9_gbs, "9-array in-place update"}};
  for (const auto& [gbs, name] : all) {
    if (gbs > r.best_gbs) {
      r.best_gbs = gbs;
      r.best_kernel = name;
    }
  }
  if (pb[n / 3] == 12345.0) r.best_kernel += " ";  // keep the stores observable
  r.threads = max_threads();
  return r;
}

FlopPeak measure_fma_peak(int threads, double seconds) {
  ThreadScope scope(threads);
  using simd::VecD;
  constexpr int kChains = 16;  // enough independent FMAs to cover 2 ports x 4 cycles of latency
  FlopPeak r;
  r.fma_chains = kChains;
  r.threads = max_threads();
  long iters = 1000;
  double elapsed = 0.0;
  double sink = 0.0;
  // Grow the loop until it runs for `seconds` (all threads at once), then take the best of three.
  for (;;) {
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
      const double t0 = now();
#pragma omp parallel reduction(+ : sink)
      {
        VecD acc[kChains];
        for (int c = 0; c < kChains; ++c) acc[c] = VecD{} + (1.0 + 1e-3 * c);
        const VecD mul = VecD{} + 0.999999, add = VecD{} + 1e-7;
        for (long k = 0; k < iters; ++k) {
#pragma GCC unroll 16
          for (int c = 0; c < kChains; ++c) acc[c] = acc[c] * mul + add;
        }
        double s = 0.0;
        for (int c = 0; c < kChains; ++c) {
          for (int l = 0; l < simd::kLanes; ++l) s += acc[c][l];
        }
        sink += s;
      }
      best = std::min(best, now() - t0);
    }
    elapsed = best;
    if (elapsed >= seconds || iters > (1L << 40)) break;
    iters *= std::max(2L, static_cast<long>(seconds / std::max(elapsed, 1e-6)));
  }
  r.gflops = 2.0 * simd::kLanes * kChains * static_cast<double>(iters) * r.threads / elapsed / 1e9;
  if (sink == 0.123) r.gflops += 0.0;  // the accumulators are observable
  return r;
}

KernelCost kernel_cost(Operator op, bool les, bool forced, Precision precision, bool no_write_allocate,
                       double covered_fraction) {
  KernelCost c;
  c.collision_flops =
      static_cast<double>(with_operator(op, les, [&](const auto& o) { return collision_flops(o, forced); }));
  c.psm_extra_flops =
      static_cast<double>(with_operator(op, les, [&](const auto& o) { return psm_flops(o, forced); })) -
      c.collision_flops;
  const bool single = precision == Precision::kFloat32;
  const double shift = single ? 2.0 * d2q9::kQ : 0.0;
  const double pop_bytes = single ? sizeof(float) : sizeof(double);
  // 9 populations read + 9 written; the write-allocate read of the destination without streaming stores.
  const double base_bytes = d2q9::kQ * pop_bytes * (no_write_allocate ? 2.0 : 3.0);
  // A covered cell's record (PsmField::Cell, 32 B, in grid order) is read; its force goes into per-thread
  // per-particle loads that stay in cache (not counted).
  c.psm_extra_bytes = static_cast<double>(sizeof(PsmField::Cell));
  c.flops_per_update = c.collision_flops + shift + covered_fraction * c.psm_extra_flops;
  c.bytes_per_update = base_bytes + covered_fraction * c.psm_extra_bytes;
  return c;
}

RooflineReport run_roofline(const BenchmarkConfig& config, int repeats) {
  RooflineReport rep;
  rep.config = config;
  const MemoryBandwidth before = measure_memory_bandwidth(config.threads);
  rep.peak = measure_fma_peak(config.threads);
  for (int k = 0; k < std::max(1, repeats); ++k) {
    const BenchmarkResult r = benchmark_lbm(config);
    rep.mlups_runs.push_back(r.mlups);
    if (k == 0 || r.mlups > rep.result.mlups) rep.result = r;
  }
  const MemoryBandwidth after = measure_memory_bandwidth(config.threads);
  rep.bandwidth_before_gbs = before.best_gbs;
  rep.bandwidth_after_gbs = after.best_gbs;
  rep.bandwidth = after.best_gbs > before.best_gbs ? after : before;
  const double covered =
      static_cast<double>(rep.result.psm_cells) / (static_cast<double>(config.nx) * config.ny);
  rep.cost = kernel_cost(config.op, config.les, false, config.precision,
                         rep.result.nontemporal_stores || rep.result.in_place_streaming, covered);
  rep.memory_bound_mlups = rep.bandwidth.best_gbs * 1e9 / rep.cost.bytes_per_update / 1e6;
  rep.compute_bound_mlups = rep.peak.gflops * 1e9 / rep.cost.flops_per_update / 1e6;
  rep.bound_mlups = std::min(rep.memory_bound_mlups, rep.compute_bound_mlups);
  rep.fraction_of_bound = rep.result.mlups / rep.bound_mlups;
  return rep;
}

}  // namespace runout::lbm
