#include "lbmcore/units.hpp"

#include <cmath>
#include <sstream>

#include "lbmcore/errors.hpp"

namespace runout::lbm {

StabilityLimits StabilityLimits::for_operator(Operator op, bool les) {
  // From the stability map in docs/VALIDATION.md (doubly periodic double shear layer, 128^2, 10 convective
  // times): the smallest tau - 1/2 and the largest lattice velocity at which every mapped point was stable.
  // TRT with Lambda = 1/4 is unstable at tau <= 0.504 for u >= 0.1 (omega- -> 0 as tau -> 1/2); MRT with the
  // paper's rates holds the paper's point (0.504, 0.13) but not (0.501, 0.13); MRT + Smagorinsky (C = 0.1)
  // holds tau = 0.5005 up to 0.13. No operator was stable at u = 0.2 for tau <= 0.504.
  switch (op) {
    case Operator::kBgk:
    case Operator::kTrt:
      return {0.01, 0.13};
    case Operator::kMrt:
      return les ? StabilityLimits{5e-4, 0.13} : StabilityLimits{0.004, 0.13};
  }
  return {};
}

std::string StabilityLimits::describe() const {
  std::ostringstream s;
  s << "tau - 1/2 >= " << min_tau_minus_half << ", lattice velocity <= " << max_lattice_velocity;
  return s.str();
}

Units Units::make(const UnitsRequest& r, const StabilityLimits& limits) {
  auto positive = [](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream s;
      s << "units: " << name << " = " << v << " must be positive and finite";
      throw ParameterError(s.str());
    }
  };
  positive("dx", r.dx);
  positive("nu", r.nu);
  positive("rho", r.rho);
  Units u;
  u.dx_ = r.dx;
  u.nu_ = r.nu;
  u.rho_ = r.rho;
  u.u_max_phys_ = r.u_max_phys;
  u.limits_ = limits;
  if (r.dt > 0.0) {
    u.dt_ = r.dt;
  } else {
    positive("target_lattice_velocity (or dt)", r.target_lattice_velocity);
    positive("u_max_phys (needed with target_lattice_velocity)", r.u_max_phys);
    u.dt_ = r.target_lattice_velocity * r.dx / r.u_max_phys;
  }
  u.tau_ = 0.5 + 3.0 * r.nu * u.dt_ / (r.dx * r.dx);
  std::ostringstream s;
  // Relative slack so that a tau computed as exactly the limit (e.g. 0.504 from dt) is not refused by
  // round-off.
  if (u.tau_ - 0.5 < limits.min_tau_minus_half * (1.0 - 1e-9)) {
    s << "units: tau = " << u.tau_ << " (tau - 1/2 = " << u.tau_ - 0.5
      << ") is below the limit tau - 1/2 >= " << limits.min_tau_minus_half << " (dx = " << r.dx
      << " m, dt = " << u.dt_ << " s, nu = " << r.nu << " m^2/s); raise dt or use a finer dx";
    throw ParameterError(s.str());
  }
  if (r.u_max_phys > 0.0 && u.max_lattice_velocity() > limits.max_lattice_velocity) {
    s << "units: lattice velocity " << u.max_lattice_velocity() << " of u_max = " << r.u_max_phys
      << " m/s exceeds the limit " << limits.max_lattice_velocity << " (dx = " << r.dx << " m, dt = " << u.dt_
      << " s); lower dt or use a coarser dx";
    throw ParameterError(s.str());
  }
  return u;
}

std::string Units::describe() const {
  std::ostringstream s;
  s << "dx = " << dx_ << " m, dt = " << dt_ << " s, nu = " << nu_ << " m^2/s, rho = " << rho_
    << " kg/m^3, tau = " << tau_ << ", lattice velocity of u_max = " << max_lattice_velocity()
    << ", limits: " << limits_.describe();
  return s.str();
}

}  // namespace runout::lbm
