// Unit tests of the single-cell collision operators (label quick).
#include <gtest/gtest.h>

#include <random>

#include "lbmcore/collision.hpp"

namespace lbm = runout::lbm;
using namespace runout::lbm::d2q9;

namespace {

// A non-equilibrium cell state: equilibrium plus a random perturbation of a few per cent.
std::array<double, kQ> random_cell(unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> d(-0.02, 0.02);
  std::array<double, kQ> f;
  for (int q = 0; q < kQ; ++q) f[q] = equilibrium(q, 1.03, 0.05, -0.03) + d(gen) * kW[q];
  return f;
}

template <class Op>
void expect_conserves(const Op& op, double fx, double fy) {
  auto f = random_cell(7);
  double rho0 = 0, jx0 = 0, jy0 = 0;
  for (int q = 0; q < kQ; ++q) rho0 += f[q], jx0 += kCx[q] * f[q], jy0 += kCy[q] * f[q];
  op(f.data(), fx, fy);
  double rho = 0, jx = 0, jy = 0;
  for (int q = 0; q < kQ; ++q) rho += f[q], jx += kCx[q] * f[q], jy += kCy[q] * f[q];
  EXPECT_NEAR(rho, rho0, 1e-15);
  // Guo forcing adds exactly F to the momentum per step.
  EXPECT_NEAR(jx - jx0, fx, 1e-15);
  EXPECT_NEAR(jy - jy0, fy, 1e-15);
}

}  // namespace

TEST(Equilibrium, MomentsUpToSecondOrder) {
  const double rho = 1.1, ux = 0.07, uy = -0.04;
  double m0 = 0, mx = 0, my = 0, pxx = 0, pxy = 0, pyy = 0;
  for (int q = 0; q < kQ; ++q) {
    const double f = equilibrium(q, rho, ux, uy);
    m0 += f;
    mx += f * kCx[q];
    my += f * kCy[q];
    pxx += f * kCx[q] * kCx[q];
    pxy += f * kCx[q] * kCy[q];
    pyy += f * kCy[q] * kCy[q];
  }
  EXPECT_NEAR(m0, rho, 1e-15);
  EXPECT_NEAR(mx, rho * ux, 1e-15);
  EXPECT_NEAR(my, rho * uy, 1e-15);
  EXPECT_NEAR(pxx, rho * (kCs2 + ux * ux), 1e-15);
  EXPECT_NEAR(pxy, rho * ux * uy, 1e-15);
  EXPECT_NEAR(pyy, rho * (kCs2 + uy * uy), 1e-15);
}

TEST(Collision, AllOperatorsConserveMassAndAddForce) {
  lbm::MrtRates r;
  expect_conserves(lbm::BgkCollision<false>{0.7, 0.0}, 1e-4, -2e-4);
  expect_conserves(lbm::BgkCollision<true>{0.51, 0.2}, 1e-4, -2e-4);
  expect_conserves(lbm::TrtCollision<false>{0.7, 0.25, 0.0}, 1e-4, -2e-4);
  expect_conserves(lbm::TrtCollision<true>{0.504, 3.0 / 16.0, 0.1}, 1e-4, -2e-4);
  expect_conserves(lbm::MrtCollision<false>{0.504, r, 0.0}, 1e-4, -2e-4);
  expect_conserves(lbm::MrtCollision<true>{0.504, r, 0.1}, 1e-4, -2e-4);
}

TEST(Collision, MrtWithAllRatesOneOverTauIsBgk) {
  const double tau = 0.73;
  lbm::MrtRates r{1.0 / tau, 1.0 / tau, 1.0 / tau};
  auto a = random_cell(3), b = a;
  lbm::MrtCollision<false>{tau, r, 0.0}(a.data(), 2e-5, 1e-5);
  lbm::BgkCollision<false>{tau, 0.0}(b.data(), 2e-5, 1e-5);
  for (int q = 0; q < kQ; ++q) EXPECT_NEAR(a[q], b[q], 1e-15) << "q = " << q;
}

TEST(Collision, TrtWithEqualRatesIsBgk) {
  // omega- = omega+ when Lambda = (tau - 1/2)^2.
  const double tau = 0.9;
  auto a = random_cell(5), b = a;
  lbm::TrtCollision<false>{tau, (tau - 0.5) * (tau - 0.5), 0.0}(a.data(), 1e-5, 3e-5);
  lbm::BgkCollision<false>{tau, 0.0}(b.data(), 1e-5, 3e-5);
  for (int q = 0; q < kQ; ++q) EXPECT_NEAR(a[q], b[q], 1e-15) << "q = " << q;
}

TEST(Collision, SmagorinskyRaisesTauOnlyWithStress) {
  double feq[kQ];
  equilibrium(1.0, 0.05, 0.02, feq);
  EXPECT_DOUBLE_EQ(lbm::smagorinsky_tau(feq, feq, 1.0, 0.504, 0.1), 0.504);
  auto f = random_cell(11);
  equilibrium(1.03, 0.05, -0.03, feq);
  const double t = lbm::smagorinsky_tau(f.data(), feq, 1.03, 0.504, 0.1);
  EXPECT_GT(t, 0.504);
  EXPECT_DOUBLE_EQ(lbm::smagorinsky_tau(f.data(), feq, 1.03, 0.504, 0.0), 0.504);
  // Les with C = 0 is the plain operator.
  auto a = random_cell(13), b = a;
  lbm::MrtCollision<true>{0.6, lbm::MrtRates{}, 0.0}(a.data(), 0.0, 1e-5);
  lbm::MrtCollision<false>{0.6, lbm::MrtRates{}, 0.0}(b.data(), 0.0, 1e-5);
  for (int q = 0; q < kQ; ++q) EXPECT_DOUBLE_EQ(a[q], b[q]);
}

