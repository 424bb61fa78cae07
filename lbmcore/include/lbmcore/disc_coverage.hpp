// Exact overlap area of a circle with axis-aligned rectangles, and the solid fraction of a disc on the grid.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace runout::lbm {

/// Area of the intersection of the disc |x - (cx, cy)| <= r with the rectangle [x0, x1] x [y0, y1].
/// Exact up to round-off: the chord length below/above the rectangle's edges is integrated piecewise between
/// the break points where the circle crosses y = y0 and y = y1, using the primitive
/// int sqrt(r^2 - x^2) dx = (x sqrt(r^2 - x^2) + r^2 asin(x / r)) / 2.
double circle_rectangle_area(double cx, double cy, double r, double x0, double y0, double x1, double y1);

struct CellCoverage {
  int i;
  int j;
  double fraction;  ///< covered area / cell area, in (0, 1]
};

/// Cells of an nx x ny grid (cell (i, j) = [i, i+1] x [j, j+1], lattice units) overlapped by the disc, with
/// the exact covered fraction (DiscRaster). With periodic_x / periodic_y the disc wraps around; otherwise
/// parts outside the grid are dropped. Cells with fraction below min_fraction (default 1e-14) are omitted.
std::vector<CellCoverage> disc_coverage(double cx, double cy, double r, int nx, int ny,
                                        bool periodic_x = false, bool periodic_y = false,
                                        double min_fraction = 1e-14);

/// One disc prepared for rasterisation row by row, the form the per-step PSM mapping uses.
///
/// The covered area of a cell is G(x1, y1) - G(x0, y1) - G(x1, y0) + G(x0, y0), with G(X, Y) the area of
/// the disc in the quadrant x <= X, y <= Y. In coordinates centred on the disc, with h(x) = sqrt(r^2 - x^2),
/// its primitive H(x) = (x h(x) + r^2 asin(x / r)) / 2 and x_b = sqrt(r^2 - Y^2) where the line y = Y
/// crosses the circle, G is piecewise in H(X) and H(x_b) (see corner_area). reset() evaluates H once per
/// vertical grid line and x_b, H(x_b) once per horizontal grid line the disc spans, so a cut cell costs a
/// few multiply-adds instead of the four asin of circle_rectangle_area; the two agree to round-off
/// (~1e-13 of a cell, asserted in test_disc_coverage). Cells with all four corners inside are 1 exactly.
class DiscRaster {
 public:
  void reset(double cx, double cy, double r);
  /// Bounding cells, unwrapped (may lie outside the grid).
  int i_begin() const { return i0_; }
  int i_end() const { return i1_; }  ///< inclusive
  int j_begin() const { return j0_; }
  int j_end() const { return j1_; }  ///< inclusive
  /// Calls emit(i, fraction) for every cell of row j (unwrapped, j_begin() <= j <= j_end()) the disc
  /// overlaps by more than min_fraction, in increasing i (unwrapped).
  template <class Emit>
  void row(int j, double min_fraction, Emit&& emit) const;

 private:
  struct Line {
    double x;  // clamped to [-r, r], centred
    double h;  // H(x)
  };
  struct Crossing {
    double y;   // clamped to [-r, r], centred
    double xb;  // sqrt(r^2 - y^2)
    double hb;  // H(xb)
  };
  double corner_area(const Line& x, const Crossing& y) const;

  double cx_ = 0.0, cy_ = 0.0, r_ = 0.0, r2_ = 0.0, quarter_ = 0.0;  // quarter_ = H(r) = pi r^2 / 4
  int i0_ = 0, i1_ = -1, j0_ = 0, j1_ = -1;
  std::vector<Line> columns_;   // vertical lines x = i0 .. i1 + 1
  std::vector<Crossing> rows_;  // horizontal lines y = j0 .. j1 + 1
};

// G(X, Y) for one vertical and one horizontal line (centred coordinates, both clamped to [-r, r]):
//   Y >= 0: the integrand over x is 2h where |x| > x_b and Y + h where |x| <= x_b;
//   Y < 0:  it is Y + h where |x| < x_b and 0 elsewhere; H is odd and H(-r) = -quarter_.
inline double DiscRaster::corner_area(const Line& x, const Crossing& y) const {
  const double X = x.x, HX = x.h, Y = y.y, xb = y.xb, hb = y.hb;
  if (Y >= 0.0) {
    if (X <= -xb) return 2.0 * (HX + quarter_);
    const double left = 2.0 * (quarter_ - hb);  // int_{-r}^{-xb} 2h
    if (X <= xb) return left + Y * (X + xb) + (HX + hb);
    return left + 2.0 * Y * xb + 2.0 * HX;
  }
  if (X <= -xb) return 0.0;
  if (X <= xb) return Y * (X + xb) + (HX + hb);
  return 2.0 * (Y * xb + hb);
}

template <class Emit>
void DiscRaster::row(int j, double min_fraction, Emit&& emit) const {
  const double dy0 = j - cy_, dy1 = j + 1.0 - cy_;
  const double fy = std::max(dy0 * dy0, dy1 * dy1);
  const double ny = dy0 > 0 ? dy0 : (dy1 < 0 ? dy1 : 0.0);
  if (ny * ny >= r2_) return;
  const Crossing& lo = rows_[static_cast<std::size_t>(j - j0_)];
  const Crossing& hi = rows_[static_cast<std::size_t>(j + 1 - j0_)];
  // Only the columns the disc reaches in this row (|x - cx| < w at the row's nearest y); the test below
  // still decides every cell, the range only skips cells it would reject.
  const double w = std::sqrt(r2_ - ny * ny);
  const int ia = std::max(i0_, static_cast<int>(std::floor(cx_ - w)));
  const int ib = std::min(i1_, static_cast<int>(std::floor(cx_ + w)));
  // Cells wholly inside: |x - cx| <= wf over the row's farther edge. Their run is emitted without the
  // per-cell test (the test agrees on every cell but possibly one at each end, where the area is 1 to
  // round-off either way).
  int fa = ib + 1, fb = ib;  // empty unless the row has an interior
  if (fy < r2_) {
    const double wf = std::sqrt(r2_ - fy);
    fa = std::max(ia, static_cast<int>(std::ceil(cx_ - wf)));
    fb = std::min(ib, static_cast<int>(std::floor(cx_ + wf)) - 1);
    if (fb < fa) fa = ib + 1, fb = ib;
  }
  const auto cut = [&](int i) {
    // Nearest point of the cell farther than r -> not covered; else the exact area.
    const double dx0 = i - cx_, dx1 = i + 1.0 - cx_;
    const double nx = dx0 > 0 ? dx0 : (dx1 < 0 ? dx1 : 0.0);
    if (nx * nx + ny * ny >= r2_) return;
    const double fx = std::max(dx0 * dx0, dx1 * dx1);
    if (fx + fy <= r2_) {
      emit(i, 1.0);
      return;
    }
    const Line& a = columns_[static_cast<std::size_t>(i - i0_)];
    const Line& b = columns_[static_cast<std::size_t>(i + 1 - i0_)];
    const double area = (corner_area(b, hi) - corner_area(a, hi)) - (corner_area(b, lo) - corner_area(a, lo));
    if (area > min_fraction) emit(i, std::min(1.0, area));
  };
  for (int i = ia; i < std::min(fa, ib + 1); ++i) cut(i);
  for (int i = fa; i <= fb; ++i) emit(i, 1.0);
  for (int i = std::max(ia, fb + 1); i <= ib; ++i) cut(i);
}

}  // namespace runout::lbm
