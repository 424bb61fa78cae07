#include "lbmcore/disc_coverage.hpp"

#include <algorithm>
#include <cmath>

namespace runout::lbm {
namespace {

// Primitive of sqrt(r^2 - x^2) on [-r, r].
double half_chord_primitive(double x, double r) {
  const double xc = std::clamp(x, -r, r);
  return 0.5 * (xc * std::sqrt(std::max(0.0, r * r - xc * xc)) + r * r * std::asin(xc / r));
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
      const double xb = std::sqrt(r * r - y * y);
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
    const double hm = std::sqrt(std::max(0.0, r * r - xm * xm));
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
  quarter_ = half_chord_primitive(r_, r_);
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
  for (int i = i0_; i <= i1_ + 1; ++i) {
    const double x = std::clamp(i - cx, -r_, r_);
    columns_[static_cast<std::size_t>(i - i0_)] = {x, half_chord_primitive(x, r_)};
  }
  for (int j = j0_; j <= j1_ + 1; ++j) {
    const double y = std::clamp(j - cy, -r_, r_);
    const double xb = std::sqrt(std::max(0.0, r2_ - y * y));
    rows_[static_cast<std::size_t>(j - j0_)] = {y, xb, half_chord_primitive(xb, r_)};
  }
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
