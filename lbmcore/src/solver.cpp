#include "lbmcore/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <type_traits>

#include "lbmcore/errors.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__SSE2__)
#include <immintrin.h>
#define LBMCORE_HAVE_SSE2 1
#else
#define LBMCORE_HAVE_SSE2 0
#endif

namespace runout::lbm {

using namespace d2q9;

std::string to_string(Operator op) {
  switch (op) {
    case Operator::kBgk:
      return "bgk";
    case Operator::kTrt:
      return "trt";
    case Operator::kMrt:
      return "mrt";
  }
  return "unknown";
}

std::string to_string(Precision p) { return p == Precision::kFloat32 ? "f32" : "f64"; }

Precision precision_from_string(const std::string& name) {
  if (name == "f64") return Precision::kFloat64;
  if (name == "f32") return Precision::kFloat32;
  throw ParameterError("unknown precision '" + name + "' (expected f64 or f32)");
}

std::string to_string(Streaming s) { return s == Streaming::kTwoGrid ? "two-grid" : "in-place"; }

Streaming streaming_from_string(const std::string& name) {
  if (name == "in-place") return Streaming::kInPlace;
  if (name == "two-grid") return Streaming::kTwoGrid;
  throw ParameterError("unknown streaming '" + name + "' (expected in-place or two-grid)");
}

Operator operator_from_string(const std::string& name) {
  if (name == "bgk") return Operator::kBgk;
  if (name == "trt") return Operator::kTrt;
  if (name == "mrt") return Operator::kMrt;
  throw ParameterError("unknown collision operator '" + name + "' (expected bgk, trt or mrt)");
}

namespace {

const char* side_name(Side s) {
  constexpr const char* kNames[] = {"left", "right", "bottom", "top"};
  return kNames[static_cast<int>(s)];
}

bool is_zou_he(BoundaryType t) { return t == BoundaryType::kVelocity || t == BoundaryType::kPressure; }

// Direction -> the array holding its post-collision population: the two grids, in-place layout 0.
constexpr int kSameSlot[kQ] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
constexpr const int* kSwappedSlot = kOpp.data();

}  // namespace

Solver::Solver(SolverConfig config) : cfg_(std::move(config)) {
  std::ostringstream err;
  if (cfg_.nx < 2 || cfg_.ny < 2) {
    err << "grid " << cfg_.nx << " x " << cfg_.ny << " is too small (need nx, ny >= 2)";
    throw ParameterError(err.str());
  }
  const double tm = cfg_.collision.tau - 0.5;
  if (!(tm >= cfg_.min_tau_minus_half)) {
    err << "tau = " << cfg_.collision.tau << ": tau - 1/2 = " << tm << " is below the limit "
        << cfg_.min_tau_minus_half << " (min_tau_minus_half)";
    throw ParameterError(err.str());
  }
  if (cfg_.collision.op == Operator::kTrt && !(cfg_.collision.trt_magic > 0.0)) {
    err << "TRT magic parameter " << cfg_.collision.trt_magic << " must be > 0";
    throw ParameterError(err.str());
  }
  for (int a = 0; a < 4; a += 2) {
    const bool p0 = cfg_.boundary[a].type == BoundaryType::kPeriodic;
    const bool p1 = cfg_.boundary[a + 1].type == BoundaryType::kPeriodic;
    if (p0 != p1) {
      err << "boundary " << side_name(static_cast<Side>(a)) << "/" << side_name(static_cast<Side>(a + 1))
          << ": periodic must be set on both opposite sides";
      throw ParameterError(err.str());
    }
  }
  for (int s = 0; s < 4; ++s) {
    const SideBoundary& b = cfg_.boundary[s];
    const std::size_t len = s < 2 ? cfg_.ny : cfg_.nx;
    if ((!b.profile_ux.empty() && b.profile_ux.size() != len) ||
        (!b.profile_uy.empty() && b.profile_uy.size() != len)) {
      err << "boundary " << side_name(static_cast<Side>(s)) << ": velocity profile has "
          << std::max(b.profile_ux.size(), b.profile_uy.size()) << " values, expected " << len;
      throw ParameterError(err.str());
    }
    if (b.type == BoundaryType::kPressure && !(b.rho > 0.0)) {
      err << "boundary " << side_name(static_cast<Side>(s)) << ": pressure boundary density " << b.rho
          << " must be > 0";
      throw ParameterError(err.str());
    }
  }
  if (cfg_.collision.les && !(cfg_.collision.smagorinsky >= 0.0)) {
    err << "Smagorinsky constant " << cfg_.collision.smagorinsky << " must be >= 0";
    throw ParameterError(err.str());
  }
  n_ = static_cast<std::size_t>(cfg_.nx) * cfg_.ny;
  single_ = cfg_.precision == Precision::kFloat32;
  in_place_ = cfg_.streaming == Streaming::kInPlace;
  // Every population array starts on a 64-byte cache line (8 doubles or 16 floats), and consecutive arrays
  // are 7 lines apart modulo 4 KiB: with a stride that is a multiple of 4 KiB (any grid of 512 x 2^k cells)
  // the 9 arrays of both grids would all fall into the same L1 set (12 ways for 18+ streams, 4K aliasing of
  // loads against the stores) and the same L2 set. Measured on the development VM, 1 thread, BGK, old and new
  // side by side under the same load: 192^2 (in cache) 56-59 -> 75-79 MLUPS; at 2048^2 within the noise.
  const std::size_t elem = single_ ? sizeof(float) : sizeof(double);
  const std::size_t line = 64 / elem, page = 4096 / elem, skew = 7 * line;
  stride_ = (n_ + line - 1) / line * line;
  stride_ += (skew + page - stride_ % page) % page;
  for (int grid = 0; grid < (in_place_ ? 1 : 2); ++grid) {
    if (single_) {
      g_[grid].assign(kQ * stride_, 0.0f);
    } else {
      f_[grid].assign(kQ * stride_, 0.0);
    }
  }
  // Streaming stores pay off only when a grid does not fit in cache: measured on the development VM (1
  // thread) BGK 104 -> 90 MLUPS at 512^2 (19 MB per grid) but 58 -> 74 at 1024^2 (75 MB) and 68 -> 95 at
  // 2048^2.
  nontemporal_ = kQ * stride_ * (single_ ? sizeof(float) : sizeof(double)) > (std::size_t{32} << 20);
  solid_.assign(n_, -1);
  if (cfg_.per_cell_force) {
    cell_fx_.assign(n_, 0.0);
    cell_fy_.assign(n_, 0.0);
  }
  init_equilibrium(1.0, 0.0, 0.0);
}

void Solver::set_solid(int i, int j, int obstacle_id) {
  if (i < 0 || i >= cfg_.nx || j < 0 || j >= cfg_.ny) {
    throw ParameterError("set_solid: cell (" + std::to_string(i) + ", " + std::to_string(j) +
                         ") is outside the " + std::to_string(cfg_.nx) + " x " + std::to_string(cfg_.ny) +
                         " grid");
  }
  if (in_place_ && phase_ == 1) to_local_layout();  // layout 1 depends on the geometry
  const std::size_t idx = index(i, j);
  const bool was_solid = solid_[idx] >= 0;
  solid_[idx] = obstacle_id < 0 ? -1 : obstacle_id;
  if (was_solid && obstacle_id < 0) {
    for (int q = 0; q < kQ; ++q) set_value(q, idx, kW[q]);
  }
  num_obstacles_ = std::max(num_obstacles_, obstacle_id + 1);
  dirty_ = true;
}

void Solver::add_solid_disc(double cx, double cy, double r, int obstacle_id, bool interpolated) {
  const int j0 = std::max(0, static_cast<int>(std::floor(cy - r)) - 2);
  const int j1 = std::min(cfg_.ny - 1, static_cast<int>(std::floor(cy + r)) + 2);
  const int i0 = std::max(0, static_cast<int>(std::floor(cx - r)) - 2);
  const int i1 = std::min(cfg_.nx - 1, static_cast<int>(std::floor(cx + r)) + 2);
  const auto inside = [&](double x, double y) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r; };
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if (inside(i + 0.5, j + 0.5)) set_solid(i, j, obstacle_id);
    }
  }
  if (!interpolated) return;
  if (in_place_) use_two_grid();
  // Cut links: fluid node x outside, x + c_p inside; wall at x + q c_p, q the smallest root in (0, 1] of
  // |x + q c_p - C|^2 = r^2.
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      if (inside(x, y) || solid_[index(i, j)] >= 0) continue;
      for (int p = 1; p < kQ; ++p) {
        const int ni = i + kCx[p], nj = j + kCy[p];
        if (ni < 0 || ni >= cfg_.nx || nj < 0 || nj >= cfg_.ny || !inside(ni + 0.5, nj + 0.5)) continue;
        const double dx = x - cx, dy = y - cy;
        const double a = kCx[p] * kCx[p] + kCy[p] * kCy[p];
        const double b = 2.0 * (dx * kCx[p] + dy * kCy[p]);
        const double c = dx * dx + dy * dy - r * r;
        const double disc = std::max(0.0, b * b - 4.0 * a * c);
        const double q = std::clamp((-b - std::sqrt(disc)) / (2.0 * a), 1e-6, 1.0);
        link_q_[index(i, j) * kQ + p] = q;
      }
    }
  }
}

