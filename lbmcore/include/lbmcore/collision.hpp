// Collision operators for one cell: BGK, TRT, MRT, each optionally with Smagorinsky LES, all with Guo
// forcing. They are small value types applied in place to the 9 populations of a cell; the kernels in
// solver.cpp instantiate them as template parameters so that the per-cell code inlines and vectorises.
//
// The arithmetic is written once for a generic number type V: double for the boundary-aware per-cell paths,
// a SIMD vector of cells (simd.hpp) for the bulk kernel, and a counting type for the flop count that
// `runout bench lbm` reports (benchmark.cpp). Per-step constants (1/tau, ...) are computed from double
// members and hoisted by the compiler; only arithmetic on V runs per cell.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

#include "lbmcore/config.hpp"
#include "lbmcore/d2q9.hpp"
#include "lbmcore/simd.hpp"

namespace runout::lbm {

/// Density and velocity of a cell; u carries half the force (Guo et al. 2002, Eq. 19), which makes the
/// forcing second-order accurate.
struct CellMoments {
  double rho;
  double ux;
  double uy;
};

/// The same for a generic number type (see the header comment).
template <class V>
struct MomentsOf {
  V rho;
  V ux;
  V uy;
};

template <class V>
[[gnu::always_inline]] inline MomentsOf<V> moments_of(const V* f) {
  const V rho = ((f[0] + f[1]) + (f[2] + f[3])) + ((f[4] + f[5]) + (f[6] + f[7])) + f[8];
  const V jx = (f[1] - f[3]) + ((f[5] - f[6]) + (f[8] - f[7]));
  const V jy = (f[2] - f[4]) + ((f[5] + f[6]) - (f[7] + f[8]));
  return {rho, jx, jy};  // momentum, not yet divided by rho
}

/// Density and velocity with half the force (Guo et al. 2002, Eq. 19) for a generic number type: the first
/// part of every operator's collision (without force, kForce = false, the force arguments are ignored).
template <bool kForce, class V>
[[gnu::always_inline]] inline MomentsOf<V> velocity_of(const V* f, V fx, V fy) {
  const MomentsOf<V> j = moments_of(f);
  const V inv = simd::splat<V>(1.0) / j.rho;
  if constexpr (kForce) {
    return {j.rho, (j.ux + 0.5 * fx) * inv, (j.uy + 0.5 * fy) * inv};
  } else {
    return {j.rho, j.ux * inv, j.uy * inv};
  }
}

[[gnu::always_inline]] inline CellMoments cell_moments(const double* f, double fx, double fy) {
  const MomentsOf<double> m = moments_of(f);
  const double inv = 1.0 / m.rho;
  return {m.rho, (m.ux + 0.5 * fx) * inv, (m.uy + 0.5 * fy) * inv};
}

/// Second-order equilibrium (d2q9::equilibrium) of all 9 directions for a generic number type, written in
/// pairs q, -q that share the even part: f_q^eq = w_q rho (1 - 3/2 u^2 + 9/2 (c.u)^2) +- w_q rho 3 c.u.
template <class V>
[[gnu::always_inline]] inline void equilibrium_of(V rho, V ux, V uy, V* feq) {
  const V usq = 1.5 * (ux * ux + uy * uy);
  const V r1 = (1.0 / 9.0) * rho, r5 = (1.0 / 36.0) * rho;
  feq[0] = (4.0 / 9.0) * rho * (1.0 - usq);
  // Axis directions: c.u = ux (q = 1, 3), uy (q = 2, 4).
  const V ax = 3.0 * ux, ay = 3.0 * uy;
  const V ex = r1 * (1.0 - usq + 0.5 * ax * ax), ey = r1 * (1.0 - usq + 0.5 * ay * ay);
  const V ox = r1 * ax, oy = r1 * ay;
  feq[1] = ex + ox;
  feq[3] = ex - ox;
  feq[2] = ey + oy;
  feq[4] = ey - oy;
  // Diagonals: c.u = ux + uy (q = 5, 7), -ux + uy (q = 6, 8).
  const V dp = ax + ay, dm = ay - ax;
  const V ep = r5 * (1.0 - usq + 0.5 * dp * dp), em = r5 * (1.0 - usq + 0.5 * dm * dm);
  const V op = r5 * dp, om = r5 * dm;
  feq[5] = ep + op;
  feq[7] = ep - op;
  feq[6] = em + om;
  feq[8] = em - om;
}

/// Guo source term (d2q9::guo_source) for a generic number type.
template <class V>
[[gnu::always_inline]] inline void guo_source_of(V ux, V uy, V fx, V fy, V* s) {
  using namespace d2q9;
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) {
    const V cu = kCx[q] * ux + kCy[q] * uy;
    s[q] = kW[q] * (3.0 * ((kCx[q] - ux) * fx + (kCy[q] - uy) * fy) + 9.0 * cu * (kCx[q] * fx + kCy[q] * fy));
  }
}

