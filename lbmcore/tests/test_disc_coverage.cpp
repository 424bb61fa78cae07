// Exact circle-rectangle overlap and the solid fraction of a disc on the grid (label quick).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "lbmcore/disc_coverage.hpp"

namespace lbm = runout::lbm;

TEST(CircleRectangleArea, HandComputedCases) {
  const double r = 1.3;
  const double pi = M_PI;
  // Rectangle containing the disc: the full disc.
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, r, -2, -2, 2, 2), pi * r * r, 1e-14);
  // Quadrant and half disc.
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, r, 0, 0, 5, 5), pi * r * r / 4, 1e-14);
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, r, -5, 0, 5, 5), pi * r * r / 2, 1e-14);
  // Circular segment x >= a: r^2 acos(a/r) - a sqrt(r^2 - a^2).
  const double a = 0.4;
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, r, a, -5, 5, 5),
              r * r * std::acos(a / r) - a * std::sqrt(r * r - a * a), 1e-14);
  // Square well inside the disc.
  EXPECT_NEAR(lbm::circle_rectangle_area(10, 20, 2.0, 9.5, 19.5, 10.5, 20.5), 1.0, 1e-15);
  // Disjoint, and touching only at a point.
  EXPECT_EQ(lbm::circle_rectangle_area(0, 0, 1, 2, 2, 3, 3), 0.0);
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, 1, 1, -1, 2, 1), 0.0, 1e-15);
  // Unit cell [0,1]^2 with a unit circle at the origin: quarter disc pi/4.
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, 1, 0, 0, 1, 1), pi / 4, 1e-15);
  // Corner cut: circle radius 1 at origin, cell [0.5,1.5]x[0.5,1.5]:
  // integral_{0.5}^{sqrt(0.75)} (sqrt(1-x^2) - 0.5) dx, written with the primitive.
  const auto prim = [](double x) { return 0.5 * (x * std::sqrt(1 - x * x) + std::asin(x)); };
  const double xb = std::sqrt(0.75);
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, 1, 0.5, 0.5, 1.5, 1.5),
              prim(xb) - prim(0.5) - 0.5 * (xb - 0.5), 1e-15);
  // A horizontal strip -0.1 <= y <= 0.2 through the centre: 2 int sqrt(r^2 - y^2) dy over the strip.
  const auto prim_r = [r](double y) {
    return 0.5 * (y * std::sqrt(r * r - y * y) + r * r * std::asin(y / r));
  };
  EXPECT_NEAR(lbm::circle_rectangle_area(0, 0, r, -5, -0.1, 5, 0.2), 2 * (prim_r(0.2) - prim_r(-0.1)), 1e-14);
}

TEST(DiscCoverage, SumOverCellsIsDiscArea) {
  for (const double r : {0.3, 0.8, 2.5, 4.0 * 0.8, 7.3}) {
    const auto cells = lbm::disc_coverage(20.37, 15.81, r, 64, 64);
    double sum = 0;
    for (const auto& c : cells) {
      EXPECT_GT(c.fraction, 0.0);
      EXPECT_LE(c.fraction, 1.0);
      sum += c.fraction;
    }
    EXPECT_NEAR(sum / (M_PI * r * r), 1.0, 1e-12) << "r = " << r;  // required: < 1e-3
  }
}

TEST(DiscCoverage, PeriodicWrapKeepsArea) {
  const double r = 3.2;
  double sum = 0;
  for (const auto& c : lbm::disc_coverage(0.7, 31.1, r, 32, 32, true, true)) {
    EXPECT_GE(c.i, 0);
    EXPECT_LT(c.i, 32);
    EXPECT_GE(c.j, 0);
    EXPECT_LT(c.j, 32);
    sum += c.fraction;
  }
  EXPECT_NEAR(sum, M_PI * r * r, 1e-11);
  // Without periodicity the parts outside the grid are dropped.
  double clipped = 0;
  for (const auto& c : lbm::disc_coverage(0.0, 10.0, r, 32, 32)) clipped += c.fraction;
  EXPECT_NEAR(clipped, 0.5 * M_PI * r * r, 1e-11);
}

TEST(DiscCoverage, RasterAgreesWithCircleRectangleAreaCellByCell) {
  // The per-step mapping uses the corner-area form (DiscRaster); it must give circle_rectangle_area's
  // fractions to round-off, for every cell of the bounding box (no cell missed or invented), over random
  // centres and the radii of the paper's grains on its grid (4-7.2 cells) and beyond.
  std::uint64_t state = 12345;
  const auto uniform = [&state]() {  // splitmix64 -> [0, 1)
    state += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  double worst = 0.0, worst_sum = 0.0;
  for (int trial = 0; trial < 400; ++trial) {
    const double r = trial < 4 ? 0.3 + trial : 0.2 + 12.0 * uniform();
    const double cx = 20.0 + uniform(), cy = 20.0 + uniform();
    const auto cells = lbm::disc_coverage(cx, cy, r, 64, 64);
    // The sum checks what the cell-by-cell comparison cannot (both forms share the chord h = sqrt(r^2 -
    // x^2)): written as r * r - x * x it cancelled at the disc's extreme points and left ~1e-7 of area there.
    double sum = 0.0;
    for (const auto& c : cells) sum += c.fraction;
    worst_sum = std::max(worst_sum, std::fabs(sum / (M_PI * r * r) - 1.0));
    std::size_t k = 0;
    for (int j = 0; j < 64; ++j) {
      for (int i = 0; i < 64; ++i) {
        const double exact = lbm::circle_rectangle_area(cx, cy, r, i, j, i + 1.0, j + 1.0);
        double got = 0.0;
        if (k < cells.size() && cells[k].i == i && cells[k].j == j) got = cells[k++].fraction;
        worst = std::max(worst, std::fabs(got - exact));
      }
    }
    EXPECT_EQ(k, cells.size()) << "cells not in row-major order or outside the grid, r = " << r;
  }
  std::printf(
      "[disc raster] largest |fraction - circle_rectangle_area| over 400 discs: %.2e; largest "
      "|sum / (pi r^2) - 1|: %.2e\n",
      worst, worst_sum);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_sum, 1e-12);
}