std::array<double, 2> Solver::obstacle_force(int obstacle_id) const {
  if (obstacle_id < 0 || 2 * static_cast<std::size_t>(obstacle_id) + 1 >= obstacle_force_.size())
    return {0.0, 0.0};
  return {obstacle_force_[2 * obstacle_id], obstacle_force_[2 * obstacle_id + 1]};
}

void Solver::init_equilibrium(double rho, double ux, double uy) {
  init_equilibrium([&](int, int) { return CellMoments{rho, ux, uy}; });
}

void Solver::init_equilibrium(const std::function<CellMoments(int, int)>& field) {
  for (int j = 0; j < cfg_.ny; ++j) {
    for (int i = 0; i < cfg_.nx; ++i) {
      const CellMoments m = field(i, j);
      const std::size_t idx = index(i, j);
      for (int q = 0; q < kQ; ++q) set_value(q, idx, equilibrium(q, m.rho, m.ux, m.uy));
    }
  }
}

PsmField& Solver::enable_psm(PsmWeighting weighting) {
  if (ibb_) throw ParameterError("PSM and moving interpolated bounce-back discs cannot be combined");
  if (!psm_) {
    psm_ = std::make_unique<PsmField>(cfg_.nx, cfg_.ny, cfg_.boundary[0].type == BoundaryType::kPeriodic,
                                      cfg_.boundary[2].type == BoundaryType::kPeriodic, weighting);
  }
  psm_->set_weighting(weighting);
  return *psm_;
}

PsmField& Solver::psm() {
  if (!psm_) throw ParameterError("PSM is not enabled (call Solver::enable_psm first)");
  return *psm_;
}

const PsmField& Solver::psm() const {
  if (!psm_) throw ParameterError("PSM is not enabled (call Solver::enable_psm first)");
  return *psm_;
}

IbbField& Solver::enable_ibb() {
  if (psm_) throw ParameterError("PSM and moving interpolated bounce-back discs cannot be combined");
  if (!ibb_) {
    use_two_grid();  // the recomputed boundary nodes read the source grid after the fused pass
    ibb_ = std::make_unique<IbbField>(cfg_.nx, cfg_.ny, cfg_.boundary[0].type == BoundaryType::kPeriodic,
                                      cfg_.boundary[2].type == BoundaryType::kPeriodic);
  }
  return *ibb_;
}

void Solver::map_ibb() { ibb().finalize(solid_); }

void Solver::prepare_ibb_step() {
  ibb();  // throws unless enabled
  if (ibb_prepared_) return;
  if (single_) {
    ibb_prepare(g_[cur_].data());
  } else {
    ibb_prepare(f_[cur_].data());
  }
  ibb_prepared_ = true;
}

IbbField& Solver::ibb() {
  if (!ibb_) throw ParameterError("moving interpolated bounce-back is not enabled (call Solver::enable_ibb)");
  return *ibb_;
}

const IbbField& Solver::ibb() const {
  if (!ibb_) throw ParameterError("moving interpolated bounce-back is not enabled (call Solver::enable_ibb)");
  return *ibb_;
}

// Bulk cells: fluid, not on a Zou-He node row, all 8 neighbours inside the grid and fluid. They take the
// branch-free fast path; solid cells are skipped entirely (they cost nothing per step).
void Solver::classify() {
  const int nx = cfg_.nx, ny = cfg_.ny;
  runs_.clear();
  generic_.clear();
  bulk_.assign(n_, 0);
  const bool zh[4] = {is_zou_he(cfg_.boundary[0].type), is_zou_he(cfg_.boundary[1].type),
                      is_zou_he(cfg_.boundary[2].type), is_zou_he(cfg_.boundary[3].type)};
  for (int j = 0; j < ny; ++j) {
    int run_start = -1;
    for (int i = 0; i <= nx; ++i) {
      bool bulk = false;
      if (i < nx) {
        const std::size_t idx = index(i, j);
        if (solid_[idx] < 0 && !is_ghost_column(i)) {
          bulk = i > 0 && i < nx - 1 && j > 0 && j < ny - 1;
          for (int q = 1; q < kQ && bulk; ++q) bulk = solid_[index(i - kCx[q], j - kCy[q])] < 0;
          if (bulk &&
              ((zh[0] && i == 0) || (zh[1] && i == nx - 1) || (zh[2] && j == 0) || (zh[3] && j == ny - 1)))
            bulk = false;
          if (!bulk) generic_.push_back(static_cast<int>(idx));
          bulk_[idx] = bulk ? 1 : 0;
        }
      }
      if (bulk && run_start < 0) run_start = i;
      if (!bulk && run_start >= 0) {
        runs_.push_back({j, run_start, i - 1});
        run_start = -1;
      }
    }
  }
  obstacle_force_.assign(2 * static_cast<std::size_t>(num_obstacles_), 0.0);
  obstacle_force_next_.assign(obstacle_force_.size(), 0.0);
  dirty_ = false;
}

Solver::CellCounts Solver::cell_counts() {
  if (dirty_) classify();
  CellCounts c;
  for (const Run& r : runs_) c.bulk += r.i1 - r.i0 + 1;
  c.generic = static_cast<long>(generic_.size());
  c.solid = static_cast<long>(n_) - c.bulk - c.generic;
  return c;
}

