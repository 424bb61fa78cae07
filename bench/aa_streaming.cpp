// Measurement, not a solver: is in-place streaming (the AA pattern, Bailey et al. 2009, "Accelerating lattice
// Boltzmann fluid flow simulations using graphics processors", ICPP) faster on this machine than lbmcore's
// two-grid pull kernel with non-temporal stores? Issue 4 asks for in-place streaming "unless you measure
// something better"; this program measures both in one process, on the same grid, with the same collision
// (lbmcore's BGK template on its 8-cell vectors), beside the memory bandwidth of the in-place 9-array update
// (the roofline's bandwidth). D2Q9, doubly periodic, double precision, no force.
//
// AA pattern, one array per direction, in place:
//   even step: f_q = A_q[x]; collide; A_opp(q)[x] = f*_q                   (aligned, local)
//   odd step:  f_q = A_opp(q)[x - c_q]; collide; A_q[x + c_q] = f*_q        (the slots cell x reads are the
//              slots it writes, so cells never race)
// After an even number of steps A_q[x] is the population arriving at x, as after collide-then-stream.
// The prototype is checked against a plain two-array collide-stream reference on a small grid.
//
// Usage: runout_bench_aa_streaming [--nx N] [--ny N] [--steps S] [--threads T] [--tau TAU] [--huge-pages 0|1]
#if defined(_OPENMP)
#include <omp.h>
#endif

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "lbmcore/benchmark.hpp"
#include "lbmcore/collision.hpp"
#include "lbmcore/d2q9.hpp"
#include "lbmcore/simd.hpp"
#include "lbmcore/solver.hpp"

namespace lbm = runout::lbm;
using lbm::d2q9::kCx;
using lbm::d2q9::kCy;
using lbm::d2q9::kOpp;
using lbm::d2q9::kQ;
using VecD = lbm::simd::VecD;
constexpr int kL = lbm::simd::kLanes;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

[[gnu::always_inline]] inline VecD load(const double* p) {
  VecD v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(double* p, VecD v) { std::memcpy(p, &v, sizeof v); }

// 9 arrays of n cells, `stride` apart: n rounded up to a cache line, then skewed to 7 lines modulo 4 KiB as
// lbmcore's Solver does, so that the 9 streams do not share cache sets (with 2 MB pages an unskewed stride
// of 32 MB puts all nine in the same set of every cache level).
// Allocated with or without transparent huge pages (MADV_HUGEPAGE), to measure both: lbmcore's arrays ask
// for them (solver.hpp), and they help its two-grid kernel but slow this in-place one (docs/PERFORMANCE.md).
struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
struct Grid {
  int nx, ny;
  std::size_t n, stride;
  std::unique_ptr<double[], FreeDeleter> a;
  double* q(int d) { return a.get() + static_cast<std::size_t>(d) * stride; }
};

Grid make_grid(int nx, int ny, bool huge_pages) {
  if (nx % kL != 0) throw std::invalid_argument("nx must be a multiple of " + std::to_string(kL));
  const std::size_t n = static_cast<std::size_t>(nx) * ny, line = 8, page = 512, skew = 7 * line;
  std::size_t stride = (n + line - 1) / line * line;
  stride += (skew + page - stride % page) % page;
  const std::size_t align = std::size_t{2} << 20,
                    bytes = (kQ * stride * sizeof(double) + align - 1) / align * align;
  Grid g{nx, ny, n, stride,
         std::unique_ptr<double[], FreeDeleter>(static_cast<double*>(std::aligned_alloc(align, bytes)))};
  if (!g.a) throw std::bad_alloc();
  (void)madvise(g.a.get(), bytes, huge_pages ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
  const double k = 2.0 * M_PI / ny;
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double f0 = 1.0, ux = 0.05 * std::sin(k * (j + 0.5)), uy = 0.01 * std::cos(2.0 * M_PI * i / nx);
      for (int d = 0; d < kQ; ++d)
        g.q(d)[static_cast<std::size_t>(j) * nx + i] = lbm::d2q9::equilibrium(d, f0, ux, uy);
    }
  }
  return g;
}

