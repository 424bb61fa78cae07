// Exact overlap area of a circle with axis-aligned rectangles, and the solid fraction of a disc on the grid.
#pragma once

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
/// the exact covered fraction. With periodic_x / periodic_y the disc wraps around; otherwise parts outside
/// the grid are dropped. Cells with fraction below min_fraction (default 1e-14) are omitted.
std::vector<CellCoverage> disc_coverage(double cx, double cy, double r, int nx, int ny,
                                        bool periodic_x = false, bool periodic_y = false,
                                        double min_fraction = 1e-14);

}  // namespace runout::lbm
