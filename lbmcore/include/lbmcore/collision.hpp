// Collision operators for one cell: BGK, TRT, MRT, each optionally with Smagorinsky LES, all with Guo
// forcing. They are small value types applied in place to the 9 populations of a cell; the kernels in
// solver.cpp instantiate them as template parameters so that the per-cell code inlines and vectorises.
#pragma once

#include <array>
#include <cmath>

#include "lbmcore/config.hpp"
#include "lbmcore/d2q9.hpp"

namespace runout::lbm {

/// Density and velocity of a cell; u carries half the force (Guo et al. 2002, Eq. 19), which makes the
/// forcing second-order accurate.
struct CellMoments {
  double rho;
  double ux;
  double uy;
};

[[gnu::always_inline]] inline CellMoments cell_moments(const double* f, double fx, double fy) {
  using namespace d2q9;
  const double rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
  const double jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
  const double jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
  const double inv = 1.0 / rho;
  return {rho, (jx + 0.5 * fx) * inv, (jy + 0.5 * fy) * inv};
}

/// Smagorinsky effective relaxation time (Hou, Sterling, Chen & Doolen 1996, Eq. 13 with Delta = 1):
/// nu_t = (C Delta)^2 |S|, |S| = sqrt(2 S:S), S = -3 Pi^neq / (2 rho tau) (Chapman-Enskog, dt = 1); solving
/// (tau - 1/2)/3 = (tau0 - 1/2)/3 + nu_t for tau gives tau = (tau0 + sqrt(tau0^2 + 18 sqrt(2) C^2 |Pi^neq| /
/// rho)) / 2. Pi^neq = sum_q c_q c_q (f_q - f_q^eq) is local, so no finite differences are needed.
[[gnu::always_inline]] inline double smagorinsky_tau(const double* f, const double* feq, double rho,
                                                     double tau0, double c_smag) {
  using namespace d2q9;
  double pxx = 0.0, pyy = 0.0, pxy = 0.0;
#pragma GCC unroll 9
  for (int q = 1; q < kQ; ++q) {
    const double fn = f[q] - feq[q];
    pxx += kCx[q] * kCx[q] * fn;
    pyy += kCy[q] * kCy[q] * fn;
    pxy += kCx[q] * kCy[q] * fn;
  }
  const double pi_norm = std::sqrt(pxx * pxx + pyy * pyy + 2.0 * pxy * pxy);
  return 0.5 * (tau0 + std::sqrt(tau0 * tau0 + 18.0 * std::sqrt(2.0) * c_smag * c_smag * pi_norm / rho));
}

/// Single-relaxation-time BGK (Qian et al. 1992) with Guo forcing (Guo et al. 2002, Eq. 20).
template <bool kLes>
struct BgkCollision {
  double tau;
  double c_smag;

  [[gnu::always_inline]] inline void operator()(double* f, double fx, double fy) const {
    collide<true>(f, fx, fy);
  }

  template <bool kForce>
  [[gnu::always_inline]] inline void collide(double* f, double fx, double fy) const {
    using namespace d2q9;
    const CellMoments m = kForce ? cell_moments(f, fx, fy) : cell_moments(f, 0.0, 0.0);
    double feq[kQ], s[kQ];
    equilibrium(m.rho, m.ux, m.uy, feq);
    if constexpr (kForce) {
      guo_source(m.ux, m.uy, fx, fy, s);
    } else {
#pragma GCC unroll 9
      for (int q = 0; q < kQ; ++q) s[q] = 0.0;
    }
    const double t = kLes ? smagorinsky_tau(f, feq, m.rho, tau, c_smag) : tau;
    const double omega = 1.0 / t;
    const double fs = 1.0 - 0.5 * omega;
#pragma GCC unroll 9
    for (int q = 0; q < kQ; ++q) f[q] += -omega * (f[q] - feq[q]) + fs * s[q];
  }
};

/// Two-relaxation-time operator (Ginzburg, Verhaeghe & d'Humieres 2008, Commun. Comput. Phys. 3, 427):
/// symmetric parts relax with omega+ = 1/tau (viscosity), antisymmetric with omega- fixed by the magic
/// parameter Lambda = (1/omega+ - 1/2)(1/omega- - 1/2). Lambda = 3/16 puts half-way bounce-back walls exactly
/// at mid-link for the Poiseuille parabola; Lambda = 1/4 is the most stable choice.
/// The Guo source is split the same way and scaled by (1 - omega+-/2).
template <bool kLes>
struct TrtCollision {
  double tau;
  double magic;
  double c_smag;

