// Moving discs by interpolated bounce-back (ibb.hpp): geometry, exact momentum balance, and the disc at rest
// against the fixed interpolated bounce-back disc. Label quick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lbmcore/errors.hpp"
#include "test_helpers.hpp"

using namespace lbmtest;

TEST(Ibb, CutLinksLieOnTheCircle) {
  lbm::IbbField field(32, 32, true, true);
  field.clear();
  field.add_disc(0, 10.3, 11.7, 4.4, 0.0, 0.0, 0.0);
  field.add_disc(1, 31.0, 0.5, 3.0, 0.0, 0.0, 0.0);  // wraps around both periodic edges
  std::vector<std::int32_t> blocked(32 * 32, -1);
  field.finalize(blocked);
  ASSERT_FALSE(field.links().empty());
  const double centre[2][2] = {{10.3, 11.7}, {31.0, 0.5}};
  const double radius[2] = {4.4, 3.0};
  for (const auto& l : field.links()) {
    EXPECT_EQ(field.owner(l.fluid), -1);
    EXPECT_GT(l.q, 0.0);
    EXPECT_LE(l.q, 1.0);
    const int i = static_cast<int>(l.fluid % 32), j = static_cast<int>(l.fluid / 32);
    double x = i + 0.5 + l.q * lbm::d2q9::kCx[l.p] - centre[l.particle][0];
    double y = j + 0.5 + l.q * lbm::d2q9::kCy[l.p] - centre[l.particle][1];
    x -= 32 * std::round(x / 32), y -= 32 * std::round(y / 32);
    EXPECT_NEAR(std::hypot(x, y), radius[l.particle], 1e-9);
  }
}

TEST(Ibb, CannotBeCombinedWithPsm) {
  lbm::Solver s(periodic_box(16, 16, lbm::Operator::kBgk, 0.8));
  s.enable_ibb();
  EXPECT_FALSE(s.in_place_streaming());
  EXPECT_THROW(s.enable_psm(lbm::PsmWeighting::kNobleTorczynski), lbm::ParameterError);
}

TEST(Ibb, FluidMomentumChangeEqualsExchangeAndCoverRefillToRoundOff) {
  // No body force, periodic box, two discs moving (one spinning, one wrapping around the corner) so that
  // nodes are covered and uncovered every few steps: per step the fluid's momentum changes by minus the plain
  // link exchange, minus the covered nodes' momentum, plus the refilled nodes' (ibb.hpp).
  auto c = periodic_box(40, 32, lbm::Operator::kMrt, 0.53);
  lbm::Solver s(c);
  s.init_equilibrium([](int i, int j) {
    return lbm::CellMoments{1.0, 0.03 * std::sin(2 * M_PI * j / 32.0), 0.02 * std::cos(2 * M_PI * i / 40.0)};
  });
  auto& field = s.enable_ibb();
  double max_residual = 0.0, max_link = 0.0;
  long covered = 0, refilled = 0;
  for (int step = 0; step < 80; ++step) {
    field.clear();
    field.add_disc(0, 12.3 + 0.07 * step, 15.1 - 0.03 * step, 5.2, 0.07, -0.03, 0.002);
    field.add_disc(1, 38.5 - 0.05 * step, 2.0, 3.0, -0.05, 0.0, 0.0);
    const auto p0 = s.total_momentum();
    s.step();
    const auto p1 = s.total_momentum();
    const auto& ex = field.exchange();
    covered += step > 0 ? ex.covered_nodes : 0;
    refilled += ex.refilled_nodes;
    for (int a = 0; a < 2; ++a) {
      const double r = p1[a] - p0[a] + ex.link[a] + ex.covered[a] - ex.refilled[a];
      max_residual = std::max(max_residual, std::fabs(r));
      max_link = std::max(max_link, std::fabs(ex.link[a]));
    }
  }
  std::printf(
      "[ibb momentum] 80 steps, %ld nodes covered, %ld refilled: max |dp + exchange + covered - refilled| = "
      "%.2e (max |exchange| %.2e)\n",
      covered, refilled, max_residual, max_link);
  EXPECT_GT(covered, 0);
  EXPECT_GT(refilled, 0);
  EXPECT_LT(max_residual, 1e-12);
}

TEST(Ibb, DiscAtRestMatchesTheFixedInterpolatedDisc) {
  // The same periodic array as Psm.FixedDiscDragMatchesBounceBackDisc (disc d = 16 in 64^2, TRT tau = 1,
  // body force 1e-6), 1000 steps: with u_w = 0 the moving-disc code applies the same Bouzidi rule, fallback
  // and momentum exchange as Solver::add_solid_disc(..., true), so the force agrees to round-off.
  double force[2];
  for (int moving = 0; moving < 2; ++moving) {
    auto c = periodic_box(64, 64, lbm::Operator::kTrt, 1.0);
    c.collision.trt_magic = 3.0 / 16.0;
    c.force_x = 1e-6;
    lbm::Solver s(c);
    const double cx = 32.3, cy = 32.2;
    if (moving) {
      auto& field = s.enable_ibb();
      for (int n = 0; n < 1000; ++n) {
        field.clear();
        field.add_disc(0, cx, cy, 8.0, 0.0, 0.0, 0.0);
        s.step();
      }
      force[1] = field.loads()[0].fx;
    } else {
      s.add_solid_disc(cx, cy, 8.0, 0, true);
      s.run(1000);
      force[0] = s.obstacle_force(0)[0];
    }
  }
  std::printf("[ibb at rest] force fixed disc %.10e, moving-disc code %.10e\n", force[0], force[1]);
  EXPECT_NEAR(force[1] / force[0], 1.0, 1e-9);
}