namespace {

// Unaligned loads and stores of 8 cells (double, or float converted to double).
[[gnu::always_inline]] inline simd::VecD vload(const double* p) {
  simd::VecD v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline simd::VecD vload(const float* p) {
#if defined(__AVX512F__)
  // One 256-bit load and one vcvtps2pd ymm -> zmm: GCC 12 splits __builtin_convertvector into two 128-bit
  // conversions and an insert (4 instructions per population). Float to double is exact either way.
  return reinterpret_cast<simd::VecD>(_mm512_maskz_cvtps_pd(0xFF, _mm256_loadu_ps(p)));
#else
  simd::VecF v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, simd::VecD);
#endif
}
[[gnu::always_inline]] inline void vstore(double* p, simd::VecD v) { std::memcpy(p, &v, sizeof v); }
// Rounded to float in the current rounding mode (vcvtpd2ps), as static_cast<float> in store_pop.
[[gnu::always_inline]] inline simd::VecF to_float(simd::VecD v) {
  return __builtin_convertvector(v, simd::VecF);
}
[[gnu::always_inline]] inline void vstore(float* p, simd::VecD v) {
  const simd::VecF w = to_float(v);
  std::memcpy(p, &w, sizeof w);
}
[[gnu::always_inline]] inline simd::VecD vbroadcast(double x) { return simd::VecD{} + x; }

// A pair of vectors of 8 cells as one simd::VecD2 and back (memcpy: register moves; GCC 12 makes lane by lane
// stack copies of __builtin_shufflevector between the two widths).
[[gnu::always_inline]] inline simd::VecD2 join(simd::VecD lo, simd::VecD hi) {
  simd::VecD2 v;
  std::memcpy(&v, &lo, sizeof lo);
  std::memcpy(reinterpret_cast<char*>(&v) + sizeof lo, &hi, sizeof hi);
  return v;
}
[[gnu::always_inline]] inline simd::VecD low_half(simd::VecD2 v) {
  simd::VecD h;
  std::memcpy(&h, &v, sizeof h);
  return h;
}
[[gnu::always_inline]] inline simd::VecD high_half(simd::VecD2 v) {
  simd::VecD h;
  std::memcpy(&h, reinterpret_cast<const char*>(&v) + sizeof h, sizeof h);
  return h;
}

// Storage access: populations are kept as double, or as float shifted by the weights (f - w_q); all
// arithmetic is in double either way.
[[gnu::always_inline]] inline double load_pop(const double* p, int, std::size_t i) { return p[i]; }
[[gnu::always_inline]] inline double load_pop(const float* p, int q, std::size_t i) {
  return static_cast<double>(p[i]) + kW[q];
}
[[gnu::always_inline]] inline void store_pop(double* p, int, std::size_t i, double v) { p[i] = v; }
[[gnu::always_inline]] inline void store_pop(float* p, int q, std::size_t i, double v) {
  p[i] = static_cast<float>(v - kW[q]);
}

// v + x in every lane, rounded once as the plain sum is. With AVX-512 an FMA v * 1 + x: the product is exact,
// so the result is bit-identical, and it runs on the multiply pipes instead of the add pipes, which the
// moment sums of the collision keep busy (AMD Zen 4: two of each; issue 18).
[[gnu::always_inline]] inline simd::VecD add_weight(simd::VecD v, double x) {
#if defined(__AVX512F__)
  __m512d r;
  std::memcpy(&r, &v, sizeof r);
  r = _mm512_fmadd_pd(r, _mm512_set1_pd(1.0), _mm512_set1_pd(x));
  std::memcpy(&v, &r, sizeof v);
  return v;
#else
  return v + x;
#endif
}

template <class T>
[[gnu::always_inline]] inline simd::VecD load_vec(const T* p, int q) {
  if constexpr (std::is_same_v<T, float>) {
    return add_weight(vload(p), kW[q]);
  } else {
    return vload(p);
  }
}

// Non-temporal store of one vector of 8 cells (a whole 64-byte line in double, half a line in float; the
// write-combining buffer merges the two halves). p is aligned to the vector size.
[[gnu::always_inline]] inline void stream_vec(double* p, simd::VecD v) {
#if defined(__AVX512F__)
  __m512d x;
  std::memcpy(&x, &v, sizeof x);
  _mm512_stream_pd(p, x);
#elif defined(__AVX__)
  __m256d x[2];
  std::memcpy(x, &v, sizeof x);
  _mm256_stream_pd(p, x[0]);
  _mm256_stream_pd(p + 4, x[1]);
#elif LBMCORE_HAVE_SSE2
  __m128d x[4];
  std::memcpy(x, &v, sizeof x);
  for (int k = 0; k < 4; ++k) _mm_stream_pd(p + 2 * k, x[k]);
#else
  vstore(p, v);
#endif
}
[[gnu::always_inline]] inline void stream_vec(float* p, simd::VecD v) {
  const simd::VecF w = __builtin_convertvector(v, simd::VecF);
#if defined(__AVX__)
  __m256 x;
  std::memcpy(&x, &w, sizeof x);
  _mm256_stream_ps(p, x);
#elif LBMCORE_HAVE_SSE2
  __m128 x[2];
  std::memcpy(x, &w, sizeof x);
  _mm_stream_ps(p, x[0]);
  _mm_stream_ps(p + 4, x[1]);
#else
  std::memcpy(p, &w, sizeof w);
#endif
}

// Non-temporal store of one 64-byte line of 16 floats, the 8 cells of lo then the 8 of hi, from registers:
// one 512-bit streaming store, or two back to back. Staging the halves through a stack buffer (two 256-bit
// stores, then one 512-bit load) defeats store-to-load forwarding, a stall per population that made the
// float kernel slower than the double one (issue 18). p is aligned to 64 bytes.
[[gnu::always_inline]] inline void stream_line(float* p, simd::VecF lo, simd::VecF hi) {
#if defined(__AVX512F__)
  typedef float Line __attribute__((vector_size(64)));
  const Line line = __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  _mm512_stream_ps(p, reinterpret_cast<__m512>(line));
#elif defined(__AVX__)
  __m256 x[2];
  std::memcpy(&x[0], &lo, sizeof x[0]);
  std::memcpy(&x[1], &hi, sizeof x[1]);
  _mm256_stream_ps(p, x[0]);
  _mm256_stream_ps(p + 8, x[1]);
#elif LBMCORE_HAVE_SSE2
  __m128 x[4];
  std::memcpy(&x[0], &lo, sizeof lo);
  std::memcpy(&x[2], &hi, sizeof hi);
  for (int k = 0; k < 4; ++k) _mm_stream_ps(p + 4 * k, x[k]);
#else
  std::memcpy(p, &lo, sizeof lo);
  std::memcpy(p + 8, &hi, sizeof hi);
#endif
}

template <class T>
[[gnu::always_inline]] inline void store_vec(T* p, int q, simd::VecD v, bool nt) {
  if constexpr (std::is_same_v<T, float>) v = add_weight(v, -kW[q]);
  if (nt) {
    stream_vec(p, v);
  } else {
    vstore(p, v);
  }
}

// B and the solid velocity of a covered cell (its owners' rigid-body velocities, weighted by fraction).
inline void psm_cell_parameters(const PsmField& field, const PsmField::Cell& c, PsmWeighting w, double tau,
                                double& b, double& usx, double& usy) {
  b = psm_weight(w, c.eps, tau);
  field.solid_velocity(c, usx, usy);
}

// The calling thread's index in its OpenMP team (0 without OpenMP).
inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// The most threads a parallel region can have (1 without OpenMP).
inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace

// Bulk cells: load the 9 incoming populations f_q(x) = src[read_offset[q] + x], add the force, collide,
// store f*_q(x) to dst[write_offset[q] + x]. The offsets make one kernel of the three access patterns:
//   two grids:          read  q * stride - (c_q . (1, nx)) (pull from x - c_q), write q * stride;
//   in place, stream:   read  opp(q) * stride - (c_q . (1, nx)), write q * stride + (c_q . (1, nx)) (push to
//                       x + c_q): a cell writes exactly the 9 slots it read, so cells are independent;
//   in place, local:    read  q * stride, write opp(q) * stride.
// Row runs are processed in vectors of 8 cells (simd::VecD; the collision operators are written for a
// generic number type) with a scalar head and tail. PSM-covered cells in a run are collided in the same pass
// (psm_collide_lanes on the vector: one fluid collision, the PSM result kept in the covered lanes), so they
// are loaded only once.
//
// Two grids: the destination grid is written once per step and not read again before the next one, so its
// stores can bypass the cache (non-temporal): this removes the write-allocate read of grid B, 216 -> 144
// bytes moved per update in double precision (108 -> 72 B in single). The head runs up to a vector boundary
// so that every vector store is aligned (64-byte aligned arrays, stride a multiple of 8 cells). In place, the
// stores go to lines the cell has just read (no write-allocate, 144 B per update without streaming stores).
template <class Op, bool kCellForce, bool kForce, class T>
void Solver::bulk_kernel(const Op& op_in, const T* src, T* dst, const std::ptrdiff_t* read_offset,
                         const std::ptrdiff_t* write_offset, bool nontemporal) {
  using simd::VecD;
  constexpr int kL = simd::kLanes;
  constexpr int kLine = 64 / sizeof(T);  // cells per cache line of one population array
  const Op op = op_in;
  const int nx = cfg_.nx;
  const double fx0 = cfg_.force_x, fy0 = cfg_.force_y;
  const double* cfx = cell_fx_.data();
  const double* cfy = cell_fy_.data();
  const long nruns = static_cast<long>(runs_.size());
  const bool nt = nontemporal && LBMCORE_HAVE_SSE2;
  // Covered cells come sorted by grid index with per-row offsets (PsmField::finalize), so each row run
  // walks its own slice alongside its cells.
  const bool with_psm = psm_ && !psm_->cells().empty();
  const PsmField::Cell* cells = with_psm ? psm_->cells().data() : nullptr;
  const std::uint32_t* row_start = with_psm ? psm_->row_start().data() : nullptr;
  const PsmWeighting weighting = with_psm ? psm_->weighting() : PsmWeighting::kNobleTorczynski;
  const double tau = cfg_.collision.tau;
  std::ptrdiff_t off[kQ], woff[kQ];
  for (int q = 0; q < kQ; ++q) off[q] = read_offset[q], woff[q] = write_offset[q];

  // One cell (head, tail); psm: its covered-cell record or null, whose force goes into loads.
  const auto scalar_cell = [&](std::size_t idx, const PsmField::Cell* psm, ParticleLoad* loads) {
    double f[kQ];
#pragma GCC unroll 9
    for (int q = 0; q < kQ; ++q) f[q] = load_pop(src, q, idx + off[q]);
    double fx = fx0, fy = fy0;
    if constexpr (kCellForce) {
      fx += cfx[idx];
      fy += cfy[idx];
    }
    if (psm) {
      double b, usx, usy, px, py;
      psm_cell_parameters(*psm_, *psm, weighting, tau, b, usx, usy);
      psm_collide<kForce>(op, f, fx, fy, b, usx, usy, px, py);
      psm_->add_cell_load(loads, *psm, -px, -py);  // momentum the solid term gave the fluid, sign reversed
    } else {
      op.template collide<kForce>(f, fx, fy);
    }
#pragma GCC unroll 9
    for (int q = 0; q < kQ; ++q) store_pop(dst, q, woff[q] + idx, f[q]);
  };

#pragma omp parallel
  {
    // This thread's copy for the vector loop: never captured, so the compiler keeps its per-step constants
    // (1/tau, ...) in registers instead of recomputing them for every vector.
    const Op vop = op;
    ParticleLoad* loads = with_psm ? psm_->partial_loads(thread_index()) : nullptr;
    // Rows dealt round robin in blocks of 16 runs (~16 rows), not in one block per thread: grains lie at
    // the bottom of the collapse's domain, and one contiguous block per thread gave all the PSM work to
    // thread 0 (2 threads, MRT+LES+PSM: 311 M/s against 445 without PSM; docs/PERFORMANCE.md).
#pragma omp for schedule(static, 16)
    for (long r = 0; r < nruns; ++r) {
      const Run run = runs_[r];
      const std::size_t row = static_cast<std::size_t>(run.j) * nx;
      std::size_t a = row + run.i0;
      const std::size_t e = row + run.i1 + 1;
      // Covered cells of this row at or after a (sorted by index).
      std::size_t pk = 0, pend = 0;
      if (with_psm) {
        pk = row_start[run.j];
        pend = row_start[run.j + 1];
        while (pk < pend && row + cells[pk].i < a) ++pk;
      }
      const auto next_psm = [&](std::size_t idx) -> const PsmField::Cell* {
        if (pk < pend && row + cells[pk].i == idx) return &cells[pk++];
        return nullptr;
      };
      // Pull and collide the 8 cells from v on (PSM-covered lanes included) into f.
      const auto collide_vector = [&](std::size_t v, VecD * f) __attribute__((always_inline)) {
#pragma GCC unroll 9
        for (int q = 0; q < kQ; ++q) f[q] = load_vec(src + v + off[q], q);
        VecD fx = vbroadcast(fx0), fy = vbroadcast(fy0);
        if constexpr (kCellForce) {
          fx += vload(cfx + v);
          fy += vload(cfy + v);
        }
        if (pk < pend && row + cells[pk].i < v + kL) {
          // Covered cells in this vector: collide all lanes both ways and keep the PSM result where covered.
          alignas(64) double b[kL] = {}, usx[kL] = {}, usy[kL] = {};
          alignas(64) long long covered[kL] = {};
          const PsmField::Cell* lane_cell[kL] = {};
          for (; pk < pend && row + cells[pk].i < v + kL; ++pk) {
            const int l = static_cast<int>(row + cells[pk].i - v);
            lane_cell[l] = &cells[pk];
            covered[l] = -1;
            psm_cell_parameters(*psm_, *lane_cell[l], weighting, tau, b[l], usx[l], usy[l]);
          }
          simd::VecMask mask;
          std::memcpy(&mask, covered, sizeof mask);
          VecD px, py;
          psm_collide_lanes<kForce>(vop, f, fx, fy, vload(b), vload(usx), vload(usy), mask, px, py);
          for (int l = 0; l < kL; ++l) {
            if (lane_cell[l]) psm_->add_cell_load(loads, *lane_cell[l], -px[l], -py[l]);
          }
        } else {
          vop.template collide<kForce>(f, fx, fy);
        }
      };
      if (nt) {
        for (; (a % kLine) != 0 && a < e; ++a) scalar_cell(a, next_psm(a), loads);
      }
      // Pull and collide the 16 cells from v on, none of them covered, as one simd::VecD2: the two halves'
      // chains (loads, moments, 1/rho, relaxation, stores) interleave in program order, so the out-of-order
      // core overlaps the latencies one vector's chain leaves exposed. Lane for lane the operations of
      // collide_vector in the same order, so the same results (the same FMA contractions, which a pair of
      // overloaded operators does not keep: C++ leaves the order of their operands' evaluation open).
      const auto collide_pair = [&](std::size_t v, simd::VecD2 * f) __attribute__((always_inline)) {
#pragma GCC unroll 9
        for (int q = 0; q < kQ; ++q)
          f[q] = join(load_vec(src + v + off[q], q), load_vec(src + v + kL + off[q], q));
        simd::VecD2 fx = join(vbroadcast(fx0), vbroadcast(fx0)), fy = join(vbroadcast(fy0), vbroadcast(fy0));
        if constexpr (kCellForce) {
          fx += join(vload(cfx + v), vload(cfx + v + kL));
          fy += join(vload(cfy + v), vload(cfy + v + kL));
        }
        vop.template collide<kForce>(f, fx, fy);
      };
      // Stores 16 cells of single precision from v on (lo: the first 8), rounded as store_pop (f - w_q). With
      // streaming stores each population's 16 floats fill one cache line, written in one go, so that no
      // write-combining buffer is left half full while the other 8 populations are written (a partial line
      // evicted from it costs a read-modify-write in memory).
      const auto store_pair = [&](std::size_t v, int q, simd::VecD lo, simd::VecD hi, auto stream)
          __attribute__((always_inline)) {
        if constexpr (decltype(stream)::value) {
          stream_line(dst + woff[q] + v, to_float(add_weight(lo, -kW[q])), to_float(add_weight(hi, -kW[q])));
        } else {
          store_vec(dst + woff[q] + v, q, lo, false);
          store_vec(dst + woff[q] + v + kL, q, hi, false);
        }
      };
      // The store kind is a compile-time constant in each copy of the loops below: a runtime flag is
      // reloaded after every store (they may alias it).
      // Double precision: one vector of 8 cells per iteration (the pair loop measured slower there; issue
      // 18).
      const auto vector_loop = [&](auto stream) __attribute__((always_inline)) {
        for (; a + kL <= e; a += kL) {
          VecD f[kQ];
          collide_vector(a, f);
#pragma GCC unroll 9
          for (int q = 0; q < kQ; ++q) store_vec(dst + woff[q] + a, q, f[q], decltype(stream)::value);
        }
      };
      // Single precision: 16 cells per iteration, as a pair (collide_pair), or as two vectors where cells are
      // covered (psm_collide_lanes) or the stores stream (the pair measured slower there: 270 -> 250 M/s,
      // 2236 x 447, MRT, 1 thread).
      const auto pair_loop = [&](auto stream) __attribute__((always_inline)) {
        for (; a + 2 * kL <= e; a += 2 * kL) {
          if (decltype(stream)::value || (pk < pend && row + cells[pk].i < a + 2 * kL)) {
            VecD lo[kQ], f[kQ];
            collide_vector(a, lo);
            collide_vector(a + kL, f);
#pragma GCC unroll 9
            for (int q = 0; q < kQ; ++q) store_pair(a, q, lo[q], f[q], stream);
          } else {
            simd::VecD2 f[kQ];
            collide_pair(a, f);
#pragma GCC unroll 9
            for (int q = 0; q < kQ; ++q) store_pair(a, q, low_half(f[q]), high_half(f[q]), stream);
          }
        }
      };
      if constexpr (kLine == kL) {
        if (nt) {
          vector_loop(std::true_type{});
        } else {
          vector_loop(std::false_type{});
        }
      } else if (nt) {
        pair_loop(std::true_type{});  // the last < 16 cells one by one: no half line streamed
      } else {
        pair_loop(std::false_type{});
        vector_loop(std::false_type{});
      }
      for (; a < e; ++a) scalar_cell(a, next_psm(a), loads);
    }
#if LBMCORE_HAVE_SSE2
    _mm_sfence();  // make this thread's streaming stores globally visible before the implicit barrier
#endif
  }
}
template <class T>
void Solver::gather(const T* src, int i, int j, double* f, double* obs, const int* slot_of) const {
  const int nx = cfg_.nx, ny = cfg_.ny;
  const std::size_t idx = index(i, j);
  for (int q = 0; q < kQ; ++q) {
    int si = i - kCx[q], sj = j - kCy[q], qs = q;
    // Bounce-back from this cell's own outgoing population (half-way rule, Ladd 1994):
    // f_q(x) = f*_{-q}(x) + 6 w_q rho_0 c_q . u_wall, with rho_0 = 1.
    auto bounce = [&](double uwx, double uwy) {
      return load_pop(src, kOpp[q], pop(slot_of[kOpp[q]], idx)) + 6.0 * kW[q] * (kCx[q] * uwx + kCy[q] * uwy);
    };
    bool done = false;
    if (si < 0 || si >= nx) {
      const SideBoundary& b = cfg_.boundary[si < 0 ? 0 : 1];
      switch (b.type) {
        case BoundaryType::kPeriodic:
          si = (si + nx) % nx;
          break;
        case BoundaryType::kFreeSlip:
          si = i;  // specular reflection at the face: the mirrored population left this column
          qs = kReflectX[qs];
          break;
        case BoundaryType::kWall:
          f[q] = bounce(b.ux, b.uy);
          done = true;
          break;
        default:  // Zou-He: placeholder, overwritten by zou_he() for the unknown directions
          f[q] = bounce(0.0, 0.0);
          done = true;
          break;
      }
    }
    if (!done && (sj < 0 || sj >= ny)) {
      const SideBoundary& b = cfg_.boundary[sj < 0 ? 2 : 3];
      switch (b.type) {
        case BoundaryType::kPeriodic:
          sj = (sj + ny) % ny;
          break;
        case BoundaryType::kFreeSlip:
          sj = j;
          qs = kReflectY[qs];
          break;
        case BoundaryType::kWall:
          f[q] = bounce(b.ux, b.uy);
          done = true;
          break;
        default:
          f[q] = bounce(0.0, 0.0);
          done = true;
          break;
      }
    }
    if (done) continue;
    const std::size_t sidx = index(si, sj);
    const int sid = solid_[sidx];
    if (sid >= 0) {
      // Obstacle link: bounce back; the obstacle receives (f*_{-q} + f_q) c_{-q} (momentum exchange).
      f[q] = bounce(0.0, 0.0);
      if (!link_q_.empty()) {  // two grids only (slot_of is the identity)
        const auto it = link_q_.find(idx * kQ + kOpp[q]);
        if (it != link_q_.end()) {
          // Bouzidi et al. 2001, Eqs. 5-6, for the outgoing direction p = -q whose link is cut at fraction
          // qw.
          const double qw = it->second;
          const int p = kOpp[q];
          if (qw < 0.5) {
            // Needs f*_p one node further from the wall, at x + c_q; fall back to plain bounce-back there.
            const int bi = i + kCx[q], bj = j + kCy[q];
            if (bi >= 0 && bi < nx && bj >= 0 && bj < ny && solid_[index(bi, bj)] < 0) {
              f[q] = 2.0 * qw * load_pop(src, p, pop(p, idx)) +
                     (1.0 - 2.0 * qw) * load_pop(src, p, pop(p, index(bi, bj)));
            }
          } else {
            f[q] = load_pop(src, p, pop(p, idx)) / (2.0 * qw) +
                   (2.0 * qw - 1.0) / (2.0 * qw) * load_pop(src, q, pop(q, idx));
          }
        }
      }
      if (obs) {
        const double m = load_pop(src, kOpp[q], pop(slot_of[kOpp[q]], idx)) + f[q];
        obs[2 * sid] -= m * kCx[q];
        obs[2 * sid + 1] -= m * kCy[q];
      }
      continue;
    }
    f[q] = load_pop(src, qs, pop(slot_of[qs], sidx));
  }
  apply_zou_he(i, j, f);
}

// A node on two Zou-He sides (a corner) takes the first in the order left, right, bottom, top; where a
// Zou-He side meets a wall the wall's bounce-back supplies the populations Zou-He treats as known.
void Solver::apply_zou_he(int i, int j, double* f) const {
  const int nx = cfg_.nx, ny = cfg_.ny;
  if (i == 0 && is_zou_he(cfg_.boundary[0].type)) {
    zou_he(Side::kLeft, i, j, f);
  } else if (i == nx - 1 && is_zou_he(cfg_.boundary[1].type)) {
    zou_he(Side::kRight, i, j, f);
  } else if (j == 0 && is_zou_he(cfg_.boundary[2].type)) {
    zou_he(Side::kBottom, i, j, f);
  } else if (j == ny - 1 && is_zou_he(cfg_.boundary[3].type)) {
    zou_he(Side::kTop, i, j, f);
  }
}

// Zou & He 1997 (Phys. Fluids 9, 1591) in the direction-independent form of Hecht & Harting 2010
// (J. Stat. Mech. P01018, Eqs. 9-12): with inward normal n and tangent t,
//   rho = (sum_{c.n=0} f + 2 sum_{c.n<0} f) / (1 - u.n)          (velocity given), or
//   u.n = 1 - (sum_{c.n=0} f + 2 sum_{c.n<0} f) / rho, u.t = 0     (density given);
//   f_q = f_{-q} + 6 w_q rho c_q.u - (c_q.t) N_t for c_q.n > 0,  N_t = 1/2 sum_{c.n=0} f (c.t) - rho u.t / 3.
// Force corrections at the boundary node are neglected (O(F) on one node row).
void Solver::zou_he(Side side, int i, int j, double* f) const {
  const SideBoundary& b = cfg_.boundary[static_cast<int>(side)];
  int nxv = 0, nyv = 0;
  switch (side) {
    case Side::kLeft:
      nxv = 1;
      break;
    case Side::kRight:
      nxv = -1;
      break;
    case Side::kBottom:
      nyv = 1;
      break;
    case Side::kTop:
      nyv = -1;
      break;
  }
  const int txv = -nyv, tyv = nxv;
  double s0 = 0.0, sneg = 0.0, st = 0.0;
  for (int q = 0; q < kQ; ++q) {
    const int cn = kCx[q] * nxv + kCy[q] * nyv;
    if (cn == 0) {
      s0 += f[q];
      st += f[q] * (kCx[q] * txv + kCy[q] * tyv);
    } else if (cn < 0) {
      sneg += f[q];
    }
  }
  double rho, ux, uy;
  if (b.type == BoundaryType::kVelocity) {
    const int k = (side == Side::kLeft || side == Side::kRight) ? j : i;
    ux = b.profile_ux.empty() ? b.ux : b.profile_ux[k];
    uy = b.profile_uy.empty() ? b.uy : b.profile_uy[k];
    rho = (s0 + 2.0 * sneg) / (1.0 - (ux * nxv + uy * nyv));
  } else {
    rho = b.rho;
    const double un = 1.0 - (s0 + 2.0 * sneg) / rho;
    ux = un * nxv;
    uy = un * nyv;
  }
  const double nt = 0.5 * st - rho * (ux * txv + uy * tyv) / 3.0;
  for (int q = 0; q < kQ; ++q) {
    if (kCx[q] * nxv + kCy[q] * nyv <= 0) continue;
    f[q] = f[kOpp[q]] + 6.0 * kW[q] * rho * (kCx[q] * ux + kCy[q] * uy) - (kCx[q] * txv + kCy[q] * tyv) * nt;
  }
}

template <class Op, class T>
void Solver::generic_kernel(const Op& op, const T* src, T* dst) {
  const long ng = static_cast<long>(generic_.size());
  const std::size_t nobs = obstacle_force_.size();
  std::fill(obstacle_force_.begin(), obstacle_force_.end(), 0.0);
#pragma omp parallel
  {
    std::vector<double> local(nobs, 0.0);
#pragma omp for schedule(static)
    for (long k = 0; k < ng; ++k) {
      const std::size_t idx = static_cast<std::size_t>(generic_[k]);
      const int i = static_cast<int>(idx % cfg_.nx), j = static_cast<int>(idx / cfg_.nx);
      double f[kQ];
      gather(src, i, j, f, nobs ? local.data() : nullptr, kSameSlot);
      op(f, force_x(idx), force_y(idx));
      for (int q = 0; q < kQ; ++q) store_pop(dst, q, pop(q, idx), f[q]);
    }
#pragma omp critical(lbmcore_obstacle_force)
    for (std::size_t k = 0; k < nobs; ++k) obstacle_force_[k] += local[k];
  }
}

// Partially saturated cells (Noble & Torczynski 1998) that the bulk pass did not take (next to boundaries or
// obstacles): recompute them from the same source grid and overwrite what the generic kernel wrote there.
// Walks the boundary-aware cells (generic_, a few rows and columns) and finds their coverage by binary
// search, so the cost is proportional to those cells, not to the covered ones. Covered cells on bounce-back
// obstacle cells are not collided and add no load.
template <class Op, class T>
void Solver::psm_kernel(const Op& op, const T* src, T* dst) {
  const long ng = static_cast<long>(generic_.size());
  const int nx = cfg_.nx;
#pragma omp parallel
  {
    ParticleLoad* loads = psm_->partial_loads(thread_index());
#pragma omp for schedule(static)
    for (long k = 0; k < ng; ++k) {
      const auto idx = static_cast<std::size_t>(generic_[static_cast<std::size_t>(k)]);
      const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
      const int e = psm_->cell_entry(i, j);
      if (e < 0) continue;
      double f[kQ];
      gather(src, i, j, f, nullptr, kSameSlot);
      collide_boundary_cell(op, idx, f, loads, e);
      for (int q = 0; q < kQ; ++q) store_pop(dst, q, pop(q, idx), f[q]);
    }
  }
}

template <class Op, class T>
void Solver::in_place_generic_stream(const Op& op, T* a) {
  const long ng = static_cast<long>(generic_.size());
  const std::size_t nobs = obstacle_force_.size();
  std::fill(obstacle_force_.begin(), obstacle_force_.end(), 0.0);
  std::fill(obstacle_force_next_.begin(), obstacle_force_next_.end(), 0.0);
  const bool with_psm = psm_ && !psm_->cells().empty();
  const int nx = cfg_.nx;
#pragma omp parallel
  {
    std::vector<double> pulled(nobs, 0.0), pushed(nobs, 0.0);
    ParticleLoad* loads = with_psm ? psm_->partial_loads(thread_index()) : nullptr;
#pragma omp for schedule(static)
    for (long k = 0; k < ng; ++k) {
      const auto idx = static_cast<std::size_t>(generic_[static_cast<std::size_t>(k)]);
      const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
      double f[kQ];
      gather(a, i, j, f, nobs ? pulled.data() : nullptr, kSwappedSlot);
      collide_boundary_cell(op, idx, f, loads, loads ? psm_->cell_entry(i, j) : -1);
      for (int p = 0; p < kQ; ++p) {
        const Slot to = pushed_slot(p, i, j);
        store_pop(a, p, to.pos, f[p] + to.added);
        if (to.obstacle >= 0 && nobs) {
          // The next step's momentum exchange on this link, (f*_p + f_{-p}) c_p with f_{-p} = f*_p
          // (gather()).
          pushed[2 * to.obstacle] += 2.0 * f[p] * kCx[p];
          pushed[2 * to.obstacle + 1] += 2.0 * f[p] * kCy[p];
        }
      }
    }
#pragma omp critical(lbmcore_obstacle_force)
    for (std::size_t k = 0; k < nobs; ++k) {
      obstacle_force_[k] += pulled[k];
      obstacle_force_next_[k] += pushed[k];
    }
  }
}

template <class Op, class T>
void Solver::in_place_generic_local(const Op& op, T* a) {
  const long ng = static_cast<long>(generic_.size());
  const bool with_psm = psm_ && !psm_->cells().empty();
  const int nx = cfg_.nx;
#pragma omp parallel
  {
    ParticleLoad* loads = with_psm ? psm_->partial_loads(thread_index()) : nullptr;
#pragma omp for schedule(static)
    for (long k = 0; k < ng; ++k) {
      const auto idx = static_cast<std::size_t>(generic_[static_cast<std::size_t>(k)]);
      const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
      double f[kQ];
      for (int q = 0; q < kQ; ++q) f[q] = load_pop(a, q, pop(q, idx));
      apply_zou_he(i, j, f);
      collide_boundary_cell(op, idx, f, loads, loads ? psm_->cell_entry(i, j) : -1);
      for (int q = 0; q < kQ; ++q) store_pop(a, q, pop(kOpp[q], idx), f[q]);
    }
  }
}

template <class Op>
void Solver::collide_boundary_cell(const Op& op, std::size_t idx, double* f, ParticleLoad* loads,
                                   int entry) const {
  if (entry < 0) {
    op(f, force_x(idx), force_y(idx));
    return;
  }
  const PsmField::Cell& c = psm_->cells()[static_cast<std::size_t>(entry)];
  double b, usx, usy, px, py;
  psm_cell_parameters(*psm_, c, psm_->weighting(), cfg_.collision.tau, b, usx, usy);
  psm_collide<true>(op, f, force_x(idx), force_y(idx), b, usx, usy, px, py);
  psm_->add_cell_load(loads, c, -px, -py);  // momentum the solid term gave the fluid, sign reversed
}

Solver::Slot Solver::pushed_slot(int p, int i, int j) const {
  int ti = i + kCx[p], tj = j + kCy[p], tq = p;
  // gather()'s bounce-back: f_{-p}(x) = f*_p(x) + 6 w_{-p} c_{-p} . u_wall, in the cell's own slot of -p.
  const auto bounce = [&](double uwx, double uwy, int obstacle) {
    return Slot{pop(kOpp[p], index(i, j)), -6.0 * kW[p] * (kCx[p] * uwx + kCy[p] * uwy), obstacle};
  };
  // Crossing one axis (x, then y, as in gather()): t the target coordinate, own the cell's, n the size,
  // first_side the side below 0. Wrapped (periodic), reflected (free slip), else the bounce-back slot.
  const auto cross = [&](int& t, int own, int n, int first_side, const auto& reflect) -> const SideBoundary* {
    if (t >= 0 && t < n) return nullptr;
    const SideBoundary& b = cfg_.boundary[t < 0 ? first_side : first_side + 1];
    if (b.type == BoundaryType::kPeriodic) {
      t = (t + n) % n;
      return nullptr;
    }
    if (b.type == BoundaryType::kFreeSlip) {
      t = own;
      tq = reflect[tq];
      return nullptr;
    }
    return &b;  // a wall, or Zou-He (gather()'s placeholder, overwritten by zou_he())
  };
  for (const SideBoundary* b : {cross(ti, i, cfg_.nx, 0, kReflectX), cross(tj, j, cfg_.ny, 2, kReflectY)}) {
    if (!b) continue;
    const bool wall = b->type == BoundaryType::kWall;
    return bounce(wall ? b->ux : 0.0, wall ? b->uy : 0.0, -1);
  }
  const std::size_t t = index(ti, tj);
  if (solid_[t] >= 0) return bounce(0.0, 0.0, solid_[t]);
  return {pop(tq, t)};
}

// Halo of a block. With sigma = +1 for a ghost column on the right, -1 on the left, the receiving block's
// edge cells need from its ghost column: two grids, f_q with c_qx = -sigma, stored in array q; in place
// (layout 0, before a streaming step), the same f_q, stored in array opp(q), whose c_x is +sigma. Its edge
// cells' streaming push writes f*_q with c_qx = +sigma into the ghost's array q, which belongs to the
// neighbour's edge cell: seen from that neighbour's ghost side, c_x = -sigma.
void Solver::halo_slots(Side ghost_side, HaloPart part, int* slots) const {
  const int sigma = ghost_side == Side::kRight ? 1 : -1;
  const int cx = part == HaloPart::kEdge && in_place_ ? sigma : -sigma;
  int n = 0;
  for (int q = 0; q < kQ; ++q)
    if (kCx[q] == cx) slots[n++] = q;
}

namespace {

Side opposite(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }

}  // namespace

int Solver::halo_part_slots(Side ghost_side, HaloPart part, int* slots) const {
  if (part != HaloPart::kWhole) {
    halo_slots(ghost_side, part, slots);
    return 3;
  }
  // Two grids: array q holds f*_q of the cell (the in-place layouts store a cell's values elsewhere).
  if (in_place_)
    throw ParameterError("the whole-column halo (HaloPart::kWhole) needs the two-grid streaming");
  for (int q = 0; q < kQ; ++q) slots[q] = q;
  return kQ;
}

void Solver::pack_halo(Side side, HaloPart part, double* out) const {
  const int s = static_cast<int>(side);
  if (s > 1 || !cfg_.ghost_column[s])
    throw ParameterError(std::string("pack_halo: the ") + side_name(side) + " side has no ghost column");
  const int ghost = side == Side::kLeft ? 0 : cfg_.nx - 1;
  const int col = part == HaloPart::kPushed ? ghost : (side == Side::kLeft ? 1 : cfg_.nx - 2);
  int slots[kQ];
  const int nslots = halo_part_slots(opposite(side), part, slots);
  std::size_t k = 0;
  for (int slot = 0; slot < nslots; ++slot)
    for (int j = 0, q = slots[slot]; j < cfg_.ny; ++j) {
      const std::size_t pos = pop(q, index(col, j));
      out[k++] = single_ ? static_cast<double>(g_[cur_][pos]) : f_[cur_][pos];
    }
}

void Solver::unpack_halo(Side side, HaloPart part, const double* in) {
  const int s = static_cast<int>(side);
  if (s > 1 || !cfg_.ghost_column[s])
    throw ParameterError(std::string("unpack_halo: the ") + side_name(side) + " side has no ghost column");
  const int ghost = side == Side::kLeft ? 0 : cfg_.nx - 1;
  const int col = part == HaloPart::kPushed ? (side == Side::kLeft ? 1 : cfg_.nx - 2) : ghost;
  int slots[kQ];
  const int nslots = halo_part_slots(side, part, slots);
  // A pushed diagonal population of the bottom or top row whose sender row j - c_qy lies beyond a wall (or a
  // Zou-He row's placeholder) was never pushed: this block's own bounce-back of that row is stored in the
  // slot instead (pushed_slot()); periodic and free-slip sides do push into it.
  const auto pushed_from_beyond_wall = [&](int q, int j) {
    const int from = j - kCy[q];
    if (from >= 0 && from < cfg_.ny) return false;
    const BoundaryType t = cfg_.boundary[from < 0 ? 2 : 3].type;
    return t != BoundaryType::kPeriodic && t != BoundaryType::kFreeSlip;
  };
  std::size_t k = 0;
  for (int slot = 0; slot < nslots; ++slot)
    for (int j = 0, q = slots[slot]; j < cfg_.ny; ++j, ++k) {
      if (part == HaloPart::kPushed && pushed_from_beyond_wall(q, j)) continue;
      const std::size_t pos = pop(q, index(col, j));
      if (single_) {
        g_[cur_][pos] = static_cast<float>(in[k]);  // a float read back from a double: exact
      } else {
        f_[cur_][pos] = in[k];
      }
    }
}

void Solver::copy_columns_out(int i0, int n, double* out) const {
  std::size_t k = 0;
  for (int i = i0; i < i0 + n; ++i)
    for (int j = 0; j < cfg_.ny; ++j)
      for (int q = 0; q < kQ; ++q) out[k++] = value(q, index(i, j));
}

void Solver::copy_columns_in(int i0, int n, const double* in) {
  if (in_place_ && phase_ == 1) to_local_layout();  // layout 1 stores a cell's values in its neighbours
  std::size_t k = 0;
  for (int i = i0; i < i0 + n; ++i)
    for (int j = 0; j < cfg_.ny; ++j)
      for (int q = 0; q < kQ; ++q) set_value(q, index(i, j), in[k++]);
}

void Solver::to_local_layout() {
  if (!in_place_ || phase_ == 0) return;
  std::vector<double> post(kQ * n_);
  for (std::size_t idx = 0; idx < n_; ++idx) {
    for (int q = 0; q < kQ; ++q) post[q * n_ + idx] = value(q, idx);
  }
  phase_ = 0;
  for (std::size_t idx = 0; idx < n_; ++idx) {
    for (int q = 0; q < kQ; ++q) set_value(q, idx, post[q * n_ + idx]);
  }
}

void Solver::use_two_grid() {
  if (!in_place_) return;
  to_local_layout();
  // Layout 0 is the two-grid layout with each direction's array exchanged with its opposite's.
  for (int q = 1; q < kQ; ++q) {
    if (kOpp[q] < q) continue;
    const std::size_t a = pop(q, 0), b = pop(kOpp[q], 0);
    if (single_) {
      std::swap_ranges(g_[0].begin() + a, g_[0].begin() + a + stride_, g_[0].begin() + b);
    } else {
      std::swap_ranges(f_[0].begin() + a, f_[0].begin() + a + stride_, f_[0].begin() + b);
    }
  }
  if (single_) {
    g_[1].assign(g_[0].size(), 0.0f);
  } else {
    f_[1].assign(f_[0].size(), 0.0);
  }
  cur_ = 0;
  in_place_ = false;
  cfg_.streaming = Streaming::kTwoGrid;
}

template <class T>
void Solver::ibb_prepare(T* src) {
  IbbField& field = *ibb_;
  field.finalize(solid_);
  IbbField::Exchange& ex = field.mutable_exchange();
  const int nx = cfg_.nx, ny = cfg_.ny;
  const bool px = cfg_.boundary[0].type == BoundaryType::kPeriodic;
  const bool py = cfg_.boundary[2].type == BoundaryType::kPeriodic;
  // A decomposed lattice's block: its ghost columns' nodes are the neighbour's, which covers, refills and
  // recomputes them (skipped here and in ibb_kernel()); the ghost holds their populations for the block's
  // own nodes to read (halo kWhole before this, kEdge after it).
  const auto ghost_node = [&](std::size_t idx) { return is_ghost_column(static_cast<int>(idx % nx)); };
  // Nodes covered this step leave the fluid with their post-collision momentum.
  for (const std::uint32_t idx : field.solid_nodes()) {
    if (field.previous_owner(idx) >= 0 || ghost_node(idx)) continue;
    for (int q = 1; q < kQ; ++q) {
      const double v = load_pop(src, q, pop(q, idx));
      ex.covered[0] += v * kCx[q];
      ex.covered[1] += v * kCy[q];
    }
    ++ex.covered_nodes;
  }
  // Nodes uncovered this step: equilibrium at the disc's rigid-body velocity at the node and the mean density
  // of the neighbours that were fluid last step (ibb.hpp).
  for (const std::uint32_t idx : field.previous_solid_nodes()) {
    if (field.owner(idx) >= 0 || solid_[idx] >= 0 || ghost_node(idx)) continue;
    const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
    double rho_sum = 0.0;
    int count = 0;
    for (int q = 1; q < kQ; ++q) {
      int ni = i + kCx[q], nj = j + kCy[q];
      if (ni < 0 || ni >= nx) {
        if (!px) continue;
        ni = (ni + nx) % nx;
      }
      if (nj < 0 || nj >= ny) {
        if (!py) continue;
        nj = (nj + ny) % ny;
      }
      const std::size_t n = index(ni, nj);
      if (solid_[n] >= 0 || field.previous_owner(n) >= 0) continue;
      for (int k = 0; k < kQ; ++k) rho_sum += load_pop(src, k, pop(k, n));
      ++count;
    }
    const double rho = count > 0 ? rho_sum / count : 1.0;
    double ux = 0.0, uy = 0.0;
    const std::int32_t p = field.previous_owner(idx);
    if (field.has_particle(p)) {
      double rx, ry;
      field.arm(p, i + 0.5, j + 0.5, rx, ry);
      field.rigid_velocity(p, rx, ry, ux, uy);
    }
    for (int q = 0; q < kQ; ++q) store_pop(src, q, pop(q, idx), equilibrium(q, rho, ux, uy));
    ex.refilled[0] += rho * ux;
    ex.refilled[1] += rho * uy;
    ++ex.refilled_nodes;
  }
}

template <class Op, class T>
void Solver::ibb_kernel(const Op& op, const T* src, T* dst) {
  IbbField& field = *ibb_;
  const int nx = cfg_.nx, ny = cfg_.ny;
  const bool px = cfg_.boundary[0].type == BoundaryType::kPeriodic;
  const bool py = cfg_.boundary[2].type == BoundaryType::kPeriodic;
  const auto& links = field.links();
  const auto& nodes = field.boundary_nodes();
  const auto& start = field.link_start();
  std::vector<ParticleLoad>& loads = field.mutable_loads();
  IbbField::Exchange& ex = field.mutable_exchange();
  std::ptrdiff_t pull_offset[kQ];  // x - c_q is this many nodes before x
  for (int q = 0; q < kQ; ++q) pull_offset[q] = static_cast<std::ptrdiff_t>(kCy[q]) * nx + kCx[q];
  // The bulk pass streamed the whole grid through the caches before this, so every boundary node's pull
  // misses: fetch the populations a few nodes ahead (a hint only, values unchanged).
  constexpr std::size_t kAhead = 4;
  const auto prefetch_node = [&](std::size_t at) {
    for (int q = 0; q < kQ; ++q) {
      __builtin_prefetch(src + pop(q, at) - pull_offset[q]);
      __builtin_prefetch(src + pop(q, at));
      __builtin_prefetch(dst + pop(q, at), 1);
    }
  };
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::size_t idx = nodes[k];
    if (k + kAhead < nodes.size()) prefetch_node(nodes[k + kAhead]);
    const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
    // A ghost node's links are the neighbour block's (their momentum exchange is counted once, there).
    if (is_ghost_column(i)) continue;
    double f[kQ];
    if (bulk_[idx]) {
      // All 8 neighbours inside the grid and not fixed obstacles, off the Zou-He rows (classify()): gather()
      // reduces to the plain pull f_q(x) = f*_q(x - c_q), so take it without the side and obstacle tests.
      for (int q = 0; q < kQ; ++q) f[q] = load_pop(src, q, pop(q, idx) - pull_offset[q]);
    } else {
      gather(src, i, j, f, nullptr, kSameSlot);  // fixed obstacles and sides; cut links replaced below
    }
    double rho = 0.0;
    for (int q = 0; q < kQ; ++q) rho += load_pop(src, q, pop(q, idx));
    for (std::uint32_t l = start[k]; l < start[k + 1]; ++l) {
      const IbbField::Link& link = links[l];
      const int p = link.p, back = kOpp[p];
      const double qw = link.q;
      // Surface velocity at the wall point x_f + q c_p.
      double rx, ry, uwx, uwy;
      field.arm(link.particle, i + 0.5 + qw * kCx[p], j + 0.5 + qw * kCy[p], rx, ry);
      field.rigid_velocity(link.particle, rx, ry, uwx, uwy);
      const double fp = load_pop(src, p, pop(p, idx));
      const double wall = -6.0 * kW[p] * rho * (kCx[p] * uwx + kCy[p] * uwy);  // 2 w rho c_{-p}.u_w / c_s^2
      double fin;
      if (qw < 0.5) {
        // Bouzidi et al. 2001, Eq. 5: needs f*_p one node further from the wall, at x_f - c_p. Where that
        // node is not fluid (a side wall, a fixed obstacle, another disc), the half-way bounce-back at the
        // face between the two nodes stands for it: f*_p(x_f - c_p) := f*_{-p}(x_f) (ibb.hpp, "Narrow gaps").
        int fi = i - kCx[p], fj = j - kCy[p];
        bool fluid = true;
        if (fi < 0 || fi >= nx) fluid = px, fi = (fi + nx) % nx;
        if (fj < 0 || fj >= ny) fluid = fluid && py, fj = (fj + ny) % ny;
        const std::size_t ff = index(fi, fj);
        fluid = fluid && !excluded(ff);
        const double far = fluid ? load_pop(src, p, pop(p, ff)) : load_pop(src, back, pop(back, idx));
        fin = 2.0 * qw * fp + (1.0 - 2.0 * qw) * far + wall;
      } else {
        // Eq. 6.
        fin = fp / (2.0 * qw) + (2.0 * qw - 1.0) / (2.0 * qw) * load_pop(src, back, pop(back, idx)) +
              wall / (2.0 * qw);
      }
      f[back] = fin;
      // Momentum exchange: plain (f*_p + f_{-p}) c_p, and Wen et al. 2014's Galilean-invariant form
      // f*_p (c_p - u_w) - f_{-p} (c_{-p} - u_w).
      const double mx = (fp + fin) * kCx[p], my = (fp + fin) * kCy[p];
      ex.link[0] += mx;
      ex.link[1] += my;
      const double fx = mx - (fp - fin) * uwx, fy = my - (fp - fin) * uwy;
      ParticleLoad& load = loads[static_cast<std::size_t>(link.particle)];
      load.fx += fx;
      load.fy += fy;
      load.torque += rx * fy - ry * fx;
    }
    op(f, force_x(idx), force_y(idx));
    for (int q = 0; q < kQ; ++q) store_pop(dst, q, pop(q, idx), f[q]);
  }
  // Covered nodes: equilibrium at rho = 1 and the rigid-body velocity, so that they stay finite.
  const auto& solid = field.solid_nodes();
  for (std::size_t k = 0; k < solid.size(); ++k) {
    const std::size_t idx = solid[k];
    if (k + 2 * kAhead < solid.size()) {
      for (int q = 0; q < kQ; ++q) __builtin_prefetch(dst + pop(q, solid[k + 2 * kAhead]), 1);
    }
    const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx);
    if (is_ghost_column(i)) continue;  // the neighbour's: its halo brings the reset values
    double rx, ry, ux, uy;
    field.arm(field.owner(idx), i + 0.5, j + 0.5, rx, ry);
    field.rigid_velocity(field.owner(idx), rx, ry, ux, uy);
    for (int q = 0; q < kQ; ++q) store_pop(dst, q, pop(q, idx), equilibrium(q, 1.0, ux, uy));
  }
}