// Even step: local, aligned, in place.
void aa_even(Grid& g, const lbm::BgkCollision<false>& op) {
  const long nv = static_cast<long>(g.n / kL);
  double* base = g.a.get();
  const std::size_t n = g.stride;
#pragma omp parallel for schedule(static)
  for (long v = 0; v < nv; ++v) {
    const std::size_t x = static_cast<std::size_t>(v) * kL;
    VecD f[kQ];
#pragma GCC unroll 9
    for (int d = 0; d < kQ; ++d) f[d] = load(base + d * n + x);
    op.collide<false>(f, VecD{}, VecD{});
#pragma GCC unroll 9
    for (int d = 0; d < kQ; ++d) store(base + kOpp[d] * n + x, f[d]);
  }
}

// Odd step: gather from the neighbours' opposite slots, scatter to the neighbours' own slots.
void aa_odd(Grid& g, const lbm::BgkCollision<false>& op) {
  const int nx = g.nx, ny = g.ny;
  const std::size_t n = g.stride;
  double* base = g.a.get();
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny; ++j) {
    std::size_t rd[kQ], wr[kQ];  // row starts read / written per direction
    for (int d = 0; d < kQ; ++d) {
      rd[d] = static_cast<std::size_t>((j - kCy[d] + ny) % ny) * nx;
      wr[d] = static_cast<std::size_t>((j + kCy[d] + ny) % ny) * nx;
    }
    const auto scalar = [&](int i) {
      double f[kQ];
      for (int d = 0; d < kQ; ++d) f[d] = base[kOpp[d] * n + rd[d] + (i - kCx[d] + nx) % nx];
      op.collide<false>(f, 0.0, 0.0);
      for (int d = 0; d < kQ; ++d) base[d * n + wr[d] + (i + kCx[d] + nx) % nx] = f[d];
    };
    scalar(0);
    int i = 1;
    for (; i + kL <= nx - 1; i += kL) {
      VecD f[kQ];
#pragma GCC unroll 9
      for (int d = 0; d < kQ; ++d) f[d] = load(base + kOpp[d] * n + rd[d] + i - kCx[d]);
      op.collide<false>(f, VecD{}, VecD{});
#pragma GCC unroll 9
      for (int d = 0; d < kQ; ++d) store(base + d * n + wr[d] + i + kCx[d], f[d]);
    }
    for (; i < nx; ++i) scalar(i);
  }
}

// Plain collide-then-stream with two arrays (the reference for the prototype's correctness).
void reference_step(Grid& src, Grid& dst, const lbm::BgkCollision<false>& op) {
  const int nx = src.nx, ny = src.ny;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double f[kQ];
      for (int d = 0; d < kQ; ++d) f[d] = src.q(d)[static_cast<std::size_t>(j) * nx + i];
      op.collide<false>(f, 0.0, 0.0);
      for (int d = 0; d < kQ; ++d) {
        const int ii = (i + kCx[d] + nx) % nx, jj = (j + kCy[d] + ny) % ny;
        dst.q(d)[static_cast<std::size_t>(jj) * nx + ii] = f[d];
      }
    }
  }
}

