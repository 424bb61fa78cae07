// The fluid of a submerged case (fluid "water"), planned from the case alone before anything runs: the
// closed tank, the lattice, the time steps and the coupling fix's parameters, filled and validated once
// (lammps-fix/lbm_psm_params.hpp) and rendered once into the fix command. LAMMPS-free: the campaigns plan
// cases with it (bad input before a run starts); collapse/submerged.cpp sets the coupling up from it.
#pragma once

#include <string>

#include "case/case_spec.hpp"
#include "case/dem_setup.hpp"
#include "lammps-fix/lbm_psm_params.hpp"

namespace runout {

/// Fix ID of the coupling in the collapse's LAMMPS instance.
inline constexpr const char* kFluidFix = "fluid";

/// The fluid of a submerged case, derived from the case alone (before anything runs).
struct FluidPlan {
  double tank_length = 0.0, tank_height = 0.0;  // closed tank [0, length] x [0, height] [m]
  int nx = 0, ny = 0;
  double tau = 0.0;       // relaxation time
  double dt_fluid = 0.0;  // [s]
  double dt_dem = 0.0;    // DEM step: dt_fluid / substeps, <= the contact-based step
  int substeps = 0;
  double umax = 0.0;             // expected peak speed [m/s] (umax_factor sqrt(g' H_i))
  double reduced_gravity = 0.0;  // g (1 - rho_w / rho_s); g with water.buoyancy false (driving_gravity)
  LbmPsmParams fix_params;       // the coupling fix's parameters, validated by make_lbm_psm_setup
  std::string fix_command;       // "fix fluid all lbm/psm " + to_args(fix_params)
};

/// Plans the fluid of `spec` (fluid water). Throws InputError naming the water.* field when the parameters
/// are outside lbmcore's stability limits or do not fit together.
FluidPlan plan_fluid(const CaseSpec& spec, const CaseGeometry& geo, const DemParameters& dem);

/// The tank and the fluid step of a submerged case in plain doubles, before any rounding or check: what
/// plan_fluid rounds to cells and validates, and what the run-size estimate (case/estimate.hpp) uses for
/// cases too large to plan (their cell counts overflow an int).
struct FluidScales {
  double tank_length = 0.0, tank_height = 0.0;  // [m]
  double reduced_gravity = 0.0;                 // g (1 - rho_w / rho_s), or g without buoyancy
  double umax = 0.0;                            // umax_factor sqrt(g' H_i) [m/s]
  double tau = 0.0;                             // water.tau, or from the target lattice velocity of umax
  double dt_fluid = 0.0;                        // (tau - 1/2) dx^2 / (3 nu) [s]
};
FluidScales fluid_scales(const CaseSpec& spec, const CaseGeometry& geo);

}  // namespace runout