template <class Op, class T>
void Solver::step_with_storage(const Op& op, T* src, T* dst) {
  if (psm_) psm_->finalize();  // a no-op when the caller finalized the mapping (and timed it as mapping)
  const bool with_psm = psm_ && !psm_->cells().empty();
  if (with_psm) psm_->begin_loads(max_threads());
  const std::size_t st = stride_;
  std::ptrdiff_t rd[kQ], wr[kQ];
  for (int q = 0; q < kQ; ++q) {
    const std::ptrdiff_t link = kCy[q] * cfg_.nx + kCx[q];
    const auto own = static_cast<std::ptrdiff_t>(q * st), opp = static_cast<std::ptrdiff_t>(kOpp[q] * st);
    if (!in_place_) {
      rd[q] = own - link, wr[q] = own;
    } else if (phase_ == 0) {
      rd[q] = opp - link, wr[q] = own + link;  // stream: pull from x - c_q, push to x + c_q
    } else {
      rd[q] = own, wr[q] = opp;  // local
    }
  }
  const bool nt = nontemporal_ && !in_place_;
  if (ibb_ && !ibb_prepared_) ibb_prepare(src);  // two grids only (enable_ibb)
  ibb_prepared_ = false;
  if (!cell_fx_.empty()) {
    bulk_kernel<Op, true, true>(op, src, dst, rd, wr, nt);
  } else if (cfg_.force_x != 0.0 || cfg_.force_y != 0.0) {
    bulk_kernel<Op, false, true>(op, src, dst, rd, wr, nt);
  } else {
    bulk_kernel<Op, false, false>(op, src, dst, rd, wr, nt);  // no force anywhere: skip the Guo source
  }
  if (!in_place_) {
    generic_kernel(op, src, dst);
    if (with_psm) psm_kernel(op, src, dst);
    if (ibb_) ibb_kernel(op, src, dst);
  } else if (phase_ == 0) {
    in_place_generic_stream(op, dst);
  } else {
    in_place_generic_local(op, dst);
    obstacle_force_.swap(obstacle_force_next_);  // exchanged by the previous streaming step's push
  }
  if (with_psm) psm_->end_loads();
}

