// Units layer and its refusals (label quick).
#include <gtest/gtest.h>

#include "lbmcore/errors.hpp"
#include "lbmcore/units.hpp"

namespace lbm = runout::lbm;

TEST(Units, PaperOperatingPointFromDt) {
  // The paper: dx = 0.1 mm, water, tau = 0.504 <=> dt = dx^2 (tau - 1/2) / (3 nu) = 1.333e-5 s.
  lbm::UnitsRequest r;
  r.dx = 1e-4;
  r.nu = 1e-6;
  r.rho = 1000;
  r.dt = 1e-8 * 0.004 / 3e-6;
  // 1 m/s is a lattice velocity of 0.1333, just over the mapped MRT limit 0.13: refused; 0.97 m/s passes.
  r.u_max_phys = 1.0;
  EXPECT_THROW(lbm::Units::make(r, lbm::Operator::kMrt, false), lbm::ParameterError);
  r.u_max_phys = 0.97;
  const auto u = lbm::Units::make(r, lbm::Operator::kMrt, false);
  EXPECT_NEAR(u.tau(), 0.504, 1e-12);
  EXPECT_NEAR(u.max_lattice_velocity(), 0.97 * 0.1333333333, 1e-9);
  EXPECT_NEAR(u.velocity_to_physical(u.velocity_to_lattice(0.37)), 0.37, 1e-15);
  EXPECT_NE(u.describe().find("tau = 0.504"), std::string::npos) << u.describe();
}

TEST(Units, FromTargetLatticeVelocity) {
  lbm::UnitsRequest r;
  r.dx = 1e-4;
  r.nu = 1e-6;
  r.rho = 1000;
  r.target_lattice_velocity = 0.1;
  r.u_max_phys = 0.5;
  const auto u = lbm::Units::make(r, lbm::Operator::kMrt, false);  // tau = 0.506
  EXPECT_NEAR(u.dt(), 2e-5, 1e-18);
  EXPECT_NEAR(u.tau(), 0.5 + 3 * 1e-6 * 2e-5 / 1e-8, 1e-12);
  EXPECT_NEAR(u.max_lattice_velocity(), 0.1, 1e-15);
  // Force and pressure conversions are consistent with rho dx^3 / dt^2.
  EXPECT_NEAR(u.force_to_physical(1.0), 1000 * 1e-12 / 4e-10, 1e-12);
  EXPECT_NEAR(u.pressure_to_physical(1.0 + 3e-3), 1e-3 * 1000 * 1e-8 / 4e-10, 1e-9);
}

TEST(Units, RefusesTauTooCloseToHalfNamingValueAndLimit) {
  lbm::UnitsRequest r;
  r.dx = 1e-4;
  r.nu = 1e-6;
  r.rho = 1000;
  r.dt = 1e-8 * 0.004 / 3e-6;  // tau = 0.504: fine for MRT, not for TRT (limit tau - 1/2 >= 0.01)
  EXPECT_NO_THROW(lbm::Units::make(r, lbm::Operator::kMrt, true));
  try {
    lbm::Units::make(r, lbm::Operator::kTrt, false);
    FAIL() << "expected ParameterError";
  } catch (const lbm::ParameterError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("tau = 0.504"), std::string::npos) << m;
    EXPECT_NE(m.find("0.01"), std::string::npos) << m;
  }
}

TEST(Units, RefusesLatticeVelocityOverLimit) {
  lbm::UnitsRequest r;
  r.dx = 1e-4;
  r.nu = 1e-6;
  r.rho = 1000;
  r.dt = 1e-8 * 0.01 / 3e-6;  // tau = 0.51, lattice velocity of 1 m/s = 0.333
  r.u_max_phys = 1.0;
  try {
    lbm::Units::make(r, lbm::Operator::kMrt, false);
    FAIL() << "expected ParameterError";
  } catch (const lbm::ParameterError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("lattice velocity 0.333"), std::string::npos) << m;
    EXPECT_NE(m.find("0.13"), std::string::npos) << m;
  }
  // Limits are configurable.
  lbm::StabilityLimits loose{1e-3, 0.4};
  EXPECT_NO_THROW(lbm::Units::make(r, loose));
}

TEST(Units, RefusesNonPositiveInputs) {
  lbm::UnitsRequest r;
  r.dx = 1e-4;
  r.nu = -1;
  r.rho = 1000;
  r.dt = 1e-5;
  EXPECT_THROW(lbm::Units::make(r, lbm::Operator::kTrt, false), lbm::ParameterError);
}
