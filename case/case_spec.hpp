// The collapse case: what a researcher writes (five required fields), every default with its source, and
// the validation that turns bad input into one clear error. The parameter table in case_spec.cpp is the
// single place where defaults, units, limits and provenance live; docs/CASE.md is generated from it
// (`runout case-doc`).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "case/measure.hpp"

namespace runout {

enum class Fluid { none, water };
enum class RadiusDistribution { beta, uniform };

/// The contact law: "tsuji" (ours: the same restitution for every pair of sizes, a tangential spring with
/// history, rolling resistance) or "paper_code" (the authors' law as their code computes it: constant normal
/// damping, a purely viscous tangential force capped at mu fn, no rolling resistance; contact_law.hpp).
enum class ContactModel { tsuji, paper_code };

/// Contact law parameters of one kind of contact (grain-grain or grain-wall), per metre of depth.
struct ContactParams {
  double kn;                        // normal spring stiffness [N/m]
  double kt;                        // tangential spring stiffness [N/m]
  double friction_deg;              // Coulomb friction angle [deg]
  double restitution;               // normal coefficient of restitution, the same for every pair of sizes
  double tangential_damping_ratio;  // tangential damping / normal damping
  double rolling_friction;          // rolling resistance coefficient (0 = no rolling resistance)
  double rolling_stiffness;         // rolling spring stiffness of the SDS model [N/m]
  ContactModel model;               // the law; the five fields above are tsuji's, the two below paper_code's
  double normal_damping;            // paper_code: constant normal damping coefficient eta_n [N s/m^2]
  double tangential_damping;        // paper_code: tangential viscous coefficient eta_t [N s/m^2]
};

/// Fully resolved case (all defaults filled in). Built only by resolve_case(), so it is always valid.
struct CaseSpec {
  // required
  double volume_cm3;    // column area per metre of depth, in cm^3 (1 m depth)
  double aspect_ratio;  // a = H_i / L_i
  Fluid fluid;
  std::uint32_t seed;
  double t_end_tau_c;  // simulated time after gate removal, in units of tau_c

  struct Grains {
    double r_min, r_max;  // radius bounds at scale 1 [m]
    RadiusDistribution distribution;
    double beta_a, beta_b;
    double density;  // [kg/m^3]
    double scale;    // grain-scale factor: radii multiplied, column kept
  } grains;

  ContactParams contact;
  ContactParams walls;

  struct Dem {
    double dt_factor;   // dt = dt_factor * contact time of the smallest pair
    double skin_radii;  // neighbour skin in units of the largest radius
    double gravity;     // [m/s^2]
    bool rotation;      // grains rotate under contact torques (fix nve/sphere); false: fix nve, no spin
    double velocity_perturbation_m_s;  // t = 0 kick per velocity component, uniform in [-this, this]; 0 off
  } dem;

  struct Deposition {
    double overfill_diameters;            // deposit this far above H_i before trimming, in max diameters
    double compaction_damping_per_tau_c;  // viscous damping rate of the frictionless compaction
    double compaction_time_tau_c;         // its duration
    double relax_ke_threshold;            // relaxation ends when KE / E_0 stays below this...
    double relax_hold_tau_c;              // ...for this long
    double relax_max_tau_c;               // and in any case after this long
  } deposition;

  /// A column read from a grain list (column.from_file) instead of deposited: no deposition, compaction,
  /// relaxation or gate; L_i and H_i from the grains' bounding box measured from the walls (x, y >= 0).
  struct Column {
    bool from_file = false;
    std::string path;    // as given (relative paths: to the working directory of the runout command)
    std::string sha256;  // of the file's bytes: part of the run id and of the prepared column's key
    double length = 0.0, height = 0.0;  // bounding box from the walls: max(x + r), max(y + r) [m]
  } column;

  struct Domain {
    double length_factor;  // right end wall at length_factor * L_i
    double height_factor;  // domain top at height_factor * H_i
  } domain;

  /// Submerged runs (fluid water) only; value-initialised (zeros, empty strings) for a dry case. The
  /// defaults live in the parameter table alone (case_spec.cpp).
  struct Water {
    double density;                  // rho_w [kg/m^3]
    double viscosity;                // nu [m^2/s]
    double dx;                       // lattice spacing [m]
    double tau;                      // relaxation time (unless target_lattice_velocity > 0)
    double target_lattice_velocity;  // > 0: tau derived from it and umax
    double umax_factor;              // expected peak speed / sqrt(g' H_i)
    std::string collision;           // "mrt", "trt" or "bgk"
    bool les;                        // Smagorinsky LES on
    double smagorinsky;              // Smagorinsky constant
    double hradius;                  // hydrodynamic radius factor
    std::string weighting;           // PSM weighting: "nt" or "linear"
    bool paper_tank;                 // the authors' 0.78 m x 0.23 m tank instead of the sized one
    double length_factor;            // sized tank [L_i]
    double depth_factor;             // sized tank [H_i]
    double rest_tau_c;               // coupled rest before the gate opens
    int substeps;                    // 0: derived
    int check_interval;              // fluid steps
    std::vector<double> vti_times_tau_c;
    double failure_plane_deg;
    std::string precision;  // population storage: "f64" or "f32"
    bool buoyancy;          // the fix adds rho_w pi r^2 g per grain; false: full weight (the authors' runs)
    std::string coupling;   // "psm" (partially saturated cells) or "ibb" (interpolated bounce-back)
  } water;

  struct Output {
    double sample_interval_tau_c;
    std::vector<double> profile_times_tau_c;
    double profile_dx_diameters;
    double dump_interval_tau_c;
    double checkpoint_interval_tau_c;        // 0: no checkpoints
    std::vector<double> grain_states_tau_c;  // per-grain state files (OUT/grain_states/), for crosscheck
  } output;

  struct Stop {
    double settle_ke_threshold;  // KE of the main mass / E_0
    double settle_hold_tau_c;
    double settle_after_tau_c;
  } stop;

  struct Measure {
    int front_min_contacts;
    double contact_gap_tolerance;
    double aoa_time_tau_c;
    double aoa_skip_diameters;
    double aoa_window_diameters;
    measure::FroudeConstruction froude;  // window and averaging of the Froude number (docs/METRICS.md)
  } measure;
};

/// Validates `input` against the parameter table, fills defaults and returns the resolved case as JSON
/// (keys sorted, every parameter present). Throws InputError naming the JSON path and the value.
nlohmann::json resolve_case_json(const nlohmann::json& input);

/// The typed case from the output of resolve_case_json (already validated).
CaseSpec case_from_resolved(const nlohmann::json& resolved);

/// resolve_case_json + case_from_resolved.
CaseSpec resolve_case(const nlohmann::json& input);

/// Parses a case file; malformed JSON is an InputError naming the file, line and column.
nlohmann::json read_json_file(const std::string& path);

/// Markdown table of every parameter: path, default, unit, limits, source, meaning.
std::string case_parameter_doc();

/// The gravity that drives the grains: g (1 - rho_w / rho_s) submerged with buoyancy, else g [m/s^2].
double driving_gravity(const CaseSpec& spec);

/// Quantities derived from a case, never typed by a user.
struct CaseGeometry {
  double area;           // column area [m^2 per m]
  double L_i, H_i;       // initial column length and height [m]
  double tau_c;          // sqrt(H_i / g) [s]
  double r_min, r_max;   // scaled radius bounds [m]
  double mean_radius;    // expected radius of the distribution [m]
  double mean_diameter;  // 2 * mean_radius [m]
};
CaseGeometry case_geometry(const CaseSpec& spec);

}  // namespace runout