template <class Op>
void Solver::step_with(const Op& op) {
  const int to = in_place_ ? cur_ : 1 - cur_;
  if (single_) {
    step_with_storage(op, g_[cur_].data(), g_[to].data());
  } else {
    step_with_storage(op, f_[cur_].data(), f_[to].data());
  }
}

void Solver::step() {
  if (dirty_) classify();
  const CollisionConfig& c = cfg_.collision;
  const double cs = c.smagorinsky;
  switch (c.op) {
    case Operator::kBgk:
      if (c.les) {
        step_with(BgkCollision<true>{c.tau, cs});
      } else {
        step_with(BgkCollision<false>{c.tau, cs});
      }
      break;
    case Operator::kTrt:
      if (c.les) {
        step_with(TrtCollision<true>{c.tau, c.trt_magic, cs});
      } else {
        step_with(TrtCollision<false>{c.tau, c.trt_magic, cs});
      }
      break;
    case Operator::kMrt:
      if (c.les) {
        step_with(MrtCollision<true>{c.tau, c.mrt, cs});
      } else {
        step_with(MrtCollision<false>{c.tau, c.mrt, cs});
      }
      break;
  }
  if (in_place_) {
    phase_ = 1 - phase_;
  } else {
    cur_ = 1 - cur_;
  }
  ++step_;
  if (cfg_.check_interval > 0 && step_ % cfg_.check_interval == 0) {
    scanned_max_velocity_ = check_stability();
    scanned_step_ = step_;
  }
}

