#include "case/contact_law.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/errors.hpp"
#include "common/math_constants.hpp"

namespace runout {

double zeta_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

double restitution_from_zeta(double zeta) { return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)); }

double dashpot_zeta(double eta, double kn, double m_eff) { return eta / (2.0 * std::sqrt(kn * m_eff)); }

double clipped_restitution_from_zeta(double zeta) {
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double theta = kPi - std::atan2(2.0 * zeta * root, 1.0 - 2.0 * zeta * zeta);
  return std::exp(-theta * zeta / root);
}

double tsuji_alpha(double e) {
  // Horner form of 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6
  return 1.2728 + e * (-4.2783 + e * (11.087 + e * (-22.348 + e * (27.467 + e * (-18.022 + e * 4.8218)))));
}

double tsuji_input_for_one_more_init(double input) {
  if (!(input >= tsuji_alpha(1.0) && input <= tsuji_alpha(0.0)))
    throw std::invalid_argument("tsuji_input_for_one_more_init: " + std::to_string(input) +
                                " is outside the range of LAMMPS's Tsuji polynomial on [0, 1]");
  // alpha decreases monotonically on [0, 1]: bisection to machine precision.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > input ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double tsuji_input_for_restitution(double e, const std::string& field) {
  const double target = 2.0 * zeta_from_restitution(e);
  if (target > tsuji_alpha(0.0)) {
    std::ostringstream s;
    s << "restitution below " << restitution_from_zeta(tsuji_alpha(0.0) / 2.0)
      << " cannot be represented by Tsuji-form damping";
    std::ostringstream v;
    v << e;
    throw InputError(field, v.str(), s.str());
  }
  // alpha decreases monotonically on [0, 1] (alpha(1) ~ 0): bisection to machine precision.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double contact_time(double kn, double m_eff, double e) {
  const double zeta = zeta_from_restitution(e);
  return kPi / (std::sqrt(kn / m_eff) * std::sqrt(1.0 - zeta * zeta));
}

double disc_mass(double density, double radius) { return density * kPi * radius * radius; }

double authors_dt_factor(double e) {
  const double zeta = zeta_from_restitution(e);
  return 0.01 * std::sqrt(2.0) * std::sqrt(1.0 - zeta * zeta);
}

}  // namespace runout
