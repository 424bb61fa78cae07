// The cross-check of two grain states at one time (issue 16, point 3): ours (OUT/grain_states/*.csv,
// output.grain_states_tau_c) against the authors' (their code's 28-column grain state, e.g. their published
// 3 tau_c state dcrR-v1_3tc.dat). Pure functions on plain arrays (no LAMMPS): readers, the front by both
// contact definitions, the furthest grain, KE / E_0, the grain speeds' quantiles and KS distance, the mean
// hydrodynamic force near the front, and the Froude number over a grid of constructions. Definitions:
// docs/METRICS.md, "Cross-check of two states".
#pragma once

#include <string>
#include <vector>

#include "case/measure.hpp"

namespace runout::crosscheck {

/// One grain state, SI, per metre of depth.
struct State {
  std::vector<double> x, y, r, vx, vy, omega, fx, fy;  // fx, fy: hydrodynamic force [N/m] (0 if unknown)
  std::size_t size() const { return x.size(); }
  std::vector<measure::Disc> discs() const;
};

/// Reads a state: our CSV (a header naming x_m, y_m, r_m, vx_m_s, vy_m_s, and optionally omega_rad_s,
/// fx_hydro_N_m, fy_hydro_N_m) or the authors' grain state (28 whitespace-separated numbers per line, SI:
/// i r x1 x2 x3 v1 v2 v3 a1 a2 a3 fhf1 fhf2 fhf3 ...). Throws InputError naming the file, the line and the
/// value (a missing column, a non-number, r <= 0, an empty file).
State read_state(const std::string& path);

/// The column the states started from: L_i = max(x + r), H_i = max(y + r) (from the walls, as
/// column.from_file measures them), E_0 = sum m g y with the full weight (the authors' runs have no
/// buoyancy), the mean diameter.
struct Initial {
  double L_i = 0.0, H_i = 0.0, E_0 = 0.0, mean_diameter = 0.0;
};
Initial initial_of(const State& s, double density, double g);

/// Contact counts. `grains` and `walls` by strict overlap (|c_i - c_j| < r_i + r_j; base and left wall:
/// y < r, x < r), the authors' code's test behind its z (which counts higher-index neighbours plus walls;
/// thresholded at 3 the same grains qualify at the front). `main` and `main_grains` (grain neighbours inside
/// the main mass, the largest contact-connected cluster) as our runout metric counts them, with
/// measure.contact_gap_tolerance: on the authors' 3 tau_c state the strict count gives a main-mass front of
/// 0.062 L_i, the tolerant one 0.193 L_i (its leading grains touch to within a micrometre).
struct Contacts {
  std::vector<int> grains, main_grains, walls;
  std::vector<bool> main;
};
Contacts count_contacts(const State& s, double gap_tolerance);

/// Quantiles (linear interpolation between order statistics, q in [0, 1]) and the two-sample
/// Kolmogorov-Smirnov distance sup |F_a - F_b|.
double quantile(std::vector<double> v, double q);
double ks_distance(std::vector<double> a, std::vector<double> b);

struct Options {
  double density = 2650.0, rho_w = 1000.0, g = 9.81;
  double force_window_diameters = 15.0;  // window behind the front for the mean hydrodynamic force
  double gap_tolerance = 1e-3;           // measure.contact_gap_tolerance: the main mass and its front
};

/// What the cross-check reports of one state (lengths normalised (x - L_i) / L_i).
struct Summary {
  std::size_t grains = 0;
  double front_walls = 0.0;  // furthest x + r of a grain with >= 3 contacts, grains + walls counted
  double front_main = 0.0;   // ... with >= 3 grain contacts in the main mass (our runout metric)
  double furthest = 0.0;     // furthest x + r of any grain
  double ke_norm = 0.0;      // KE / E_0 (translation + spin of discs, E_0 full weight)
  double speed_q10 = 0.0, speed_q50 = 0.0, speed_q90 = 0.0, speed_q99 = 0.0;  // [m/s]
  double front_fx = 0.0, front_fy = 0.0;  // mean hydrodynamic force of the front-window grains [N/m]
  std::size_t front_grains = 0;           // grains in that window
  std::vector<double> speeds;             // every grain's speed [m/s]
};
Summary summarise(const State& s, const Initial& ini, const Options& o);

/// Fr_d of one state by a construction (measure::front_froude at the flow front of the contact front with
/// measure.contact_gap_tolerance, as a run measures it).
measure::FroudeSample froude_of(const State& s, const Initial& ini, const measure::FroudeConstruction& c,
                                const Options& o);

/// The constructions reported: windows 5, 10, 15, 20, 30, 40 d x U (mean, front_grain, max,
/// mass_weighted) x H (mean, max, rear) x density ratio (mixture, reduced).
std::vector<measure::FroudeConstruction> froude_grid();
std::string to_string(measure::FroudeVelocity v);
std::string to_string(measure::FroudeHeight h);

}  // namespace runout::crosscheck
