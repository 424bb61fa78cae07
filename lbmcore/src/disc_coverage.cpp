#include "lbmcore/disc_coverage.hpp"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__) && defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
#include <immintrin.h>
// glibc's vector asin (libmvec, linked through libm; declared by <math.h> only under -ffast-math, which
// lbmcore does not use): 8 lanes, within 4 ulp of asin.
extern "C" __m512d _ZGVeN8v_asin(__m512d);
#define LBMCORE_VECTOR_ASIN 1
#endif

namespace runout::lbm {
namespace {

// sqrt(r^2 - x^2), evaluated as sqrt((r - x)(r + x)): exactly 0 at x = +-r and accurate to a few ulp near
// there, where r * r - x * x cancels (with fused multiply-add contraction it leaves the rounding error of
// r * r, ~1e-15, whose square root put 1.5e-7 of spurious area into the cells holding a disc's extreme
// points).
double half_chord(double x, double r) { return std::sqrt(std::max(0.0, (r - x) * (r + x))); }

// Primitive of sqrt(r^2 - x^2) on [-r, r].
double half_chord_primitive(double x, double r) {
  const double xc = std::clamp(x, -r, r);
  return 0.5 * (xc * half_chord(xc, r) + r * r * std::asin(xc / r));
}

// The same for n arguments already clamped to [-r, r], at x[k * stride], into h[k * stride]: a disc's grid
// lines are evaluated together (reset() of ~5,000 discs per fluid step spent half its time in scalar asin).
void half_chord_primitives(const double* x, double* h, int n, int stride, double r) {
  int k = 0;
#ifdef LBMCORE_VECTOR_ASIN
  const __m512d vr = _mm512_set1_pd(r), vr2 = _mm512_set1_pd(r * r), half = _mm512_set1_pd(0.5);
  const __m512i idx = _mm512_mullo_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0), _mm512_set1_epi64(stride));
  for (; k < n; k += 8) {
    const __mmask8 lanes =
        n - k >= 8 ? 0xff : static_cast<__mmask8>((1u << (n - k)) - 1u);  // the tail masked
    const __m512d xv =
        _mm512_mask_i64gather_pd(_mm512_setzero_pd(), lanes, idx, x + static_cast<long>(k) * stride, 8);
    // (The zero-masking forms: GCC 12 warns about the undefined pass-through of the unmasked ones.)
    const __m512d s = _mm512_maskz_sqrt_pd(
        0xff, _mm512_maskz_max_pd(0xff, _mm512_setzero_pd(),
                                  _mm512_mul_pd(_mm512_sub_pd(vr, xv), _mm512_add_pd(vr, xv))));
    const __m512d a = _ZGVeN8v_asin(_mm512_div_pd(xv, vr));
    const __m512d hv = _mm512_mul_pd(half, _mm512_fmadd_pd(vr2, a, _mm512_mul_pd(xv, s)));
    _mm512_mask_i64scatter_pd(h + static_cast<long>(k) * stride, lanes, idx, hv, 8);
  }
#endif
  for (; k < n; ++k) h[k * stride] = half_chord_primitive(x[k * stride], r);
}

}  // namespace