TEST(Collision, EquilibriumIsFixedPointWithoutForce) {
  double f[kQ], g[kQ];
  equilibrium(0.98, -0.03, 0.06, f);
  for (int q = 0; q < kQ; ++q) g[q] = f[q];
  lbm::MrtCollision<true>{0.55, lbm::MrtRates{}, 0.1}(g, 0.0, 0.0);
  for (int q = 0; q < kQ; ++q) EXPECT_NEAR(g[q], f[q], 1e-15);
}

TEST(Collision, UnforcedPathEqualsForcedPathWithZeroForce) {
  // The kernels take collide<false> when no force is set anywhere; it must be the same operator. For MRT+LES
  // this also checks that Pi^neq from the moments equals the velocity-space Pi^neq of smagorinsky_tau.
  auto check = [](const auto& op) {
    auto a = random_cell(17), b = a;
    op.template collide<false>(a.data(), 0.0, 0.0);
    op.template collide<true>(b.data(), 0.0, 0.0);
    for (int q = 0; q < kQ; ++q) EXPECT_NEAR(a[q], b[q], 1e-15) << "q = " << q;
  };
  check(lbm::BgkCollision<true>{0.51, 0.15});
  check(lbm::TrtCollision<true>{0.51, 0.25, 0.15});
  check(lbm::MrtCollision<false>{0.504, lbm::MrtRates{}, 0.15});
  check(lbm::MrtCollision<true>{0.504, lbm::MrtRates{}, 0.15});
  // MRT+LES with all rates 1/tau_eff would be BGK+LES: compare the effective tau through the shear moment by
  // running both with the same non-equilibrium state and a large constant, where LES dominates.
  auto a = random_cell(19), b = a;
  const double tau = 0.6, c = 0.3;
  double feq[kQ];
  const auto m = lbm::cell_moments(a.data(), 0.0, 0.0);
  equilibrium(m.rho, m.ux, m.uy, feq);
  const double t = lbm::smagorinsky_tau(a.data(), feq, m.rho, tau, c);
  lbm::MrtCollision<true>{tau, lbm::MrtRates{1.0 / t, 1.0 / t, 1.0 / t}, c}(a.data(), 0.0, 0.0);
  lbm::BgkCollision<false>{t, 0.0}(b.data(), 0.0, 0.0);
  for (int q = 0; q < kQ; ++q) EXPECT_NEAR(a[q], b[q], 1e-14) << "q = " << q;
}

TEST(Collision, VectorPairEqualsVectorLaneForLane) {
  // The single-precision bulk kernel collides 16 cells as one simd::VecD2 and must give exactly what 8-cell
  // simd::VecD vectors give (the same operations and FMA contractions lane for lane): f32 results are
  // bit-identical whichever loop a cell falls in.
  auto check = [](const auto& op, bool force) {
    std::mt19937 gen(23);
    std::uniform_real_distribution<double> d(-0.05, 0.05);
    for (int trial = 0; trial < 200; ++trial) {
      lbm::simd::VecD f[kQ], fx, fy;
      lbm::simd::VecD2 g[kQ], gx, gy;
      for (int l = 0; l < 2 * lbm::simd::kLanes; ++l) {
        const auto cell = random_cell(static_cast<unsigned>(trial * 16 + l));
        const double ax = 1e-4 * d(gen), ay = 1e-4 * d(gen);
        for (int q = 0; q < kQ; ++q) g[q][l] = cell[q] * (1.0 + d(gen));
        gx[l] = ax, gy[l] = ay;
      }
      for (int half = 0; half < 2; ++half) {
        for (int l = 0; l < lbm::simd::kLanes; ++l) {
          for (int q = 0; q < kQ; ++q) f[q][l] = g[q][half * lbm::simd::kLanes + l];
          fx[l] = gx[half * lbm::simd::kLanes + l], fy[l] = gy[half * lbm::simd::kLanes + l];
        }
        lbm::simd::VecD2 h[kQ];
        for (int q = 0; q < kQ; ++q) h[q] = g[q];
        if (force) {
          op.template collide<true>(f, fx, fy);
          op.template collide<true>(h, gx, gy);
        } else {
          op.template collide<false>(f, fx, fy);
          op.template collide<false>(h, gx, gy);
        }
        for (int q = 0; q < kQ; ++q) {
          for (int l = 0; l < lbm::simd::kLanes; ++l) {
            ASSERT_EQ(f[q][l], h[q][half * lbm::simd::kLanes + l]) << "q = " << q << ", lane " << l;
          }
        }
      }
    }
  };
  for (const bool force : {false, true}) {
    check(lbm::BgkCollision<false>{0.51, 0.15}, force);
    check(lbm::BgkCollision<true>{0.51, 0.15}, force);
    check(lbm::TrtCollision<false>{0.51, 0.25, 0.15}, force);
    check(lbm::TrtCollision<true>{0.51, 0.25, 0.15}, force);
    check(lbm::MrtCollision<false>{0.504, lbm::MrtRates{}, 0.15}, force);
    check(lbm::MrtCollision<true>{0.504, lbm::MrtRates{}, 0.15}, force);
  }
}