/// Smagorinsky effective relaxation time (Hou, Sterling, Chen & Doolen 1996, Eq. 13 with Delta = 1):
/// nu_t = (C Delta)^2 |S|, |S| = sqrt(2 S:S), S = -3 Pi^neq / (2 rho tau) (Chapman-Enskog, dt = 1); solving
/// (tau - 1/2)/3 = (tau0 - 1/2)/3 + nu_t for tau gives tau = (tau0 + sqrt(tau0^2 + 18 sqrt(2) C^2 |Pi^neq| /
/// rho)) / 2. Pi^neq = sum_q c_q c_q (f_q - f_q^eq) is local, so no finite differences are needed.
template <class V>
[[gnu::always_inline]] inline V smagorinsky_tau_of(V pxx, V pyy, V pxy, V inv_rho, double tau0,
                                                   double c_smag) {
  const V pi_norm = simd::sqrt(pxx * pxx + pyy * pyy + 2.0 * pxy * pxy);
  return 0.5 *
         (tau0 + simd::sqrt(tau0 * tau0 + (18.0 * std::sqrt(2.0) * c_smag * c_smag) * pi_norm * inv_rho));
}

template <class V>
[[gnu::always_inline]] inline V smagorinsky_tau(const V* f, const V* feq, V rho, double tau0, double c_smag) {
  using namespace d2q9;
  V pxx = simd::splat<V>(0.0), pyy = pxx, pxy = pxx;
#pragma GCC unroll 9
  for (int q = 1; q < kQ; ++q) {
    const V fn = f[q] - feq[q];
    if (kCx[q] != 0) pxx += fn;  // c_x^2 is 0 or 1
    if (kCy[q] != 0) pyy += fn;
    if (kCx[q] * kCy[q] > 0) pxy += fn;
    if (kCx[q] * kCy[q] < 0) pxy -= fn;
  }
  return smagorinsky_tau_of(pxx, pyy, pxy, simd::splat<V>(1.0) / rho, tau0, c_smag);
}

/// Single-relaxation-time BGK (Qian et al. 1992) with Guo forcing (Guo et al. 2002, Eq. 20).
template <bool kLes>
struct BgkCollision {
  double tau;
  double c_smag;

  [[gnu::always_inline]] inline void operator()(double* f, double fx, double fy) const {
    collide<true>(f, fx, fy);
  }

  template <bool kForce, class V>
  [[gnu::always_inline]] inline void collide(V* f, V fx, V fy) const {
    using namespace d2q9;
    const MomentsOf<V> j = velocity_of<kForce>(f, fx, fy);
    const V ux = j.ux, uy = j.uy;
    V feq[kQ];
    equilibrium_of(j.rho, ux, uy, feq);
    if constexpr (kLes) {
      const V t = smagorinsky_tau(f, feq, j.rho, tau, c_smag);
      relax<kForce>(f, feq, simd::splat<V>(1.0) / t, ux, uy, fx, fy);
    } else {
      relax<kForce>(f, feq, 1.0 / tau, ux, uy, fx, fy);
    }
  }

