// Linear spring-dashpot contact law with the same restitution for every pair of sizes.
//
// For a linear spring kn and a dashpot eta on a pair of effective mass m_eff, the damping ratio is
// zeta = eta / (2 sqrt(m_eff kn)) and the restitution e = exp(-pi zeta / sqrt(1 - zeta^2)), so
// zeta(e) = -ln e / sqrt(pi^2 + ln^2 e). A single LAMMPS gamma_n (eta = m_eff gamma_n) gives a zeta that
// varies as sqrt(m_eff) across a polydisperse sample, hence a spread of e. LAMMPS's `damping tsuji`
// sets eta = alpha(e') sqrt(m_eff kn), so zeta = alpha(e') / 2 for every pair: we choose the input e' for
// which alpha(e') = 2 zeta(e). alpha is Tsuji et al.'s (1992) polynomial as coded in LAMMPS
// pair_granular.cpp (fitted for Hertz contacts, which is why e' != e for a Hooke spring).
#pragma once

#include <string>

namespace runout {

/// Damping ratio of a linear spring-dashpot with restitution e (0 < e <= 1).
double zeta_from_restitution(double e);

/// Restitution of a linear spring-dashpot with damping ratio zeta (0 <= zeta < 1).
double restitution_from_zeta(double zeta);

/// LAMMPS's Tsuji polynomial alpha(e) (pair_granular.cpp, 29Sep2021).
double tsuji_alpha(double e_input);

/// The `damping tsuji` input e' that gives restitution `e` with a Hooke spring for every pair.
/// Throws InputError naming `field` when e is below the smallest restitution this form can give
/// (alpha(0) = 1.2728, zeta = 0.636, e ~ 0.075).
double tsuji_input_for_restitution(double e, const std::string& field);

/// The `damping tsuji` input x with tsuji_alpha(x) == input (x in [0, 1]): for a wall fix that this LAMMPS
/// initialises once more than the one init that converts `input` (each init of fix wall/gran converts its
/// Tsuji input again, test WallCollision.ThisLammpsConvertsTheTsujiWallDampingAgainAtEveryInit), x
/// converted twice gives the coefficient that `input` converted once gives. Requires tsuji_alpha(1) <=
/// input <= tsuji_alpha(0) (std::invalid_argument otherwise).
double tsuji_input_for_one_more_init(double input);

/// Damping ratio of a constant dashpot eta [N s/m^2] on a pair of effective mass m_eff [kg/m] with spring kn
/// [N/m^2], all per metre of depth: zeta = eta / (2 sqrt(kn m_eff)). The authors' law ("paper_code") has one
/// eta for every pair, so zeta, and the restitution, vary with the pair's size.
double dashpot_zeta(double eta, double kn, double m_eff);

/// Restitution of a linear spring-dashpot whose total normal force is clipped at >= 0 (the authors'
/// fn = max(0, -kn dn - eta vn); LAMMPS's `limit_damping`), 0 <= zeta < 1. With delta(t) = (v0 / omega_d)
/// exp(-zeta omega_0 t) sin(omega_d t), the force kn delta + eta delta' first vanishes at omega_d t = theta*,
/// where cos(theta) + sin(theta) (1 - 2 zeta^2) / (2 zeta sqrt(1 - zeta^2)) = 0, i.e.
/// theta* = pi - atan2(2 zeta sqrt(1 - zeta^2), 1 - 2 zeta^2); the discs then part at the speed they have,
/// e = exp(-theta* zeta / sqrt(1 - zeta^2)) (sin theta* = 2 zeta sqrt(1 - zeta^2) and cos theta* = 2 zeta^2 -
/// 1 make the prefactor 1). Always above the unclipped restitution_from_zeta(zeta) (theta* < pi).
double clipped_restitution_from_zeta(double zeta);

/// Contact time of a linear spring-dashpot: pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(kn / m_eff).
double contact_time(double kn, double m_eff, double e);

/// Disc mass per metre of depth: rho pi r^2 [kg/m].
double disc_mass(double density, double radius);

/// The authors' DEM step, dt = pi r_min sqrt(pi rho / kn) / 100 (cb-geo/2d-lbm-dem), as a fraction of the
/// contact time of two smallest discs: 0.01 sqrt(2) sqrt(1 - zeta^2), independent of size and stiffness.
double authors_dt_factor(double e);

}  // namespace runout