void Solver::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
}

CellMoments Solver::moments(int i, int j) const {
  const std::size_t idx = index(i, j);
  double f[kQ];
  for (int q = 0; q < kQ; ++q) f[q] = value(q, idx);
  // The stored populations are post-collision: the collision added F to j, so the velocity of the step,
  // (j_pre + F/2)/rho (Guo et al. 2002), is (j_post - F/2)/rho.
  return cell_moments(f, -force_x(idx), -force_y(idx));
}

double Solver::check_stability() const {
  // The scan runs every check_interval steps over every fluid cell, so it must cost no more than a
  // moments evaluation per cell: a parallel max-reduction, and only if a cell fails, a serial rescan
  // in row-major order that names the first failing cell (the same cell whatever the thread count).
  const double limit = cfg_.max_lattice_velocity;
  const int nx = cfg_.nx, ny = cfg_.ny;
  // Density and speed of fluid cell (i, j); false where it fails the check.
  const auto cell_ok = [&](int i, int j, double& rho, double& u) {
    const CellMoments m = moments(i, j);
    rho = m.rho;
    u = std::sqrt(m.ux * m.ux + m.uy * m.uy);
    return std::isfinite(rho) && rho > 0.0 && std::isfinite(u) && u <= limit;
  };
  double umax = 0.0;
  int failed = 0;
#pragma omp parallel for schedule(static) reduction(max : umax) reduction(| : failed)
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (solid_[index(i, j)] >= 0 || is_ghost_column(i)) continue;
      double rho, u;
      if (!cell_ok(i, j, rho, u)) failed = 1;
      umax = std::max(umax, u);
    }
  }
  if (!failed) return umax;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double rho, u;
      if (solid_[index(i, j)] >= 0 || is_ghost_column(i) || cell_ok(i, j, rho, u)) continue;
      std::ostringstream msg;
      msg << "lbmcore: instability at step " << step_ << ", cell (" << i << ", " << j << "): ";
      if (!std::isfinite(rho) || !(rho > 0.0)) {
        msg << "density = " << rho;
        throw InstabilityError(msg.str(), step_, i, j, rho);
      }
      msg << "lattice velocity |u| = " << u << " exceeds the limit " << limit << " (max_lattice_velocity)";
      throw InstabilityError(msg.str(), step_, i, j, u);
    }
  }
  return umax;  // not reached: the reduction saw a failing cell, the rescan finds it
}

