// One disc settling in a wide closed tank under fix lbm/psm: it reaches a terminal velocity, whose drag
// coefficient (on the hydrodynamic diameter D_h = 2 hradius r) at Re ~ 19 and 8 cells per hydrodynamic
// radius keeps its measured offset from the steady drag of a circular cylinder within a band that a 5 % drag
// error leaves; halving the DEM step or refining the fluid grid (dx/2, dt/4, same tau) barely changes the
// settling velocity; at the paper's operating point (tau 0.504, 4 cells per hydrodynamic radius, Re ~ 126,
// vortex shedding) C_D is asserted against an unsteady-regime correlation.
//
// References: the steady Navier-Stokes solutions of Dennis & Chang (1970), J. Fluid Mech. 42, 471-489,
// Table 2 (C_D = 4.116, 2.846, 2.045, 1.522, 1.056 at Re = 5, 10, 20, 40, 100), interpolated log-log in Re;
// Tritton's (1959, J. Fluid Mech. 6, 547) measurements agree with them within a few per cent at Re <= 40.
// For Re ~ 126: the correlation of Sucker & Brauer (1975), Waerme- und Stoffuebertragung 8, 149-158,
// C_D = 1.18 + 6.8 Re^-0.89 + 1.96 Re^-0.5 - 4e-4 Re / (1 + 3.64e-7 Re^2) (fitted to measurements up to
// Re 2e5; 2.119 at Re 18.9, 1 % above Dennis & Chang).
// Confinement, measured (docs/VALIDATION.md): the 8-cell case gives C_D +4.77 % above Dennis & Chang in the
// 40 x 30 D_h tank, +4.50 % at 80 D_h wide and +4.29 % at 60 D_h high: the tank accounts for < 1 % of the
// offset, so the offset (+4.8 %) is not a wall effect to correct (a return-flow correction U W / (W - D_h)
// would move C_D by 5 % at 40 D_h and 2.5 % at 80 D_h, which the two widths contradict). It belongs to the
// coupled disc at this resolution and run time, its source open (4 cells per r_h: C_D 1.5 % higher).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coupled_scene.hpp"
#include "lbmcore/units.hpp"

