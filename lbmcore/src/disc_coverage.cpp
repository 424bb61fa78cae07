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

std::vector<CellCoverage> disc_coverage(double cx, double cy, double r, int nx, int ny, bool periodic_x,
                                        bool periodic_y, double min_fraction) {
  std::vector<CellCoverage> out;
  if (r <= 0.0 || nx <= 0 || ny <= 0) return out;
  const int i0 = static_cast<int>(std::floor(cx - r)), i1 = static_cast<int>(std::floor(cx + r));
  const int j0 = static_cast<int>(std::floor(cy - r)), j1 = static_cast<int>(std::floor(cy + r));
  out.reserve(static_cast<std::size_t>((i1 - i0 + 1) * (j1 - j0 + 1)));
  for (int j = j0; j <= j1; ++j) {
    int jj = j;
    if (periodic_y) {
      jj = ((j % ny) + ny) % ny;
    } else if (j < 0 || j >= ny) {
      continue;
    }
    for (int i = i0; i <= i1; ++i) {
      int ii = i;
      if (periodic_x) {
        ii = ((i % nx) + nx) % nx;
      } else if (i < 0 || i >= nx) {
        continue;
      }
      // Shortcuts (most cells of a disc): all four corners inside -> fully covered; nearest point of the cell
      // farther than r -> not covered. Only the cells cut by the circle need the exact area.
      const double dx0 = i - cx, dx1 = i + 1.0 - cx, dy0 = j - cy, dy1 = j + 1.0 - cy;
      const double fx = std::max(dx0 * dx0, dx1 * dx1), fy = std::max(dy0 * dy0, dy1 * dy1);
      const double nx_ = dx0 > 0 ? dx0 : (dx1 < 0 ? dx1 : 0.0), ny_ = dy0 > 0 ? dy0 : (dy1 < 0 ? dy1 : 0.0);
      const double r2 = r * r;
      double frac;
      if (fx + fy <= r2) {
        frac = 1.0;
      } else if (nx_ * nx_ + ny_ * ny_ >= r2) {
        continue;
      } else {
        frac = circle_rectangle_area(cx, cy, r, i, j, i + 1.0, j + 1.0);
      }
      if (frac > min_fraction) out.push_back({ii, jj, std::min(1.0, frac)});
    }
  }
  return out;
}

}  // namespace runout::lbm