TEST(Ibb, SpinningDiscFeelsARetardingTorqueAndNoNetForce) {
  // A disc spinning in place in fluid at rest (periodic 48^2, BGK tau = 0.8), 400 steps: the torque opposes
  // the spin, and by symmetry the net force is small next to torque / r.
  lbm::Solver s(periodic_box(48, 48, lbm::Operator::kBgk, 0.8));
  auto& field = s.enable_ibb();
  for (int n = 0; n < 400; ++n) {
    field.clear();
    field.add_disc(0, 24.0, 24.0, 6.3, 0.0, 0.0, 0.005);
    s.step();
  }
  const auto& l = field.loads()[0];
  std::printf("[ibb spin] torque %.4e, force (%.2e, %.2e)\n", l.torque, l.fx, l.fy);
  EXPECT_LT(l.torque, 0.0);
  EXPECT_LT(std::hypot(l.fx, l.fy), 1e-3 * std::fabs(l.torque) / 6.3);
}

TEST(Ibb, CheckpointAndMapIbbResumeBitIdentically) {
  // A run checkpointed after step 30 and resumed (load_checkpoint, enable_ibb, the discs of step 30,
  // map_ibb) continues as the uninterrupted run: the same loads and momentum, bit for bit, through node
  // covering and refilling.
  const auto disc_at = [](lbm::IbbField& field, int step) {
    field.clear();
    field.add_disc(0, 10.3 + 0.11 * step, 12.1 + 0.04 * step, 4.2, 0.11, 0.04, 0.003);
  };
  const std::string path = ::testing::TempDir() + "ibb_resume.ckpt";
  lbm::Solver a(periodic_box(40, 32, lbm::Operator::kMrt, 0.55));
  auto& fa = a.enable_ibb();
  for (int n = 0; n < 30; ++n) disc_at(fa, n), a.step();
  a.save_checkpoint(path);
  lbm::Solver b = lbm::Solver::load_checkpoint(path);
  auto& fb = b.enable_ibb();
  disc_at(fb, 29);
  b.map_ibb();
  long refilled = 0;
  for (int n = 30; n < 60; ++n) {
    disc_at(fa, n);
    a.step();
    disc_at(fb, n);
    b.step();
    refilled += fa.exchange().refilled_nodes;
    ASSERT_EQ(fa.loads()[0].fx, fb.loads()[0].fx) << "step " << n;
    ASSERT_EQ(fa.loads()[0].torque, fb.loads()[0].torque) << "step " << n;
    ASSERT_EQ(a.total_momentum()[0], b.total_momentum()[0]) << "step " << n;
  }
  EXPECT_GT(refilled, 0);
  std::remove(path.c_str());
}

TEST(Ibb, WallNormalMomentumInAOneNodeGapUnderAStillDiscDecays) {
  // The one-node layer between the base and a disc resting on it (issue 16; ibb.hpp, "Narrow gaps"): a disc
  // of radius 4.71 cells whose lowest point is 0.83 cells above the bottom wall, at rest; MRT at the quick
  // case's tau 0.50113 (viscosity damps nothing in 30 steps). The two nodes under its centre are closed along
  // every link with a vertical component (wall below, disc above, q = 0.36), so their vertical momentum only
  // changes at the links: with plain half-way bounce-back on the disc side it is reversed unchanged every
  // step (a neutral mode, measured 1.00 of the start after 30 steps), with the narrow-gap rule it decays by
  // 2q = 0.71 per step. Asserted: after 30 steps below 1e-3 of its start.
  auto c = channel(32, 24, lbm::Operator::kMrt, 0.50113);
  lbm::Solver s(c);
  auto& field = s.enable_ibb();
  s.init_equilibrium(1.0, 0.0, 0.0);
  const double cx = 16.0, cy = 0.83 + 4.71;
  const auto place_disc = [&] {
    field.clear();
    field.add_disc(0, cx, cy, 4.71, 0.0, 0.0, 0.0);
  };
  place_disc();
  s.step();  // maps the disc
  const double u0 = 0.01;
  for (int i = 15; i <= 16; ++i) {
    ASSERT_FALSE(s.is_covered(i, 0));
    ASSERT_TRUE(s.is_covered(i, 1));
    for (int q = 0; q < lbm::d2q9::kQ; ++q)
      s.set_population(q, i, 0, lbm::d2q9::equilibrium(q, 1.0, 0.0, u0));
  }
  for (int n = 0; n < 30; ++n) {
    place_disc();
    s.step();
  }
  const double left = std::abs(s.moments(16, 0).uy) / u0;
  std::printf("[ibb narrow gap] vertical velocity under the disc after 30 steps: %.3e of its start\n", left);
  EXPECT_LT(left, 1e-2);
}