void Solver::fields(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const {
  rho.assign(n_, 1.0);
  ux.assign(n_, 0.0);
  uy.assign(n_, 0.0);
  for (int j = 0; j < cfg_.ny; ++j) {
    for (int i = 0; i < cfg_.nx; ++i) {
      const std::size_t idx = index(i, j);
      if (not_owned_fluid(idx)) continue;
      const CellMoments m = moments(i, j);
      rho[idx] = m.rho;
      ux[idx] = m.ux;
      uy[idx] = m.uy;
    }
  }
}

std::vector<double> Solver::vorticity(const std::vector<double>& ux, const std::vector<double>& uy) const {
  const int nx = cfg_.nx, ny = cfg_.ny;
  const bool px = cfg_.boundary[0].type == BoundaryType::kPeriodic;
  const bool py = cfg_.boundary[2].type == BoundaryType::kPeriodic;
  std::vector<double> w(n_, 0.0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      int il = i - 1, ir = i + 1, jd = j - 1, ju = j + 1;
      double hx = 2.0, hy = 2.0;
      if (px) {
        il = (il + nx) % nx;
        ir = ir % nx;
      } else {
        if (il < 0) il = i, hx = 1.0;
        if (ir >= nx) ir = i, hx = 1.0;
      }
      if (py) {
        jd = (jd + ny) % ny;
        ju = ju % ny;
      } else {
        if (jd < 0) jd = j, hy = 1.0;
        if (ju >= ny) ju = j, hy = 1.0;
      }
      w[index(i, j)] =
          (uy[index(ir, j)] - uy[index(il, j)]) / hx - (ux[index(i, ju)] - ux[index(i, jd)]) / hy;
    }
  }
  return w;
}

double Solver::max_velocity() const {
  double umax = 0.0;
  const int ny = cfg_.ny;
#pragma omp parallel for schedule(static) reduction(max : umax)
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < cfg_.nx; ++i) {
      if (not_owned_fluid(index(i, j))) continue;
      const CellMoments m = moments(i, j);
      umax = std::max(umax, std::sqrt(m.ux * m.ux + m.uy * m.uy));
    }
  }
  return umax;
}

double Solver::total_mass() const {
  double mass = 0.0;
  for (std::size_t idx = 0; idx < n_; ++idx) {
    if (not_owned_fluid(idx)) continue;
    for (int q = 0; q < kQ; ++q) mass += value(q, idx);
  }
  return mass;
}

std::array<double, 2> Solver::total_momentum() const {
  double jx = 0.0, jy = 0.0;
  for (std::size_t idx = 0; idx < n_; ++idx) {
    if (not_owned_fluid(idx)) continue;
    for (int q = 0; q < kQ; ++q) {
      jx += kCx[q] * value(q, idx);
      jy += kCy[q] * value(q, idx);
    }
  }
  return {jx, jy};
}

}  // namespace runout::lbm