  [[gnu::always_inline]] inline void operator()(double* f, double fx, double fy) const {
    collide<true>(f, fx, fy);
  }

  template <bool kForce>
  [[gnu::always_inline]] inline void collide(double* f, double fx, double fy) const {
    using namespace d2q9;
    const CellMoments m = kForce ? cell_moments(f, fx, fy) : cell_moments(f, 0.0, 0.0);
    double feq[kQ], s[kQ];
    equilibrium(m.rho, m.ux, m.uy, feq);
    if constexpr (kForce) {
      guo_source(m.ux, m.uy, fx, fy, s);
    } else {
#pragma GCC unroll 9
      for (int q = 0; q < kQ; ++q) s[q] = 0.0;
    }
    const double t = kLes ? smagorinsky_tau(f, feq, m.rho, tau, c_smag) : tau;
    const double wp = 1.0 / t;
    const double wm = 1.0 / (magic / (t - 0.5) + 0.5);
    const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
    double out[kQ];
    out[0] = f[0] - wp * (f[0] - feq[0]) + sp * s[0];
    // Pairs (q, opp(q)) with q in {1, 2, 5, 6}.
    constexpr int kPair[4][2] = {{1, 3}, {2, 4}, {5, 7}, {6, 8}};
#pragma GCC unroll 4
    for (const auto& p : kPair) {
      const int a = p[0], b = p[1];
      const double fp = 0.5 * (f[a] + f[b]), fm = 0.5 * (f[a] - f[b]);
      const double ep = 0.5 * (feq[a] + feq[b]), em = 0.5 * (feq[a] - feq[b]);
      const double spl = 0.5 * (s[a] + s[b]), smi = 0.5 * (s[a] - s[b]);
      const double dp = -wp * (fp - ep) + sp * spl;
      const double dm = -wm * (fm - em) + sm * smi;
      out[a] = f[a] + dp + dm;
      out[b] = f[b] + dp - dm;
    }
#pragma GCC unroll 9
    for (int q = 0; q < kQ; ++q) f[q] = out[q];
  }
};

/// Moment basis of Lallemand & Luo 2000 (Phys. Rev. E 61, 6546), Eq. (8): rows are
/// rho, e, eps, j_x, q_x, j_y, q_y, p_xx, p_xy for our direction numbering. Rows are orthogonal, so
/// M^-1 = M^T diag(1 / |row|^2).
inline constexpr int kMrtM[9][9] = {
    {1, 1, 1, 1, 1, 1, 1, 1, 1},    {-4, -1, -1, -1, -1, 2, 2, 2, 2}, {4, -2, -2, -2, -2, 1, 1, 1, 1},
    {0, 1, 0, -1, 0, 1, -1, -1, 1}, {0, -2, 0, 2, 0, 1, -1, -1, 1},   {0, 0, 1, 0, -1, 1, 1, -1, -1},
    {0, 0, -2, 0, 2, 1, 1, -1, -1}, {0, 1, -1, 1, -1, 0, 0, 0, 0},    {0, 0, 0, 0, 0, 1, -1, 1, -1}};
inline constexpr double kMrtNorm2[9] = {9, 36, 36, 6, 12, 6, 12, 4, 4};

/// Multiple-relaxation-time operator in the Lallemand & Luo 2000 basis with the rates of Du, Shi & Chen 2006
/// (Phys. Lett. A 359, 564) as used in the paper's code; Guo forcing in moment space,
/// m* = m - S (m - m^eq) + (I - S/2) M S_f (Guo & Shu 2013, Eq. 3.104), which for the conserved moments
/// reduces to adding F to j. Equilibrium moments (LL2000 Eq. 13 with alpha = 2, beta = -3): e = -2 rho + 3
/// rho u^2, eps = rho - 3 rho u^2, q = -rho u, p_xx = rho (ux^2 - uy^2), p_xy = rho ux uy.
template <bool kLes>
struct MrtCollision {
  double tau;
  MrtRates rates;
  double c_smag;

