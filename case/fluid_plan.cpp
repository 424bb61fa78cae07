#include "case/fluid_plan.hpp"

#include <cmath>
#include <stdexcept>

#include "common/errors.hpp"

namespace runout {

namespace {
// The paper's closed tank, 0.78 m x 0.23 m (Wang, Hosseini & Kumar, "Simulation setup"; case parameter
// water.tank "paper", docs/CASE.md).
constexpr double kPaperTankLength = 0.78, kPaperTankHeight = 0.23;

/// The coupling fix's parameters of the case: every keyword the case has a parameter for from the case,
/// the rest (origin, xbound, ybound, vlimit) the fix's defaults. The sub-cycling ratio is given, not tau:
/// the fix derives tau from it and the DEM step.
LbmPsmParams fix_params_for(const CaseSpec& spec, const FluidPlan& plan) {
  const CaseSpec::Water& w = spec.water;
  LbmPsmParams f = lbm_psm_defaults();
  f.dx = w.dx;
  f.nx = plan.nx;
  f.ny = plan.ny;
  f.rho = w.density;
  f.nu = w.viscosity;
  f.substeps = plan.substeps;
  f.op = lbm_psm_collision(w.collision);
  f.les = w.les;
  f.smagorinsky = w.smagorinsky;
  f.hradius = w.hradius;
  f.umax = plan.umax;
  f.buoyancy_g =
      w.buoyancy ? spec.dem.gravity : 0.0;  // water.buoyancy false: full weight, as the authors ran
  f.weighting = lbm_psm_weighting(w.weighting);
  f.check = w.check_interval;
  f.precision = lbm_psm_precision(w.precision);
  f.coupling = lbm_psm_coupling(w.coupling);
  return f;
}

std::string fix_command_for(const LbmPsmParams& f) {
  std::string cmd = "fix " + std::string(kFluidFix) + " all lbm/psm";
  for (const std::string& word : to_args(f)) cmd += " " + word;
  return cmd;
}
}  // namespace

FluidScales fluid_scales(const CaseSpec& spec, const CaseGeometry& geo) {
  const CaseSpec::Water& w = spec.water;
  FluidScales f;
  f.tank_length = w.paper_tank ? kPaperTankLength : w.length_factor * geo.L_i;
  f.tank_height = w.paper_tank ? kPaperTankHeight : w.depth_factor * geo.H_i;
  f.reduced_gravity = driving_gravity(spec);  // g with water.buoyancy false
  f.umax = w.umax_factor * std::sqrt(f.reduced_gravity * geo.H_i);
  f.tau = w.tau;
  if (w.target_lattice_velocity > 0.0) {
    const double dt = w.target_lattice_velocity * w.dx / f.umax;
    f.tau = 0.5 + 3.0 * w.viscosity * dt / (w.dx * w.dx);
  }
  f.dt_fluid = (f.tau - 0.5) * w.dx * w.dx / (3.0 * w.viscosity);
  return f;
}

FluidPlan plan_fluid(const CaseSpec& spec, const CaseGeometry& geo, const DemParameters& dem) {
  const CaseSpec::Water& w = spec.water;
  const FluidScales scales = fluid_scales(spec, geo);
  FluidPlan p;
  p.tank_length = scales.tank_length;
  p.tank_height = scales.tank_height;
  if (p.tank_length < 1.2 * geo.L_i)
    throw InputError("water.tank", "\"paper\"",
                     "the tank (0.78 m) is shorter than 1.2 L_i = " + num(1.2 * geo.L_i));
  if (p.tank_height < 1.05 * geo.H_i)
    throw InputError(w.paper_tank ? "water.tank" : "water.depth_factor", num(p.tank_height / geo.H_i),
                     "the water must cover the column (tank height >= 1.05 H_i)");
  p.nx = static_cast<int>(std::lround(p.tank_length / w.dx));
  p.ny = static_cast<int>(std::lround(p.tank_height / w.dx));
  p.tank_length = p.nx * w.dx;  // the tank is a whole number of cells
  p.tank_height = p.ny * w.dx;
  if (p.nx < 8 || p.ny < 8)
    throw InputError("water.dx_m", num(w.dx), "gives fewer than 8 cells across the tank");
  if (spec.grains.density <= w.density)
    throw InputError(
        "water.density_kg_m3", num(w.density),
        "must be below the grain density " + num(spec.grains.density) + " (the grains must sink)");
  // The fluid step from tau, or from the target lattice velocity of umax (fluid_scales).
  p.reduced_gravity = scales.reduced_gravity;
  p.umax = scales.umax;
  p.tau = scales.tau;
  p.dt_fluid = scales.dt_fluid;
  if (w.substeps > 0) {
    p.substeps = w.substeps;
    p.dt_dem = p.dt_fluid / w.substeps;
    if (p.dt_dem > dem.dt * (1.0 + 1e-9))
      throw InputError("water.substeps", std::to_string(w.substeps),
                       "gives a DEM step " + num(p.dt_dem) + " s above the contact-based limit " +
                           num(dem.dt) + " s; use at least " +
                           std::to_string(static_cast<int>(std::ceil(p.dt_fluid / dem.dt))));
  } else {
    p.dt_dem = dem_step_for_fluid(p.tau, w.dx, w.viscosity, dem.dt, &p.substeps);
  }
  // The fix's own checks (stability limits of the operator, lattice velocity of umax), as bad input now.
  try {
    p.fix_params = fix_params_for(spec, p);
    const LbmPsmSetup s = make_lbm_psm_setup(p.fix_params, p.dt_dem);
    p.tau = s.units.tau();
  } catch (const std::invalid_argument& e) {
    const std::string field = w.target_lattice_velocity > 0.0 ? "water.target_lattice_velocity" : "water.tau";
    throw InputError(field, num(w.target_lattice_velocity > 0.0 ? w.target_lattice_velocity : w.tau),
                     std::string(e.what()) + " (tau " + num(p.tau) + ", dx " + num(w.dx) + " m, umax " +
                         num(p.umax) + " m/s)");
  }
  p.fix_command = fix_command_for(p.fix_params);
  return p;
}

}  // namespace runout