 private:
  template <bool kForce, class V, class W>
  [[gnu::always_inline]] static inline void relax(V* f, const V* feq, W omega, V ux, V uy, V fx, V fy) {
    using namespace d2q9;
    if constexpr (kForce) {
      V s[kQ];
      guo_source_of(ux, uy, fx, fy, s);
      const W fs = 1.0 - 0.5 * omega;
#pragma GCC unroll 9
      for (int q = 0; q < kQ; ++q) f[q] += -omega * (f[q] - feq[q]) + fs * s[q];
    } else {
#pragma GCC unroll 9
      for (int q = 0; q < kQ; ++q) f[q] -= omega * (f[q] - feq[q]);
    }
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

  template <bool kForce, class V>
  [[gnu::always_inline]] inline void collide(V* f, V fx, V fy) const {
    using namespace d2q9;
    const MomentsOf<V> j = velocity_of<kForce>(f, fx, fy);
    const V ux = j.ux, uy = j.uy;
    V feq[kQ];
    equilibrium_of(j.rho, ux, uy, feq);
    if constexpr (kLes) {
      const V t = smagorinsky_tau(f, feq, j.rho, tau, c_smag);
      const V wp = simd::splat<V>(1.0) / t;
      const V wm = simd::splat<V>(1.0) / (magic / (t - 0.5) + 0.5);
      relax<kForce>(f, feq, wp, wm, ux, uy, fx, fy);
    } else {
      const double wp = 1.0 / tau;
      const double wm = 1.0 / (magic / (tau - 0.5) + 0.5);
      relax<kForce>(f, feq, wp, wm, ux, uy, fx, fy);
    }
  }

 private:
  template <bool kForce, class V, class W>
  [[gnu::always_inline]] static inline void relax(V* f, const V* feq, W wp, W wm, V ux, V uy, V fx, V fy) {
    using namespace d2q9;
    V s[kQ];
    if constexpr (kForce) guo_source_of(ux, uy, fx, fy, s);
    const W hp = 0.5 * wp, hm = 0.5 * wm;  // the 1/2 of the symmetric/antisymmetric parts folded in
    const W sp = 0.5 - 0.5 * hp, sm = 0.5 - 0.5 * hm;
    if constexpr (kForce) {
      f[0] += -wp * (f[0] - feq[0]) + (1.0 - 0.5 * wp) * s[0];
    } else {
      f[0] -= wp * (f[0] - feq[0]);
    }
    // Pairs (q, opp(q)) with q in {1, 2, 5, 6}: dp = -w+ (f+ - f+eq) + (1 - w+/2) s+ with f+ = (f_a + f_b)/2.
    constexpr int kPair[4][2] = {{1, 3}, {2, 4}, {5, 7}, {6, 8}};
#pragma GCC unroll 4
    for (const auto& p : kPair) {
      const int a = p[0], b = p[1];
      const V na = f[a] - feq[a], nb = f[b] - feq[b];
      V dp = -hp * (na + nb);
      V dm = -hm * (na - nb);
      if constexpr (kForce) {
        dp += sp * (s[a] + s[b]);
        dm += sm * (s[a] - s[b]);
      }
      f[a] += dp + dm;
      f[b] += dp - dm;
    }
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

/// m = M f for the basis kMrtM, written out with its common sums (the matrix has only 0, +-1, +-2, +-4).
template <class V>
[[gnu::always_inline]] inline void mrt_moments(const V* f, V* m) {
  const V s14 = (f[1] + f[2]) + (f[3] + f[4]), s58 = (f[5] + f[6]) + (f[7] + f[8]);
  const V d13 = f[1] - f[3], d24 = f[2] - f[4];
  const V xd = (f[5] - f[6]) + (f[8] - f[7]), yd = (f[5] + f[6]) - (f[7] + f[8]);
  m[0] = f[0] + s14 + s58;
  m[1] = 2.0 * s58 - s14 - 4.0 * f[0];
  m[2] = 4.0 * f[0] - 2.0 * s14 + s58;
  m[3] = d13 + xd;
  m[4] = xd - 2.0 * d13;
  m[5] = d24 + yd;
  m[6] = yd - 2.0 * d24;
  m[7] = (f[1] + f[3]) - (f[2] + f[4]);
  m[8] = (f[5] + f[7]) - (f[6] + f[8]);
}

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
  template <bool kForce, class V>
  [[gnu::always_inline]] inline void collide(V* f, V fx, V fy) const {
    V m[9];
    mrt_moments(f, m);
    const V rho = m[0], inv = simd::splat<V>(1.0) / rho;
    const V ux = kForce ? (m[3] + 0.5 * fx) * inv : m[3] * inv;
    const V uy = kForce ? (m[5] + 0.5 * fy) * inv : m[5] * inv;
    const V jx = rho * ux, jy = rho * uy;
    const V rusq = 3.0 * (jx * ux + jy * uy);  // 3 rho u^2
    // Non-equilibrium parts of the non-conserved moments (m - m^eq).
    const V ne = m[1] - (rusq - 2.0 * rho);
    const V neps = m[2] - (rho - rusq);
    const V nqx = m[4] + jx, nqy = m[6] + jy;
    const V nxx = m[7] - (jx * ux - jy * uy);
    const V nxy = m[8] - jx * uy;
    if constexpr (kLes) {
      // Pi^neq from the moments (the quantity smagorinsky_tau computes in velocity space):
      // trace = (e - e^eq)/3 since sum_q |c_q|^2 f_q = (e + 4 rho)/3; xx - yy = p_xx - p_xx^eq; xy = p_xy -
      // p_xy^eq; |Pi|^2 = (tr^2 + d^2)/2 + 2 xy^2.
      const V tr = (1.0 / 3.0) * ne;
      const V pxx = 0.5 * (tr + nxx), pyy = 0.5 * (tr - nxx);
      const V t = smagorinsky_tau_of(pxx, pyy, nxy, inv, tau, c_smag);
      finish<kForce>(f, simd::splat<V>(1.0) / t, ne, neps, nqx, nqy, nxx, nxy, ux, uy, fx, fy);
    } else {
      finish<kForce>(f, 1.0 / tau, ne, neps, nqx, nqy, nxx, nxy, ux, uy, fx, fy);
    }
  }

 private:
  template <bool kForce, class V, class W>
  [[gnu::always_inline]] inline void finish(V* f, W s_nu, V ne, V neps, V nqx, V nqy, V nxx, V nxy, V ux,
                                            V uy, V fx, V fy) const {
    // Moment changes dm_k = -s_k (m_k - m_k^eq) (+ (1 - s_k/2) (M S)_k with a force), already divided by
    // |row_k|^2 for the back transform f += M^T diag(1/|row|^2) dm.
    V a1 = (-rates.s_e / 36.0) * ne, a2 = (-rates.s_eps / 36.0) * neps;
    V a4 = (-rates.s_q / 12.0) * nqx, a6 = (-rates.s_q / 12.0) * nqy;
    V a7 = (-0.25 * s_nu) * nxx, a8 = (-0.25 * s_nu) * nxy;
    if constexpr (kForce) {
      V s[d2q9::kQ], ms[9];
      guo_source_of(ux, uy, fx, fy, s);
      mrt_moments(s, ms);
      a1 += ((1.0 - 0.5 * rates.s_e) / 36.0) * ms[1];
      a2 += ((1.0 - 0.5 * rates.s_eps) / 36.0) * ms[2];
      a4 += ((1.0 - 0.5 * rates.s_q) / 12.0) * ms[4];
      a6 += ((1.0 - 0.5 * rates.s_q) / 12.0) * ms[6];
      a7 += (0.25 * (1.0 - 0.5 * s_nu)) * ms[7];
      a8 += (0.25 * (1.0 - 0.5 * s_nu)) * ms[8];
    }
    // Conserved moments: rho unchanged, j gains exactly F (a3 = F_x / 6, a5 = F_y / 6).
    const V c1 = -a1 - 2.0 * a2, c5 = 2.0 * a1 + a2;
    V ex = -2.0 * a4, ey = -2.0 * a6, x = a4, y = a6;
    if constexpr (kForce) {
      const V a3 = (1.0 / 6.0) * fx, a5 = (1.0 / 6.0) * fy;
      ex += a3;
      ey += a5;
      x += a3;
      y += a5;
    }
    f[0] += 4.0 * (a2 - a1);
    const V b1 = c1 + a7, b2 = c1 - a7;
    f[1] += b1 + ex;
    f[3] += b1 - ex;
    f[2] += b2 + ey;
    f[4] += b2 - ey;
    const V xp = x + a8, xm = x - a8;
    f[5] += (c5 + y) + xp;
    f[6] += (c5 + y) - xp;
    f[7] += (c5 - y) - xm;
    f[8] += (c5 - y) + xm;
  }
};

// Partially saturated cell (Noble & Torczynski 1998, Eqs. 8-9 in the usual notation):
//   f_q* = f_q + (1 - B) Omega_q^fluid + B Omega_q^s,
//   Omega_q^s = f_{-q} - f_q + f_q^eq(rho, u_s) - f_{-q}^eq(rho, u),
// on the pulled pre-collision populations f (replaced by f*). Returns the momentum B Omega^s gave the fluid
// in (px, py). Written for a generic number type: one cell (double) or a vector of cells (simd::VecD).
// The partly covered version for a vector of cells of which only some are covered: the fluid collision
// Omega^fluid is needed anyway, so the uncovered lanes (mask false) take it as it is, bit for bit the plain
// collision, and the covered ones the PSM result; one collision per vector instead of two.
template <bool kForce, class Op, class V, class M>
[[gnu::always_inline]] inline void psm_collide_lanes(const Op& op, V* f, V fx, V fy, V b, V usx, V usy,
                                                     M covered, V& px, V& py);

template <bool kForce, class Op, class V>
[[gnu::always_inline]] inline void psm_collide(const Op& op, V* f, V fx, V fy, V b, V usx, V usy, V& px,
                                               V& py) {
  psm_collide_lanes<kForce>(op, f, fx, fy, b, usx, usy, true, px, py);
}

template <bool kForce, class Op, class V, class M>
[[gnu::always_inline]] inline void psm_collide_lanes(const Op& op, V* f, V fx, V fy, V b, V usx, V usy,
                                                     M covered, V& px, V& py) {
  using namespace d2q9;
  V fluid[kQ];
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) fluid[q] = f[q];
  op.template collide<kForce>(fluid, fx, fy);
  const MomentsOf<V> j = velocity_of<kForce>(f, fx, fy);
  const V ux = j.ux, uy = j.uy;
  V feq_s[kQ], feq_f[kQ], out[kQ];
  equilibrium_of(j.rho, usx, usy, feq_s);
  equilibrium_of(j.rho, ux, uy, feq_f);
  V sx = simd::splat<V>(0.0), sy = simd::splat<V>(0.0);
  const V fluid_weight = 1.0 - b;
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) {
    const int o = kOpp[q];
    const V bos = b * ((f[o] - f[q]) + (feq_s[q] - feq_f[o]));
    out[q] = f[q] + fluid_weight * (fluid[q] - f[q]) + bos;
    if (kCx[q] > 0) sx += bos;
    if (kCx[q] < 0) sx -= bos;
    if (kCy[q] > 0) sy += bos;
    if (kCy[q] < 0) sy -= bos;
  }
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) f[q] = covered ? out[q] : fluid[q];
  px = sx;
  py = sy;
}

}  // namespace runout::lbm