double check_against_reference(double tau) {
  const lbm::BgkCollision<false> op{tau, 0.0};
  Grid aa = make_grid(64, 48, false), r0 = make_grid(64, 48, false), r1 = make_grid(64, 48, false);
  for (int s = 0; s < 20; ++s) {
    if (s % 2 == 0)
      aa_even(aa, op);
    else
      aa_odd(aa, op);
    reference_step(r0, r1, op);
    std::swap(r0.a, r1.a);  // same sizes and strides
  }
  double worst = 0.0;
  for (int d = 0; d < kQ; ++d) {
    for (std::size_t k = 0; k < aa.n; ++k) worst = std::max(worst, std::fabs(aa.q(d)[k] - r0.q(d)[k]));
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  int nx = 2048, ny = 2048, steps = 40, threads = 1, huge_pages = 0;
  double tau = 0.504;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string key = argv[k];
    const double v = std::atof(argv[k + 1]);
    if (key == "--nx")
      nx = static_cast<int>(v);
    else if (key == "--ny")
      ny = static_cast<int>(v);
    else if (key == "--steps")
      steps = static_cast<int>(v);
    else if (key == "--threads")
      threads = static_cast<int>(v);
    else if (key == "--tau")
      tau = v;
    else if (key == "--huge-pages")
      huge_pages = static_cast<int>(v);
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
#if defined(_OPENMP)
  omp_set_num_threads(threads);
#endif
  const double err = check_against_reference(tau);
  const lbm::MemoryBandwidth bw0 = lbm::measure_memory_bandwidth(threads);

  // lbmcore's two-grid kernel, same grid, BGK, doubly periodic (lbmcore's own benchmark).
  lbm::BenchmarkConfig bc;
  bc.nx = nx;
  bc.ny = ny;
  bc.op = lbm::Operator::kBgk;
  bc.tau = tau;
  bc.threads = threads;
  bc.steps = steps;
  double two_grid = 0.0;
  for (int r = 0; r < 3; ++r) two_grid = std::max(two_grid, lbm::benchmark_lbm(bc).mlups);

  Grid g = make_grid(nx, ny, huge_pages != 0);
  const lbm::BgkCollision<false> op{tau, 0.0};
  aa_even(g, op);  // warm-up pair
  aa_odd(g, op);
  double aa = 0.0;
  for (int r = 0; r < 3; ++r) {
    const double t0 = now();
    for (int s = 0; s < steps; ++s) {
      if (s % 2 == 0)
        aa_even(g, op);
      else
        aa_odd(g, op);
    }
    aa = std::max(aa, static_cast<double>(g.n) * steps / (now() - t0) / 1e6);
  }
  // The two halves apart: the even step is the in-place update pattern plus the collision, the odd one adds
  // the neighbour gathers and scatters.
  double even = 0.0, odd = 0.0;
  for (int r = 0; r < 3; ++r) {
    double t0 = now();
    for (int s = 0; s < steps / 2; ++s) aa_even(g, op), aa_even(g, op);
    even = std::max(even, static_cast<double>(g.n) * (steps / 2 * 2) / (now() - t0) / 1e6);
    t0 = now();
    for (int s = 0; s < steps / 2; ++s) aa_odd(g, op), aa_odd(g, op);
    odd = std::max(odd, static_cast<double>(g.n) * (steps / 2 * 2) / (now() - t0) / 1e6);
  }
  const lbm::MemoryBandwidth bw1 = lbm::measure_memory_bandwidth(threads);
  const double bw = std::max(bw0.update9_gbs, bw1.update9_gbs);
  const double bound = bw * 1e9 / 144.0 / 1e6;  // 72 B read + 72 B written per update, both schemes
  std::printf(
      "{\"nx\":%d,\"ny\":%d,\"aa_huge_pages\":%d,\"threads\":%d,\"steps\":%d,\"tau\":%g,\"aa_vs_reference_"
      "max_abs_diff\":%.3e,"
      "\"update9_gbs_before\":%.2f,\"update9_gbs_after\":%.2f,\"copy9_nt_gbs_before\":%.2f,"
      "\"bound_mlups\":%.1f,\"two_grid_nt_mlups\":%.1f,\"aa_mlups\":%.1f,"
      "\"two_grid_fraction\":%.3f,\"aa_fraction\":%.3f,\"aa_even_only_mlups\":%.1f,\"aa_odd_only_mlups\":%."
      "1f}\n",
      nx, ny, huge_pages, threads, steps, tau, err, bw0.update9_gbs, bw1.update9_gbs, bw0.copy9_nt_gbs, bound,
      two_grid, aa, two_grid / bound, aa / bound, even, odd);
  return err < 1e-12 ? 0 : 1;
}