namespace runout {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
constexpr double kRhoWater = 1000.0, kNu = 1e-6;

double dennis_chang_cd(double re) {
  static const double re_t[] = {5, 10, 20, 40, 100};
  static const double cd_t[] = {4.116, 2.846, 2.045, 1.522, 1.056};
  int k = 0;
  while (k < 3 && re > re_t[k + 1]) ++k;
  const double s = std::log(re / re_t[k]) / std::log(re_t[k + 1] / re_t[k]);
  return std::exp(std::log(cd_t[k]) + s * (std::log(cd_t[k + 1]) - std::log(cd_t[k])));
}

// Sucker & Brauer (1975): a circular cylinder's C_D from creeping flow to Re 2e5 (measurements).
double sucker_brauer_cd(double re) {
  return 1.18 + 6.8 * std::pow(re, -0.89) + 1.96 / std::sqrt(re) - 4e-4 * re / (1.0 + 3.64e-7 * re * re);
}

struct SettlingCase {
  double dx, tau;
  int substeps;
  double radius, density;        // grain radius [m] (the hydrodynamic radius is 0.8 of it), density [kg/m^3]
  double t_end;                  // settling time simulated [s]
  double height_dh = 30.0;       // tank height in hydrodynamic diameters
  double width_dh = 40.0;        // tank width in hydrodynamic diameters
  std::string coupling = "psm";  // the fix's keyword coupling
};

struct Settling {
  double velocity = 0.0;          // terminal settling speed [m/s] (mean over the last 10% of the run)
  double drift = 0.0;             // relative change between the last two 10% windows
  double drag_over_weight = 0.0;  // hydrodynamic drag / buoyant weight at the end
  double re = 0.0, cd = 0.0;
  double cells_per_hradius = 0.0;
};

Settling settle(const SettlingCase& c) {
  const double r_h = 0.8 * c.radius, d_h = 2.0 * r_h;
  testing::SceneSpec s;
  s.width = c.width_dh * d_h;
  s.height = c.height_dh * d_h;
  s.dx = c.dx;
  s.tau = c.tau;
  s.substeps = c.substeps;
  s.gravity = kG;
  s.grain_density = c.density;
  s.discs = {{0.5 * s.width, s.height - 4.0 * d_h, c.radius}};
  s.extra_fix_words = "coupling " + c.coupling;
  testing::CoupledScene scene(s);
  scene.run(0);
  const double dt_fluid = scene.fix().dt_fluid();
  const int chunks = 200;
  const long long steps = std::llround(c.t_end / dt_fluid / chunks) * c.substeps;
  std::vector<double> v;
  for (int k = 0; k < chunks; ++k) {
    scene.run(steps);
    const GrainState g = scene.lmp().gather();
    v.push_back(-g.vy[0]);
    EXPECT_GT(g.y[0], 2.0 * d_h) << "the disc reached the bottom: lengthen the tank";
  }
  auto mean = [&](int a, int b) {
    double sum = 0.0;
    for (int k = a; k < b; ++k) sum += v[k];
    return sum / (b - a);
  };
  Settling out;
  out.velocity = mean(chunks - chunks / 10, chunks);
  out.drift = std::abs(out.velocity / mean(chunks - chunks / 5, chunks - chunks / 10) - 1.0);
  const double buoyant_weight = (c.density - kRhoWater) * kPi * c.radius * c.radius * kG;
  out.drag_over_weight = scene.fix().load_of(1).fy / buoyant_weight;
  out.re = out.velocity * d_h / kNu;
  out.cd = 2.0 * buoyant_weight / (kRhoWater * out.velocity * out.velocity * d_h);
  out.cells_per_hradius = r_h / c.dx;
  std::printf(
      "settling (%s): %.1f cells per r_h, tank %g x %g D_h, tau %.4f, %d substeps: U = %.5g m/s, Re = %.4g, "
      "C_D = "
      "%.4g (Dennis & Chang %.4g, %+.2f%%; Sucker & Brauer %.4g, %+.2f%%), drift %.2g, drag/weight %.4f\n",
      c.coupling.c_str(), out.cells_per_hradius, c.width_dh, c.height_dh, c.tau, c.substeps, out.velocity,
      out.re, out.cd, dennis_chang_cd(out.re), 100.0 * (out.cd / dennis_chang_cd(out.re) - 1.0),
      sucker_brauer_cd(out.re), 100.0 * (out.cd / sucker_brauer_cd(out.re) - 1.0), out.drift,
      out.drag_over_weight);
  return out;
}

// Grain of radius 1 mm (hydrodynamic 0.8 mm), density 1008 kg/m^3: Re ~ 20 in water.
SettlingCase light_disc(double dx, int substeps) { return {dx, 0.6, substeps, 1e-3, 1008.0, 3.0}; }

/// The 8- and 4-cells-per-r_h runs at 10 sub-steps serve two tests each: computed once.
const Settling& fine_light_disc() {
  static const Settling s = settle(light_disc(1e-4, 10));
  return s;
}
const Settling& coarse_light_disc() {
  static const Settling s = settle(light_disc(2e-4, 10));
  return s;
}

// Measured offset +4.77 % (2026-12-21, the tank of light_disc). A drag error of e shifts C_D / C_D,ref by ~e
// (drag ~ U^1.55 here, and the reference's own Re dependence takes back a third of the 1/U^2 in C_D), so a
// band of +-2.5 % around the offset fails a 5 % drag error either way (+9.8 % / -0.2 %, docs/VALIDATION.md)
// and keeps 5x the tank's measured share (< 0.5 %) and the velocity drift (0.4 %) inside.
TEST(Settling, DragKeepsItsMeasuredOffsetFromTheCylinderAtEightCellsPerHydrodynamicRadius) {
  const Settling& s = fine_light_disc();
  EXPECT_NEAR(s.cells_per_hradius, 8.0, 1e-9);
  EXPECT_LT(s.drift, 0.01) << "no terminal velocity";
  EXPECT_NEAR(s.drag_over_weight, 1.0, 0.02);
  EXPECT_LE(s.re, 40.0);
  constexpr double kMeasuredOffset = 0.0477, kBand = 0.025;
  EXPECT_NEAR(s.cd / dennis_chang_cd(s.re) - 1.0, kMeasuredOffset, kBand) << "Re " << s.re << " C_D " << s.cd;
  RecordProperty("reynolds", std::to_string(s.re));
  RecordProperty("cd", std::to_string(s.cd));
  RecordProperty("cd_reference", std::to_string(dennis_chang_cd(s.re)));
}

// The light disc coupled by moving interpolated bounce-back discs (water.coupling "ibb", lbmcore ibb.hpp)
// at 4 and 8 cells per hydrodynamic radius. Measured 2026-12-22: C_D +5.50 % (4 cells) and +4.24 % (8 cells)
// above Dennis & Chang (PSM: +5.98 %, +4.77 %); settling velocity at 4 cells +0.30 % above PSM's; the
// instantaneous drag / weight at the end 1.095 (4 cells), 1.016 (8 cells): the force jitters as the disc
// crosses nodes while the velocity stays steady (drift 0.3 %). Asserted: a terminal velocity (drift < 1 %),
// the 8-cell offset within the band of the PSM test (+-2.5 %) around its measured value, the offset shrinking
// under refinement, and the velocity within 1 % of PSM's.
TEST(Settling, IbbDiscConvergesTowardTheCylinderAndAgreesWithPsm) {
  Settling ibb[2];
  for (int k = 0; k < 2; ++k) {
    SettlingCase c = light_disc(k == 0 ? 2e-4 : 1e-4, 10);
    c.coupling = "ibb";
    ibb[k] = settle(c);
    EXPECT_LT(ibb[k].drift, 0.01) << "no terminal velocity, " << ibb[k].cells_per_hradius << " cells per r_h";
  }
  const double offset4 = ibb[0].cd / dennis_chang_cd(ibb[0].re) - 1.0;
  const double offset8 = ibb[1].cd / dennis_chang_cd(ibb[1].re) - 1.0;
  constexpr double kMeasuredOffset = 0.0424, kBand = 0.025;
  EXPECT_NEAR(offset8, kMeasuredOffset, kBand);
  EXPECT_LT(std::abs(offset8), std::abs(offset4));
  EXPECT_NEAR(ibb[0].velocity / coarse_light_disc().velocity, 1.0, 0.01);
  RecordProperty("cd_deviation_4_cells", std::to_string(offset4));
  RecordProperty("cd_deviation_8_cells", std::to_string(offset8));
}

// The same disc at 4 cells per hydrodynamic radius, DEM step halved (20 instead of 10 sub-steps).
TEST(Settling, HalvingTheDemStepChangesTheSettlingVelocityByUnderOnePercent) {
  const Settling& a = coarse_light_disc();
  const Settling b = settle(light_disc(2e-4, 20));
  EXPECT_LT(std::abs(b.velocity / a.velocity - 1.0), 0.01) << a.velocity << " vs " << b.velocity;
}

// dx/2 and dt/4 at the same tau: 4 -> 8 cells per hydrodynamic radius.
TEST(Settling, RefiningTheFluidGridChangesTheSettlingVelocityByUnderThreePercent) {
  const Settling& coarse = coarse_light_disc();
  const Settling& fine = fine_light_disc();
  EXPECT_LE(fine.re, 40.0);
  EXPECT_LT(std::abs(coarse.velocity / fine.velocity - 1.0), 0.03)
      << coarse.velocity << " vs " << fine.velocity;
  RecordProperty("relative_change", std::to_string(coarse.velocity / fine.velocity - 1.0));
}

// The paper's operating point: dx = 0.1 mm, tau = 0.504, MRT, a sand grain of r = 0.5 mm (4 cells per
// hydrodynamic radius). Re is ~126 here, beyond the steady regime (the wake sheds above Re ~ 47; Williamson
// 1996, Annu. Rev. Fluid Mech. 28, 477), so the reference is Sucker & Brauer's correlation of measured mean
// drag (1.396 at Re 126) rather than the steady solutions. Measured 2026-12-21: C_D 1.275, -8.7 %; asserted
// within 1.5x that, 13 %, which covers the 1 % velocity drift of the shedding disc. A drag 5 % too low
// (C_D ~ -13.3 %) fails it.
TEST(Settling, PaperOperatingPointDragMatchesTheUnsteadyCylinderCorrelation) {
  SettlingCase c{1e-4, 0.504, 10, 0.5e-3, 2650.0, 0.2, 50.0};
  const Settling s = settle(c);
  ASSERT_TRUE(std::isfinite(s.velocity));
  EXPECT_LT(s.drift, 0.02);
  EXPECT_GT(s.re, 100.0);
  EXPECT_LT(s.re, 160.0);
  EXPECT_NEAR(s.cd / sucker_brauer_cd(s.re), 1.0, 1.5 * 0.087) << "Re " << s.re << " C_D " << s.cd;
  RecordProperty("reynolds", std::to_string(s.re));
  RecordProperty("cd", std::to_string(s.cd));
  RecordProperty("cd_deviation_from_sucker_brauer", std::to_string(s.cd / sucker_brauer_cd(s.re) - 1.0));
}

}  // namespace
}  // namespace runout