double circle_rectangle_area(double cx, double cy, double r, double x0, double y0, double x1, double y1) {
  if (r <= 0.0) return 0.0;
  // Work in coordinates centred on the disc.
  const double a = std::max(x0 - cx, -r), b = std::min(x1 - cx, r);
  const double ylo = y0 - cy, yhi = y1 - cy;
  if (a >= b || ylo >= yhi || ylo >= r || yhi <= -r) return 0.0;
  // Integrand g(x) = max(0, min(yhi, h) - max(ylo, -h)), h = sqrt(r^2 - x^2). Between consecutive break
  // points the active branches of min/max are fixed, so g is one of: const, +-h + const, 2h, 0.
  double pts[6];
  int n = 0;
  pts[n++] = a;
  pts[n++] = b;
  for (const double y : {ylo, yhi}) {
    if (std::fabs(y) < r) {
      const double xb = half_chord(y, r);
      if (xb > a && xb < b) pts[n++] = xb;
      if (-xb > a && -xb < b) pts[n++] = -xb;
    }
  }
  // Insertion sort of at most 6 break points (std::sort trips a GCC 12 -Warray-bounds false positive here).
  for (int k = 1; k < n; ++k) {
    for (int m = k; m > 0 && pts[m - 1] > pts[m]; --m) std::swap(pts[m - 1], pts[m]);
  }
  double area = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const double u = pts[k], v = pts[k + 1];
    if (v <= u) continue;
    const double xm = 0.5 * (u + v);
    const double hm = half_chord(xm, r);
    const bool top_is_h = hm < yhi;      // min(yhi, h) = h
    const bool bottom_is_h = -hm > ylo;  // max(ylo, -h) = -h
    const double top_mid = top_is_h ? hm : yhi, bot_mid = bottom_is_h ? -hm : ylo;
    if (top_mid <= bot_mid) continue;  // the disc misses the strip here
    const double hint = half_chord_primitive(v, r) - half_chord_primitive(u, r);  // int h dx
    const double len = v - u;
    const double top = top_is_h ? hint : yhi * len;
    const double bottom = bottom_is_h ? -hint : ylo * len;
    area += top - bottom;
  }
  return std::max(0.0, area);
}

void DiscRaster::reset(double cx, double cy, double r) {
  cx_ = cx;
  cy_ = cy;
  r_ = std::max(0.0, r);
  r2_ = r_ * r_;
  quarter_ = 0.5 * (r2_ * M_PI_2);  // H(r) = pi r^2 / 4, rounded as half_chord_primitive(r, r) is
  i0_ = static_cast<int>(std::floor(cx - r_));
  i1_ = static_cast<int>(std::floor(cx + r_));
  j0_ = static_cast<int>(std::floor(cy - r_));
  j1_ = static_cast<int>(std::floor(cy + r_));
  if (r_ <= 0.0) {
    i1_ = i0_ - 1;
    j1_ = j0_ - 1;
    return;
  }
  columns_.resize(static_cast<std::size_t>(i1_ - i0_ + 2));
  rows_.resize(static_cast<std::size_t>(j1_ - j0_ + 2));
  for (int i = i0_; i <= i1_ + 1; ++i)
    columns_[static_cast<std::size_t>(i - i0_)].x = std::clamp(i - cx, -r_, r_);
  for (int j = j0_; j <= j1_ + 1; ++j) {
    const double y = std::clamp(j - cy, -r_, r_);
    rows_[static_cast<std::size_t>(j - j0_)].y = y;
    rows_[static_cast<std::size_t>(j - j0_)].xb = half_chord(y, r_);
  }
  static_assert(sizeof(Line) == 2 * sizeof(double) && sizeof(Crossing) == 3 * sizeof(double),
                "strides below");
  half_chord_primitives(&columns_[0].x, &columns_[0].h, static_cast<int>(columns_.size()), 2, r_);
  half_chord_primitives(&rows_[0].xb, &rows_[0].hb, static_cast<int>(rows_.size()), 3, r_);
}

std::vector<CellCoverage> disc_coverage(double cx, double cy, double r, int nx, int ny, bool periodic_x,
                                        bool periodic_y, double min_fraction) {
  std::vector<CellCoverage> out;
  if (r <= 0.0 || nx <= 0 || ny <= 0) return out;
  DiscRaster disc;
  disc.reset(cx, cy, r);
  for (int j = disc.j_begin(); j <= disc.j_end(); ++j) {
    int jj = j;
    if (periodic_y) {
      jj = ((j % ny) + ny) % ny;
    } else if (j < 0 || j >= ny) {
      continue;
    }
    disc.row(j, min_fraction, [&](int i, double fraction) {
      int ii = i;
      if (periodic_x) {
        ii = ((i % nx) + nx) % nx;
      } else if (i < 0 || i >= nx) {
        return;
      }
      out.push_back({ii, jj, fraction});
    });
  }
  return out;
}

}  // namespace runout::lbm
