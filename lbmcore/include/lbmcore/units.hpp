// Physical <-> lattice units in one place, with the stability limits of the chosen operator.
//
// In lattice units dx = dt = 1 and nu_lat = (tau - 1/2) / 3, so nu = (tau - 1/2) dx^2 / (3 dt): fixing dx, nu
// and either dt or a target lattice velocity for the fastest expected flow fixes tau. 2D quantities are per
// metre of depth (mass per depth rho dx^2, force per depth rho dx^3 / dt^2).
#pragma once

#include <string>

#include "lbmcore/config.hpp"

namespace runout::lbm {

/// Where an operator is trusted to run. Defaults (for_operator) come from the stability map in
/// docs/VALIDATION.md; they admit the paper's operating point (tau = 0.504, |u| = 0.13) for MRT and MRT + LES
/// only.
struct StabilityLimits {
  double min_tau_minus_half = 1e-3;
  double max_lattice_velocity = 0.13;

  static StabilityLimits for_operator(Operator op, bool les);
  std::string describe() const;
};

struct UnitsRequest {
  double dx = 0.0;   ///< lattice spacing [m]
  double nu = 0.0;   ///< kinematic viscosity [m^2/s]
  double rho = 0.0;  ///< fluid density [kg/m^3]
  /// Either the time step [s] ...
  double dt = 0.0;
  /// ... or (dt = 0) the lattice velocity that u_max_phys should map to.
  double target_lattice_velocity = 0.0;
  /// Largest expected flow speed [m/s]; checked against the lattice-velocity limit (0: not checked).
  double u_max_phys = 0.0;
};

class Units {
 public:
  /// Derives dt and tau; throws ParameterError naming the quantity, its value and the limit when tau - 1/2 or
  /// the lattice velocity of u_max_phys is outside `limits`, or an input is not positive.
  static Units make(const UnitsRequest& request, const StabilityLimits& limits);
  static Units make(const UnitsRequest& request, Operator op, bool les) {
    return make(request, StabilityLimits::for_operator(op, les));
  }

  double dx() const { return dx_; }
  double dt() const { return dt_; }
  double nu() const { return nu_; }
  double rho() const { return rho_; }
  double tau() const { return tau_; }
  const StabilityLimits& limits() const { return limits_; }
  /// Lattice velocity of u_max_phys (0 when none was given).
  double max_lattice_velocity() const { return u_max_phys_ * dt_ / dx_; }

  double velocity_to_lattice(double u) const { return u * dt_ / dx_; }
  double velocity_to_physical(double u) const { return u * dx_ / dt_; }
  double length_to_lattice(double l) const { return l / dx_; }
  double time_to_steps(double t) const { return t / dt_; }
  /// Body-force density [N/m^3] -> lattice force per cell.
  double force_density_to_lattice(double f) const { return f * dt_ * dt_ / (rho_ * dx_); }
  /// Lattice force (per cell depth) -> N per metre of depth.
  double force_to_physical(double f) const { return f * rho_ * dx_ * dx_ * dx_ / (dt_ * dt_); }
  /// Lattice torque -> N m per metre of depth.
  double torque_to_physical(double t) const { return t * rho_ * dx_ * dx_ * dx_ * dx_ / (dt_ * dt_); }
  /// Lattice density -> pressure deviation from the reference [Pa]: p = c_s^2 (rho - 1) rho0 (dx/dt)^2.
  double pressure_to_physical(double rho_lat) const {
    return (rho_lat - 1.0) / 3.0 * rho_ * dx_ * dx_ / (dt_ * dt_);
  }

  /// One line with dx, dt, nu, tau, lattice velocity of u_max and the limits, for run logs.
  std::string describe() const;

 private:
  double dx_ = 0, dt_ = 0, nu_ = 0, rho_ = 0, tau_ = 0, u_max_phys_ = 0;
  StabilityLimits limits_;
};

}  // namespace runout::lbm