  [[gnu::always_inline]] inline void operator()(double* f, double fx, double fy) const {
    collide<true>(f, fx, fy);
  }

  /// kForce = false: the cell has no force (fx, fy ignored), which skips the Guo source (the paper's fluid
  /// carries no body force).
  template <bool kForce>
  [[gnu::always_inline]] inline void collide(double* f, double fx, double fy) const {
    using namespace d2q9;
    double m[9];
#pragma GCC unroll 9
    for (int k = 0; k < 9; ++k) {
      double a = 0.0;
#pragma GCC unroll 9
      for (int q = 0; q < kQ; ++q) a += kMrtM[k][q] * f[q];
      m[k] = a;
    }
    const double rho = m[0], inv = 1.0 / rho;
    const double ux = kForce ? (m[3] + 0.5 * fx) * inv : m[3] * inv;
    const double uy = kForce ? (m[5] + 0.5 * fy) * inv : m[5] * inv;
    const double usq = ux * ux + uy * uy;
    const double meq[9] = {
        rho,       -2.0 * rho + 3.0 * rho * usq, rho - 3.0 * rho * usq, rho * ux, -rho * ux, rho * uy,
        -rho * uy, rho * (ux * ux - uy * uy),    rho * ux * uy};
    double t = tau;
    if constexpr (kLes) {
      // Pi^neq from the moments (same quantity as smagorinsky_tau computes in velocity space):
      // trace = (e - e^eq)/3 since sum_q |c_q|^2 f_q = (e + 4 rho)/3; xx - yy = p_xx - p_xx^eq; xy = p_xy -
      // p_xy^eq.
      const double tr = (m[1] - meq[1]) / 3.0, d = m[7] - meq[7], xy = m[8] - meq[8];
      const double pi_norm = std::sqrt(0.5 * (tr * tr + d * d) + 2.0 * xy * xy);
      t = 0.5 * (tau + std::sqrt(tau * tau + 18.0 * std::sqrt(2.0) * c_smag * c_smag * pi_norm * inv));
    }
    const double s_nu = 1.0 / t;
    const double rate[9] = {0.0, rates.s_e, rates.s_eps, 0.0, rates.s_q, 0.0, rates.s_q, s_nu, s_nu};
    double dm[9];
#pragma GCC unroll 9
    for (int k = 0; k < 9; ++k) dm[k] = -rate[k] * (m[k] - meq[k]);
    if constexpr (kForce) {
      double s[kQ];
      guo_source(ux, uy, fx, fy, s);
#pragma GCC unroll 9
      for (int k = 0; k < 9; ++k) {
        double b = 0.0;
#pragma GCC unroll 9
        for (int q = 0; q < kQ; ++q) b += kMrtM[k][q] * s[q];
        dm[k] += (1.0 - 0.5 * rate[k]) * b;
      }
    }
    // Conserved moments: rho unchanged (sum of S is 0), j gains exactly F.
    dm[0] = 0.0;
    dm[3] = kForce ? fx : 0.0;
    dm[5] = kForce ? fy : 0.0;
#pragma GCC unroll 9
    for (int q = 0; q < kQ; ++q) {
      double a = 0.0;
#pragma GCC unroll 9
      for (int k = 0; k < 9; ++k) a += kMrtM[k][q] * dm[k] / kMrtNorm2[k];
      f[q] += a;
    }
  }
};

}  // namespace runout::lbm
