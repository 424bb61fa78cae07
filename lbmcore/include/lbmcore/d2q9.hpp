// D2Q9 lattice constants, equilibrium and Guo forcing term.
//
// Direction numbering (the common "Zou-He" ordering):
//   6 2 5
//   3 0 1
//   7 4 8
// Lattice units throughout: dx = dt = 1, c_s^2 = 1/3.
#pragma once

#include <array>

namespace runout::lbm::d2q9 {

inline constexpr int kQ = 9;
inline constexpr double kCs2 = 1.0 / 3.0;

inline constexpr std::array<int, kQ> kCx = {0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, kQ> kCy = {0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<double, kQ> kW = {4.0 / 9.0,  1.0 / 9.0,  1.0 / 9.0,  1.0 / 9.0, 1.0 / 9.0,
                                              1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0};
// Opposite direction (c_opp = -c): used by bounce-back and TRT pairs.
inline constexpr std::array<int, kQ> kOpp = {0, 3, 4, 1, 2, 7, 8, 5, 6};
// Mirror images for specular (free-slip) reflection: c_x -> -c_x, resp. c_y -> -c_y.
inline constexpr std::array<int, kQ> kReflectX = {0, 3, 2, 1, 4, 6, 5, 8, 7};
inline constexpr std::array<int, kQ> kReflectY = {0, 1, 4, 3, 2, 8, 7, 6, 5};

/// Second-order Maxwell-Boltzmann equilibrium (Qian, d'Humieres & Lallemand 1992):
/// f_q^eq = w_q rho [1 + 3 c.u + 9/2 (c.u)^2 - 3/2 u^2].
[[gnu::always_inline]] inline double equilibrium(int q, double rho, double ux, double uy) {
  const double cu = 3.0 * (kCx[q] * ux + kCy[q] * uy);
  const double usq = 1.5 * (ux * ux + uy * uy);
  return kW[q] * rho * (1.0 + cu + 0.5 * cu * cu - usq);
}

[[gnu::always_inline]] inline void equilibrium(double rho, double ux, double uy, double feq[kQ]) {
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) feq[q] = equilibrium(q, rho, ux, uy);
}

/// Guo, Zheng & Shi 2002 (Phys. Rev. E 65, 046308), Eq. (20) without the (1 - 1/(2 tau)) prefactor, which the
/// collision operator applies per moment: S_q = w_q [3 (c_q - u) + 9 (c_q . u) c_q] . F.
/// Used with u = (sum_q f_q c_q + F/2) / rho so that the scheme is second order for body forces.
[[gnu::always_inline]] inline void guo_source(double ux, double uy, double fx, double fy, double s[kQ]) {
#pragma GCC unroll 9
  for (int q = 0; q < kQ; ++q) {
    const double cu = kCx[q] * ux + kCy[q] * uy;
    s[q] = kW[q] * (3.0 * ((kCx[q] - ux) * fx + (kCy[q] - uy) * fy) + 9.0 * cu * (kCx[q] * fx + kCy[q] * fy));
  }
}

}  // namespace runout::lbm::d2q9
