// Schaefer-Turek 2D-1 (cylinder in a channel, Re = 20) with the interpolated bounce-back cylinder.
// Label validation; ~25 s on one core.
#include <gtest/gtest.h>

#include "schaefer_turek.hpp"

using namespace lbmtest;

TEST(SchaeferTurek, Re20DragLiftPressureDrop) {
  constexpr double kCd = 5.57953523384, kCl = 0.010618948146, kDp = 0.11752016697;
  // Lattice peak inflow 0.0375 (Ma = 0.065): the compressibility error of C_D scales as Ma^2 and was measured
  // at +2.0 % for u_max = 0.075 at 10 cells per diameter, so a lower velocity is needed for a 1 % test.
  const auto coarse = schaefer_turek_2d1(10, lbm::Operator::kTrt, true, 200000, 0.0375, 1e-5);
  const auto fine = schaefer_turek_2d1(20, lbm::Operator::kTrt, true, 200000, 0.0375, 1e-5);
  for (const auto* r : {&coarse, &fine}) {
    std::printf(
        "[schaefer-turek 2D-1 trt 3/16, %s] C_D %.5f (%+.2f%%), C_L %.5f (%+.1f%%), dp %.5f (%+.2f%%), %ld "
        "steps, %.1f s\n",
        r == &coarse ? "D = 10" : "D = 20", r->cd, 100 * (r->cd / kCd - 1), r->cl, 100 * (r->cl / kCl - 1),
        r->dp, 100 * (r->dp / kDp - 1), r->steps, r->seconds);
  }
  // Converging: the finer grid is closer for drag and lift.
  EXPECT_LT(std::fabs(fine.cd - kCd), std::fabs(coarse.cd - kCd));
  EXPECT_LT(std::fabs(fine.cl - kCl), std::fabs(coarse.cl - kCl));
  // Issue 4: C_D within 1 % at the finest grid; C_L inside the benchmark band; dp within 2 %.
  EXPECT_NEAR(fine.cd / kCd, 1.0, 0.01);
  EXPECT_GE(fine.cl, 0.0104);
  EXPECT_LE(fine.cl, 0.0110);
  EXPECT_NEAR(fine.dp / kDp, 1.0, 0.02);
}
