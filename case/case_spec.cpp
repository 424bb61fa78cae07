#include "case/case_spec.hpp"

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "case/column_file.hpp"
#include "case/contact_law.hpp"
#include "case/grain_sizes.hpp"
#include "common/errors.hpp"
#include "common/json_file.hpp"
#include "common/math_constants.hpp"
#include "common/param_table.hpp"
#include "lammps-fix/lbm_psm_params.hpp"

namespace runout {
namespace {

using nlohmann::json;

// The case's parameter table, one function per group. Sources (docs/SOURCES.md says what each fact is and
// where it stands): [paper] Wang, Hosseini & Kumar, "Effect of initial volume on the run-out behavior of
// submerged granular columns", section "Simulation setup"; [authors' code] their public LBM-DEM code
// (cb-geo/2d-lbm-dem, src/main.c); [authors' data] their public post-processing data; [ours] a choice of this
// project, justified in the meaning column and docs/CASE.md.

// The authors' contact law (contact.model "paper_code"; cb-geo/2d-lbm-dem, src/main.c: kg, nug, kt, dt, km,
// num, ktm, mumb). Their forces act on per-metre masses rho pi r^2, as ours: the numbers carry over unchanged
// (case/dem_setup.cpp says how each lands in LAMMPS's words).
constexpr double kAuthorsNormalDamping = 64.0;           // nug [N s/m^2]
constexpr double kAuthorsTangentialDamping = 1.11;       // kt dt = 1e6 N/m^2 x 1.11e-6 s (dt_LBM / 12)
constexpr double kAuthorsWallKn = 3.0e6;                 // km [N/m^2]
constexpr double kAuthorsWallNormalDamping = 87.0;       // num [N s/m^2]
constexpr double kAuthorsWallTangentialDamping = 2.0e6;  // ktm (force_WallB: ft = ktm vt, no dt)
constexpr double kAuthorsWallFriction = 0.466;           // mumb = mum

/// The five fields a researcher writes: no defaults.
void add_required(std::vector<Param>& t) {
  t.push_back(param("volume_cm3", ParamKind::number)
                  .bounds(0, kUnbounded, true)
                  .doc("cm^3 (per m depth)", "[paper] 10,000-60,000", "column area x 1 m of depth"));
  t.push_back(
      param("aspect_ratio", ParamKind::number).bounds(0, 20, true).doc("1", "[paper] 0.2", "a = H_i / L_i"));
  t.push_back(param("fluid", ParamKind::choice)
                  .one_of({"none", "water"})
                  .doc("", "[paper] dry and submerged",
                       "\"none\": dry collapse; \"water\": submerged (needs the LBM coupling)"));
  t.push_back(
      param("seed", ParamKind::integer)
          .bounds(0, 2147483647.0)
          .doc("1", "[ours]", "seeds the grain sizes and the deposition; the only source of randomness"));
  t.push_back(param("t_end_tau_c", ParamKind::number)
                  .bounds(0, 1e4, true)
                  .doc("tau_c", "[paper] figures run to ~10 tau_c",
                       "simulated time after gate removal (the run may stop earlier when settled)"));
}

/// The fields `model` "paper_code" sets where the case leaves them out (the authors' code, docs/CASE.md
/// "Model presets"); the water group's only for a submerged case.
struct PresetField {
  const char* path;
  json value;
};
const std::vector<PresetField>& paper_code_preset() {
  static const std::vector<PresetField> fields = {
      {"contact.model", "paper_code"},
      {"contact.rotation",
       "suppressed"},  // closer to their run-out than LAMMPS's contact torque (docs/CASE.md)
      {"water.buoyancy", false},
      {"water.coupling", "ibb"},
      {"water.hydrodynamic_radius_factor", 0.85},
      {"water.les", "none"},
      {"water.tank", "paper"},
      {"water.rest_tau_c", 0.0},
  };
  return fields;
}

/// The preset's fields as the table's text: "contact.model paper_code, ..., water.rest_tau_c 0".
std::string preset_text(const std::vector<PresetField>& fields) {
  std::string text;
  for (const PresetField& f : fields) {
    if (!text.empty()) text += ", ";
    text += std::string(f.path) + " " + (f.value.is_string() ? f.value.get<std::string>() : f.value.dump());
  }
  return text;
}

/// The model preset (issue 16): one field that sets a consistent group of the fields below.
void add_model(std::vector<Param>& t) {
  t.push_back(param("model", ParamKind::choice, "physical")
                  .one_of({"physical", "paper_code"})
                  .doc("", "[ours] physical; [authors' code] paper_code",
                       "\"physical\": the defaults below (left out of the resolved case and the run id). "
                       "\"paper_code\": the authors' code as it ran, as defaults for the fields a case does "
                       "not set: " +
                           preset_text(paper_code_preset()) +
                           " (the water.* ones in a submerged case); the resolved case lists each of them. "
                           "Their time steps (dx = r_min / 5, tau 0.504, the DEM step by their rule) are the "
                           "derived defaults already (docs/CASE.md, \"Model presets\")"));
}

/// Grain sizes and density.
void add_grains(std::vector<Param>& t) {
  t.push_back(param("grains.r_min_m", ParamKind::number, 0.5e-3)
                  .bounds(0, kUnbounded, true)
                  .doc("m", "[paper] minimum 0.5 mm", "smallest grain radius at scale 1"));
  t.push_back(param("grains.r_max_m", ParamKind::number, 0.9e-3)
                  .bounds(0, kUnbounded, true)
                  .doc("m", "[paper] maximum 0.9 mm", "largest grain radius at scale 1 (>= r_min_m)"));
  t.push_back(
      param("grains.distribution", ParamKind::choice, "beta")
          .one_of({"beta", "uniform"})
          .doc("", "[authors' code] grain generator: beta(4,4)", "radius distribution on [r_min, r_max]"));
  t.push_back(param("grains.beta_a", ParamKind::number, 4.0)
                  .bounds(0, 1000, true)
                  .doc("1", "[authors' code] beta(4,4)", "first shape parameter of the beta distribution"));
  t.push_back(param("grains.beta_b", ParamKind::number, 4.0)
                  .bounds(0, 1000, true)
                  .doc("1", "[authors' code] beta(4,4)", "second shape parameter of the beta distribution"));
  t.push_back(param("grains.density_kg_m3", ParamKind::number, 2650.0)
                  .bounds(0, kUnbounded, true)
                  .doc("kg/m^3", "[paper] 2650", "grain density; disc mass per metre m = rho pi r^2"));
  t.push_back(param("grains.scale", ParamKind::number, 1.0)
                  .bounds(0, 100, true)
                  .doc("1", "[ours] 1 = paper grains",
                       "grain-scale factor: radii multiplied, column size kept (fewer, larger grains; see "
                       "docs/CASE.md)"));
}

/// The source and the meaning of one row.
struct RowText {
  const char* source;
  const char* meaning;
};

/// Grain-grain ("contact") and grain-wall ("walls") contacts share their seven parameters with their defaults
/// and limits; each group has its own sources and meanings, in the order of the rows.
void add_contact_group(std::vector<Param>& t, const std::string& group, const std::array<RowText, 7>& text) {
  const std::string g = group + ".";
  t.push_back(param(g + "kn_N_m", ParamKind::number, 1.6e6)
                  .bounds(0, kUnbounded, true)
                  .doc("N/m", text[0].source, text[0].meaning));
  t.push_back(param(g + "kt_N_m", ParamKind::number, 1.0e6)
                  .bounds(0, kUnbounded)
                  .doc("N/m", text[1].source, text[1].meaning));
  t.push_back(param(g + "friction_deg", ParamKind::number, 28.0)
                  .bounds(0, 90, false, true)
                  .doc("deg", text[2].source, text[2].meaning));
  t.push_back(param(g + "restitution", ParamKind::number, 0.26)
                  .bounds(0, 1, true)
                  .doc("1", text[3].source, text[3].meaning));
  t.push_back(param(g + "tangential_damping_ratio", ParamKind::number, 0.5)
                  .bounds(0, 10)
                  .doc("1", text[4].source, text[4].meaning));
  t.push_back(param(g + "rolling_friction", ParamKind::number, 0.01)
                  .bounds(0, 10)
                  .doc("1", text[5].source, text[5].meaning));
  t.push_back(param(g + "rolling_stiffness_N_m", ParamKind::number, 1.0e6)
                  .bounds(0, kUnbounded, true)
                  .doc("N/m", text[6].source, text[6].meaning));
}

void add_contact(std::vector<Param>& t) {
  add_contact_group(
      t, "contact",
      {{{"[paper] 1.6e6", "normal spring stiffness per metre of depth"},
        {"[authors' code] 1.0e6", "tangential spring stiffness"},
        {"[paper] 28", "Coulomb friction angle, mu = tan(angle)"},
        {"[paper] 0.26",
         "normal restitution, the same for every pair of sizes (Tsuji-form damping, see contact_law.hpp)"},
        {"[ours] LAMMPS gran/hooke default gamma_t = gamma_n / 2", "tangential / normal damping coefficient"},
        {"[authors' code] 0.01", "rolling resistance coefficient (0 disables it)"},
        {"[ours] equal to kt", "rolling spring stiffness of LAMMPS's SDS rolling model"}}});
  t.push_back(
      param("contact.model", ParamKind::choice, "tsuji")
          .one_of({"tsuji", "paper_code"})
          .doc("", "[ours] tsuji; [authors' code] paper_code",
               "contact law of grains and walls. \"tsuji\": the restitution, kt, tangential damping "
               "ratio and rolling rows above (the default, left out of the resolved case and the run "
               "id). \"paper_code\": the authors' law as coded: Fn = kn dn - eta_n vn clipped at >= 0 "
               "(constant damping: the restitution depends on the pair's size), a purely viscous "
               "tangential force eta_t vt capped at mu Fn, no spring, no history, no rolling "
               "resistance; walls.kn_N_m 3e6 and walls.friction_deg atan(0.466) unless given; the "
               "tsuji-only rows are then refused and left out (docs/CASE.md, \"Contact laws\")"));
  t.push_back(param("contact.normal_damping_N_s_m2", ParamKind::number, kAuthorsNormalDamping)
                  .bounds(0, kUnbounded, true)
                  .doc("N s/m^2", "[authors' code] nug = 64",
                       "paper_code only: constant normal damping coefficient eta_n of grain pairs, per metre "
                       "of depth (restitution ~0.18 for two 0.5 mm discs, 0.37 for two 1 mm discs, the "
                       "clipping included)"));
  t.push_back(param("contact.tangential_damping_N_s_m2", ParamKind::number, kAuthorsTangentialDamping)
                  .bounds(0, kUnbounded)
                  .doc("N s/m^2", "[authors' code] kt x dt_DEM = 1e6 x 1.11e-6",
                       "paper_code only: viscous tangential coefficient eta_t of grain pairs (Ft = eta_t vt, "
                       "capped at mu Fn)"));
  t.push_back(
      param("contact.rotation", ParamKind::choice, "contact")
          .one_of({"contact", "suppressed"})
          .doc("", "[ours] contact; [authors' code] contact torques ~0",
               "\"contact\": grains spin under LAMMPS's contact torques r x Ft (the default, left out "
               "of the resolved case and the run id); \"suppressed\": grains do not rotate (fix nve "
               "instead of nve/sphere), closer to the authors' tiny one-signed torque"));
}

void add_walls(std::vector<Param>& t) {
  add_contact_group(
      t, "walls",
      {{{"[paper] 1.6e6 (authors' code: 3e6)", "normal stiffness of base, left wall and gate contacts"},
        {"[authors' code] 1.0e6", "tangential stiffness of wall contacts"},
        {"[paper] 28 (authors' code: 25)", "friction angle of the base and walls"},
        {"[paper] 0.26", "restitution of grain-wall contacts"},
        {"[ours] as contact", "tangential / normal damping of wall contacts"},
        {"[authors' code] 0.01", "rolling resistance of wall contacts"},
        {"[ours] equal to kt", "rolling spring stiffness of wall contacts"}}});
  t.push_back(param("walls.normal_damping_N_s_m2", ParamKind::number, kAuthorsWallNormalDamping)
                  .bounds(0, kUnbounded, true)
                  .doc("N s/m^2", "[authors' code] num = 87",
                       "paper_code only: constant normal damping of wall contacts (base, left wall, end wall "
                       "and gate)"));
  t.push_back(
      param("walls.tangential_damping_N_s_m2", ParamKind::number, kAuthorsWallTangentialDamping)
          .bounds(0, kUnbounded)
          .doc("N s/m^2", "[authors' code] ktm = 2e6 (no dt)",
               "paper_code only: viscous tangential coefficient of wall contacts: so large that a grain "
               "sliding faster than mu Fn / eta_t (~1e-7 m/s) is at its Coulomb limit, as on their base"));
}

/// The DEM integration.
void add_dem(std::vector<Param>& t) {
  t.push_back(param("dem.dt_factor", ParamKind::number)
                  .bounds(0, 0.2, true)
                  .derive()
                  .doc("1", "[authors' code] dt_max = pi r_min sqrt(pi rho / kn) / 100",
                       "DEM step / contact time of the smallest pair; default derived from the authors' rule "
                       "(= 0.01 sqrt(2) sqrt(1 - zeta^2), 0.0130 at e = 0.26)"));
  t.push_back(
      param("dem.skin_radii", ParamKind::number, 0.5)
          .bounds(0, 10, true)
          .doc("r_max", "[ours]", "neighbour-list skin in units of the largest radius (performance only)"));
  t.push_back(param("dem.gravity_m_s2", ParamKind::number, 9.81)
                  .bounds(0, kUnbounded, true)
                  .doc("m/s^2", "[paper] g", "gravity"));
  t.push_back(
      param("dem.velocity_perturbation_m_s", ParamKind::number, 0.0)
          .bounds(0, 1e-3)
          .doc("m/s", "[ours] chaos floor (issue 16)",
               "at t = 0 each velocity component of each grain is shifted by a uniform random amount in "
               "[-this, this], drawn from the case's seed per grain tag (rank-count independent): the spread "
               "of runs that differ only by ~1e-9 m/s measures the chaos floor of a comparison (0: off, "
               "left out of the resolved case and the run id)"));
}

/// Preparation of the column: deposition, compaction and relaxation behind the gate.
void add_deposition(std::vector<Param>& t) {
  t.push_back(param("deposition.overfill_diameters", ParamKind::number, 3.0)
                  .bounds(0, 100)
                  .doc("2 r_max", "[ours]",
                       "grains are deposited this far above H_i, then those above H_i are removed (flat, "
                       "trimmed top)"));
  t.push_back(
      param("deposition.compaction_damping_per_tau_c", ParamKind::number, 10.0)
          .bounds(0, 1e4)
          .doc("1/tau_c", "[ours]",
               "viscous damping rate (fix viscous, mean disc mass) during the frictionless compaction only: "
               "it removes sloshing of frictionless grains; the collapse itself never sees it"));
  t.push_back(
      param("deposition.compaction_time_tau_c", ParamKind::number, 1.0)
          .bounds(0, 1000)
          .doc("tau_c", "[ours]",
               "duration of the frictionless, damped compaction of the deposit (frictionless packings creep "
               "toward random close packing without a sharp end, so it runs a fixed time)"));
  t.push_back(param("deposition.relax_ke_threshold", ParamKind::number, 1e-7)
                  .bounds(0, 1, true)
                  .doc("E_0", "[ours]",
                       "relaxation with friction (gate closed) ends when KE / E_0 stays below this"));
  t.push_back(param("deposition.relax_hold_tau_c", ParamKind::number, 0.2)
                  .bounds(0, 100)
                  .doc("tau_c", "[ours]", "for this long"));
  t.push_back(param("deposition.relax_max_tau_c", ParamKind::number, 3.0)
                  .bounds(0, 1000, true)
                  .doc("tau_c", "[ours]", "upper bound on the relaxation time"));
}

/// A column from a file instead of the deposition (case/column_file.hpp).
void add_column(std::vector<Param>& t) {
  t.push_back(param("column.from_file", ParamKind::text, "")
                  .doc("path", "[ours]; [authors' data] their t = 0 column",
                       "grain list to start from instead of the deposition: a CSV with a header x,y,r (m), "
                       "the authors' grain state (28 columns, SI) or their sample file (comment, count, "
                       "\"r x y;\" in mm). No deposition, compaction, relaxation, coupled rest or gate: the "
                       "collapse starts from the file, grains at rest. L_i and H_i: the grains' bounding box "
                       "from the walls, max(x + r) and max(y + r). \"\" (default): deposition, and no column "
                       "group in the resolved case (docs/CASE.md, \"A column from a file\")"));
  t.push_back(
      param("column.sha256", ParamKind::text)
          .derive()
          .doc("", "[ours]",
               "SHA-256 of the file's bytes, filled in: part of the run id and of the prepared "
               "column's key (a changed file is another run); when given, the file must still have it"));
  t.push_back(param("column.length_m", ParamKind::number)
                  .derive()
                  .doc("m", "[ours]", "the file's L_i, max(x + r), filled in (given: must agree)"));
  t.push_back(param("column.height_m", ParamKind::number)
                  .derive()
                  .doc("m", "[ours]", "the file's H_i, max(y + r), filled in (given: must agree)"));
}

/// The dry simulation box.
void add_domain(std::vector<Param>& t) {
  t.push_back(
      param("domain.length_factor", ParamKind::number, 3.0)
          .bounds(1, 1000, true)
          .doc("L_i", "[ours]", "end wall at this multiple of L_i (dry run-out at a = 0.2 is ~0.3 L_i)"));
  t.push_back(param("domain.height_factor", ParamKind::number, 3.0)
                  .bounds(1, 1000, true)
                  .doc("H_i", "[ours]", "top of the simulation box"));
}

/// Submerged runs only (fluid "water"); a dry case has no water group (docs/CASE.md). The parameters that
/// pass straight to fix lbm/psm (density, viscosity, Smagorinsky constant, hydrodynamic radius) take their
/// default from the fix's keyword table (lammps-fix/lbm_psm_params.cpp), so that each value is typed once.
void add_water(std::vector<Param>& t) {
  const LbmPsmParams& fix = lbm_psm_defaults();
  t.push_back(param("water.density_kg_m3", ParamKind::number, fix.rho)
                  .bounds(0, kUnbounded, true)
                  .doc("kg/m^3", "[paper] water", "fluid density rho_w"));
  t.push_back(param("water.viscosity_m2_s", ParamKind::number, fix.nu)
                  .bounds(0, kUnbounded, true)
                  .doc("m^2/s", "[paper] water", "kinematic viscosity nu"));
  t.push_back(param("water.dx_m", ParamKind::number)
                  .bounds(0, kUnbounded, true)
                  .derive()
                  .doc("m", "[authors' code] 0.1 mm = r_min / 5",
                       "lattice spacing; default derived: grains.r_min_m x grains.scale / 5 (the paper's 5 "
                       "cells per smallest radius at every grain scale: 0.1 mm at scale 1)"));
  t.push_back(param("water.tau", ParamKind::number, 0.504)
                  .bounds(0.5, 10, true)
                  .doc("1", "[authors' code] 0.504",
                       "relaxation time; the fluid step is (tau - 1/2) dx^2 / (3 nu) (ignored when "
                       "target_lattice_velocity > 0)"));
  t.push_back(param("water.target_lattice_velocity", ParamKind::number, 0.0)
                  .bounds(0, 0.3)
                  .doc("1", "[ours]",
                       "when > 0: the fluid step maps the expected peak speed (umax_factor sqrt(g' H_i)) to "
                       "this lattice velocity and tau follows (coarse grids, where tau 0.504 would give "
                       "lattice speeds over the limit)"));
  t.push_back(param("water.umax_factor", ParamKind::number, 1.0)
                  .bounds(0, 100, true)
                  .doc("sqrt(g' H_i)", "[ours]",
                       "expected peak flow speed in units of sqrt(g (1 - rho_w/rho_s) H_i); its lattice "
                       "velocity must be within the operator's limit (checked at start)"));
  t.push_back(
      param("water.collision", ParamKind::choice, "mrt")
          .one_of({"mrt", "trt", "bgk"})
          .doc("", "[authors' code] MRT", "collision operator (MRT: Du et al. 2006 rates, as the authors)"));
  t.push_back(param("water.les", ParamKind::choice, "none")
                  .one_of({"none", "smagorinsky"})
                  .doc("", "[authors' code] none (Kumar's thesis: Smagorinsky)", "subgrid model"));
  t.push_back(
      param("water.smagorinsky_constant", ParamKind::number, fix.smagorinsky)
          .bounds(0, 1, true)
          .doc("1", "[ours] lbmcore's validated value", "Smagorinsky constant (with les \"smagorinsky\")"));
  t.push_back(param("water.hydrodynamic_radius_factor", ParamKind::number, fix.hradius)
                  .bounds(0, 1, true)
                  .doc("1", "[paper] 0.8 R (0.85 in the authors' code, with coupling \"ibb\")",
                       "hydrodynamic radius / grain radius, for either coupling (Kumar's thesis: run-out is "
                       "sensitive to it)"));
  t.push_back(param("water.psm_weighting", ParamKind::choice, "nt")
                  .one_of({"nt", "linear"})
                  .doc("", "[ours] lbmcore/README.md",
                       "PSM weighting: Noble-Torczynski (validated at tau 0.504) or linear"));
  t.push_back(
      param("water.coupling", ParamKind::choice, "psm")
          .one_of({"psm", "ibb"})
          .doc("", "[ours] psm; [authors' code] ibb",
               "grain-fluid coupling: \"psm\" partially saturated cells (the default, left out of the "
               "resolved case and the run id) or \"ibb\" moving discs by interpolated bounce-back, as "
               "the authors (two-grid kernel, slower; docs/VALIDATION.md, \"Moving discs by "
               "interpolated bounce-back\")"));
  t.push_back(param("water.precision", ParamKind::choice, "f64")
                  .one_of({"f64", "f32"})
                  .doc("", "[ours] lbmcore: double, or single storage of f - w (docs/VALIDATION.md)",
                       "population storage of the lattice, arithmetic in double either way (\"f64\", the "
                       "default, is left out of the resolved case and the run id)"));
  t.push_back(
      param("water.buoyancy", ParamKind::boolean, true)
          .doc("", "[ours] true; [authors' code] false in their published runs (mw never set)",
               "true: every grain feels its buoyant weight (the fix adds rho_w pi r^2 g upward); false: "
               "the full weight, as the authors' submerged runs did (their fluid has no gravity "
               "either); then the buoyant share of E_0 is 1 and umax scales with sqrt(g H_i). true, "
               "the default, is left out of the resolved case and the run id"));
  t.push_back(param("water.tank", ParamKind::choice, "sized")
                  .one_of({"sized", "paper"})
                  .doc("", "[paper] 0.78 m x 0.23 m; [ours] sized",
                       "\"sized\": closed tank length_factor L_i x depth_factor H_i; \"paper\": the authors' "
                       "closed 0.78 m x 0.23 m tank"));
  t.push_back(
      param("water.length_factor", ParamKind::number, 2.0)
          .bounds(1, 1000, true)
          .doc("L_i", "[ours]",
               "sized tank length (end wall for grains and fluid); dry run-out at a = 0.2 is ~0.3 L_i"));
  t.push_back(param("water.depth_factor", ParamKind::number, 2.0)
                  .bounds(1, 1000, true)
                  .doc("H_i", "[ours] the paper's tank is 2.1 H_i deep for 60,000 cm^3",
                       "sized tank depth (closed lid)"));
  t.push_back(param("water.rest_tau_c", ParamKind::number, 1.0)
                  .bounds(0, 1000)
                  .doc("tau_c", "[ours]",
                       "coupled rest before the gate opens: column and water settle together under the "
                       "grains' weight in water (buoyant, or full with buoyancy false); 0 for a column from "
                       "a file (no gate)"));
  t.push_back(
      param("water.substeps", ParamKind::integer, 0)
          .bounds(0, 100000)
          .doc("1", "[authors' code] 12 at the paper's point",
               "DEM steps per fluid step; 0: derived (fluid step / the contact-based DEM step, rounded up)"));
  t.push_back(param("water.check_interval", ParamKind::integer, 50)
                  .bounds(1, 1000000)
                  .doc("fluid steps", "[ours]",
                       "stability check (and largest lattice speed) every this many fluid steps"));
  t.push_back(param("water.vti_times_tau_c", ParamKind::number_list, json::array())
                  .bounds(0, 1e4)
                  .doc("tau_c", "[ours]",
                       "times after gate removal at which the fluid fields are written (OUT/fluid_<t>.vti)"));
  t.push_back(param("water.failure_plane_deg", ParamKind::number, 45.0)
                  .bounds(0, 90, true, true)
                  .doc("deg", "[paper] 45-50 deg from the base",
                       "failure plane from the gate foot for the pore pressure (docs/METRICS.md)"));
}

/// What a run writes.
void add_output(std::vector<Param>& t) {
  t.push_back(param("output.sample_interval_tau_c", ParamKind::number, 0.05)
                  .bounds(0, 100, true)
                  .doc("tau_c", "[ours]", "time-series interval"));
  t.push_back(
      param("output.profile_times_tau_c", ParamKind::number_list, json::array({0.0, 1.0, 3.0, 6.0, 9.0}))
          .bounds(0, 1e4)
          .doc("tau_c", "[paper] Figure 2 and 7 times",
               "times at which the free-surface profile is written"));
  t.push_back(param("output.profile_dx_diameters", ParamKind::number, 0.25)
                  .bounds(0, 100, true)
                  .doc("mean diameter", "[ours]", "sample spacing of the free-surface profile"));
  t.push_back(param("output.dump_interval_tau_c", ParamKind::number, 0.25)
                  .bounds(0, 100, true)
                  .doc("tau_c", "[ours]", "interval of LAMMPS dumps (only with --dump)"));
  t.push_back(
      param("output.checkpoint_interval_tau_c", ParamKind::number, 0.0)
          .bounds(0, kUnbounded)
          .doc("tau_c", "[ours]",
               "checkpoint of the collapse every this long, for `runout simulate --resume` (0: none, and "
               "then left out of the resolved case and the run id; docs/CASE.md, \"Checkpoints\")"));
  t.push_back(param("output.grain_states_tau_c", ParamKind::number_list, json::array())
                  .bounds(0, 1e4)
                  .doc("tau_c", "[ours] issue 16 cross-check",
                       "times at which every grain's state is written to OUT/grain_states/ (x, y, r, "
                       "velocities, spin, hydrodynamic force, contact counts; docs/METRICS.md) for `runout "
                       "crosscheck` ([]: none, left out of the resolved case and the run id)"));
}

/// When a run stops as settled.
void add_stop(std::vector<Param>& t) {
  t.push_back(param("stop.settle_ke_threshold", ParamKind::number, 1e-5)
                  .bounds(0, 1)
                  .doc("E_0", "[ours]",
                       "the run stops as settled when KE of the main mass (its grains with >= "
                       "front_min_contacts contacts) / E_0 stays below this (0 disables); 1e-4 is an rms "
                       "grain speed of 1% of sqrt(g H_i), a creep of ~0.3 d per tau_c"));
  t.push_back(param("stop.settle_hold_tau_c", ParamKind::number, 0.5)
                  .bounds(0, 1000, true)
                  .doc("tau_c", "[ours]", "for this long"));
  t.push_back(
      param("stop.settle_after_tau_c", ParamKind::number, 1.0)
          .bounds(0, 1000)
          .doc("tau_c", "[ours]", "settling is not tested before this time (the column starts at rest)"));
}

/// The measurements: front, main mass and angle of attack.
void add_measure(std::vector<Param>& t) {
  t.push_back(param("measure.front_min_contacts", ParamKind::integer, 3)
                  .bounds(1, 6)
                  .doc("1", "[paper] three contacts",
                       "a grain counts for the front with at least this many contacts to the main mass"));
  t.push_back(
      param("measure.contact_gap_tolerance", ParamKind::number, 1e-3)
          .bounds(0, 0.1)
          .doc("r_i + r_j", "[ours]",
               "discs closer than (r_i + r_j)(1 + this) count as in contact for the main mass and the front "
               "(resting contacts overlap by ~1e-5 d and flicker under residual vibration)"));
  t.push_back(param("measure.aoa_time_tau_c", ParamKind::number, 3.0)
                  .bounds(0, 1e4)
                  .doc("tau_c", "[paper] Table 1", "time of the angle-of-attack measurement"));
  t.push_back(param("measure.aoa_skip_diameters", ParamKind::number, 3.0)
                  .bounds(0, 1000)
                  .doc("mean diameter", "[ours]",
                       "angle-of-attack chords start this far behind the front (the tip is one grain)"));
  t.push_back(param("measure.aoa_window_diameters", ParamKind::number, 15.0)
                  .bounds(0, 1000, true)
                  .doc("mean diameter", "[authors' data] front window ~15 d",
                       "angle-of-attack chords end this far behind the front"));
  // The Froude construction (issue 16, point 7): defaults are the construction every earlier run used, left
  // out of the resolved case and the run id at their default.
  t.push_back(param("measure.froude_window_diameters", ParamKind::number, 15.0)
                  .bounds(0, 1000, true)
                  .doc("mean diameter", "[authors' data] front window ~15 d",
                       "length of the Froude number's front window behind the flow front (docs/METRICS.md)"));
  t.push_back(param("measure.froude_velocity", ParamKind::choice, "mean")
                  .one_of({"mean", "front_grain", "max", "mass_weighted"})
                  .doc("", "[ours] the paper: \"mean velocity of the front\"",
                       "U of the Froude number over the window's grains: mean horizontal velocity, that of "
                       "the grain at the flow front, the largest, or the mass-weighted mean"));
  t.push_back(param("measure.froude_height", ParamKind::choice, "mean")
                  .one_of({"mean", "max", "rear"})
                  .doc("", "[ours] the paper: \"mean front thickness\"",
                       "H of the Froude number: mean free-surface height over the window, its maximum, or "
                       "the height at the window's rear end"));
  t.push_back(param("measure.froude_density", ParamKind::choice, "mixture")
                  .one_of({"mixture", "reduced"})
                  .doc("", "[paper] rho_d/rho_w; [Kumar's thesis] rho_d/rho_w - 1",
                       "density ratio under the root: rho_d / rho_w (the paper) or rho_d / rho_w - 1"));
}

const ParamTable& case_table() {
  static const ParamTable table = [] {
    std::vector<Param> t;
    for (const auto add :
         {add_required, add_model, add_grains, add_contact, add_walls, add_dem, add_deposition, add_column,
          add_domain, add_water, add_output, add_stop, add_measure})
      add(t);
    return ParamTable("case", "unknown key (see `runout case-doc` for the parameters)", std::move(t));
  }();
  return table;
}

/// The table's default of a number row (a parameter the resolved case may leave out).
double default_number(const std::string& path);

/// One contact group ("contact" or "walls") of a resolved case; the rows of the other law are absent there
/// and read as their defaults (unused).
ContactParams contact_from(const json& r, const std::string& group, ContactModel model) {
  const json& g = r.at(group);
  auto number = [&](const char* key) { return g.value(key, default_number(group + "." + key)); };
  ContactParams c{};
  c.kn = g.at("kn_N_m").get<double>();
  c.kt = number("kt_N_m");
  c.friction_deg = g.at("friction_deg").get<double>();
  c.restitution = number("restitution");
  c.tangential_damping_ratio = number("tangential_damping_ratio");
  c.rolling_friction = number("rolling_friction");
  c.rolling_stiffness = number("rolling_stiffness_N_m");
  c.model = model;
  c.normal_damping = number("normal_damping_N_s_m2");
  c.tangential_damping = number("tangential_damping_N_s_m2");
  return c;
}

/// The table's default of a number row (a parameter the resolved case may leave out).
double default_number(const std::string& path) { return case_table().default_of(path).get<double>(); }

/// The rows of one law only, in both contact groups.
constexpr const char* kTsujiOnlyRows[] = {"kt_N_m", "restitution", "tangential_damping_ratio",
                                          "rolling_friction", "rolling_stiffness_N_m"};
constexpr const char* kPaperCodeOnlyRows[] = {"normal_damping_N_s_m2", "tangential_damping_N_s_m2"};

/// contact.model: the rows of the other law are refused when given and left out of the resolved case, so
/// that it lists what the run uses; "tsuji" itself and rotation "contact" (the defaults) are left out too,
/// keeping every case written before these fields its run id. paper_code walls default to the authors'.
void resolve_contact_model(const ResolvedInput& in, const json& input, json& resolved) {
  const bool paper = resolved["contact"]["model"] == "paper_code";
  const auto refuse_and_drop = [&](const char* const* begin, const char* const* end, const char* law) {
    for (const char* group : {"contact", "walls"})
      for (const char* const* key = begin; key != end; ++key) {
        const std::string path = std::string(group) + "." + *key;
        if (in.has(path))
          throw InputError(path, find_path(input, path)->dump(),
                           std::string("only with contact.model \"") + law + "\" (this case's law is \"" +
                               resolved["contact"]["model"].get<std::string>() + "\")");
        resolved[group].erase(*key);
      }
  };
  if (paper) {
    refuse_and_drop(std::begin(kTsujiOnlyRows), std::end(kTsujiOnlyRows), "tsuji");
    if (!in.has("walls.kn_N_m")) resolved["walls"]["kn_N_m"] = kAuthorsWallKn;
    if (!in.has("walls.friction_deg"))
      resolved["walls"]["friction_deg"] = std::atan(kAuthorsWallFriction) * 180.0 / kPi;
  } else {
    refuse_and_drop(std::begin(kPaperCodeOnlyRows), std::end(kPaperCodeOnlyRows), "paper_code");
    resolved["contact"].erase("model");
  }
  if (resolved["contact"]["rotation"] == "contact") resolved["contact"].erase("rotation");
}

/// column.from_file: the file read and checked now (bad files are input errors before anything runs), its
/// hash and bounding box recorded; the grains' radii within the case's bounds (the DEM step and the lattice
/// follow from them); the nominal column (volume_cm3, aspect_ratio: the study's labels) within 10% of the
/// file's; no coupled rest (there is no gate to rest behind). Without a file the group is left out.
void resolve_column(const ResolvedInput& in, const json& input, json& resolved) {
  const std::string path = resolved["column"]["from_file"];
  if (path.empty()) {
    for (const char* key : {"sha256", "length_m", "height_m"})
      if (in.has(std::string("column.") + key))
        throw InputError(std::string("column.") + key, find_path(input, std::string("column.") + key)->dump(),
                         "only with column.from_file");
    resolved.erase("column");
    return;
  }
  const ColumnFile file = read_column_file(path);
  json& c = resolved["column"];
  const auto must_agree = [&](const char* key, const json& value, const std::string& why) {
    if (in.has(std::string("column.") + key) && c[key] != value)
      throw InputError(std::string("column.") + key, c[key].dump(),
                       why + " (the file gives " + value.dump() + ")");
    c[key] = value;
  };
  must_agree("sha256", file.sha256, "the file " + path + " has changed since this case was resolved");
  must_agree("length_m", file.length, "must be the file's max(x + r)");
  must_agree("height_m", file.height, "must be the file's max(y + r)");
  const double scale = resolved["grains"]["scale"];
  const double r_lo = resolved["grains"]["r_min_m"].get<double>() * scale;
  const double r_hi = resolved["grains"]["r_max_m"].get<double>() * scale;
  for (std::size_t i = 0; i < file.discs.size(); ++i)
    if (file.discs[i].r < r_lo * (1.0 - 1e-9) || file.discs[i].r > r_hi * (1.0 + 1e-9))
      throw InputError(
          "column.from_file",
          path + " line " + std::to_string(file.lines[i]) + ": r = " + format_number(file.discs[i].r),
          "a radius within grains.r_min_m..r_max_m x grains.scale = " + format_number(r_lo) + ".." +
              format_number(r_hi) + " m (set them to bound the file's radii)");
  const double volume = file.length * file.height * 1e6, aspect = file.height / file.length;
  const double v_nominal = resolved["volume_cm3"], a_nominal = resolved["aspect_ratio"];
  if (std::fabs(volume / v_nominal - 1.0) > 0.1)
    throw InputError("volume_cm3", format_number(v_nominal),
                     "must be within 10% of the file's column, L_i H_i = " + format_number(volume) + " cm^3");
  if (std::fabs(aspect / a_nominal - 1.0) > 0.1)
    throw InputError("aspect_ratio", format_number(a_nominal),
                     "must be within 10% of the file's column, H_i / L_i = " + format_number(aspect));
  if (resolved.contains("water")) {
    if (in.has("water.rest_tau_c") && resolved["water"]["rest_tau_c"].get<double>() > 0.0)
      throw InputError(
          "water.rest_tau_c", resolved["water"]["rest_tau_c"].dump(),
          "must be 0 with column.from_file (no gate to rest behind: the collapse starts from the "
          "file)");
    resolved["water"]["rest_tau_c"] = 0.0;
  }
}

/// Fields that came after runs existed are left out of the resolved case at their default, so that every
/// case written before them keeps its resolved form and its run id; set otherwise, they are part of the
/// identity (checkpoints too: the segment after each one starts with a LAMMPS setup, which changes the
/// result's bits; docs/CASE.md). contact.model and contact.rotation follow the same rule in
/// resolve_contact_model, which needs the law first.
constexpr const char* kOmittedAtDefault[] = {"model",
                                             "output.checkpoint_interval_tau_c",
                                             "water.precision",
                                             "water.coupling",
                                             "water.buoyancy",
                                             "dem.velocity_perturbation_m_s",
                                             "output.grain_states_tau_c",
                                             "measure.froude_window_diameters",
                                             "measure.froude_velocity",
                                             "measure.froude_height",
                                             "measure.froude_density"};
void omit_defaults(json& resolved) {
  for (const std::string path : kOmittedAtDefault) {
    const auto dot = path.find('.');
    json* group = &resolved;
    if (dot != std::string::npos) {
      const std::string name = path.substr(0, dot);
      if (!resolved.contains(name)) continue;  // the water group of a dry case
      group = &resolved[name];
    }
    const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
    if (group->contains(key) && (*group)[key] == case_table().default_of(path)) group->erase(key);
  }
}

/// The input with the model preset's fields filled in where the case does not set them; a field the case
/// sets keeps its value (a study can vary one piece of the preset).
json with_model_preset(const json& input) {
  const json* model = find_path(input, "model");
  if (!model || *model != "paper_code") return input;
  json out = input;
  const json* fluid = find_path(input, "fluid");
  const bool wet = fluid && *fluid == "water";
  for (const PresetField& f : paper_code_preset()) {
    const std::string path = f.path;
    if (find_path(input, path)) continue;
    const auto dot = path.find('.');
    const std::string group = path.substr(0, dot), key = path.substr(dot + 1);
    if (group == "water" && !wet) continue;
    if (out.contains(group) && !out[group].is_object()) continue;  // the table names the bad value
    out[group][key] = f.value;  // creates the group where the case has none
  }
  return out;
}

}  // namespace

nlohmann::json resolve_case_json(const nlohmann::json& raw_input) {
  const json input = with_model_preset(raw_input);
  const ResolvedInput in = case_table().resolve(input);
  json resolved = in.values;

  // Cross-field rules.
  const double r_min = resolved["grains"]["r_min_m"], r_max = resolved["grains"]["r_max_m"];
  if (r_max < r_min)
    throw InputError("grains.r_max_m", format_number(r_max),
                     "must be >= grains.r_min_m = " + format_number(r_min) + " (inverted radii)");
  const double skip = resolved["measure"]["aoa_skip_diameters"];
  const double window = resolved["measure"]["aoa_window_diameters"];
  if (window <= skip)
    throw InputError("measure.aoa_window_diameters", format_number(window),
                     "must be > measure.aoa_skip_diameters = " + format_number(skip));

  // The water group belongs to submerged cases only (a dry case's resolved form, and its run id, have none).
  if (resolved["fluid"] == "none") {
    if (const json* water = find_path(input, "water"))
      throw InputError("water", water->dump().substr(0, 60), "only with fluid \"water\" (this case is dry)");
    resolved.erase("water");
  }

  omit_defaults(resolved);

  resolve_contact_model(in, input, resolved);
  resolve_column(in, input, resolved);

  // Derived defaults.
  if (resolved["fluid"] == "water" && !in.has("water.dx_m")) {
    // The authors' dx = 0.1 mm is r_min / 5; a reduced-grain model keeps the cells per radius.
    resolved["water"]["dx_m"] =
        resolved["grains"]["r_min_m"].get<double>() * resolved["grains"]["scale"].get<double>() / 5.0;
  }
  if (!in.has("dem.dt_factor")) {
    // paper_code: the authors' rule on the undamped contact time (their dt_max has no damping in it).
    const double e = resolved["contact"].value("restitution", 1.0);
    resolved["dem"]["dt_factor"] = authors_dt_factor(e);
  }
  return resolved;  // nlohmann::json objects keep keys sorted
}

CaseSpec resolve_case(const nlohmann::json& input) { return case_from_resolved(resolve_case_json(input)); }

CaseSpec case_from_resolved(const nlohmann::json& r) {
  CaseSpec s{};
  s.volume_cm3 = r["volume_cm3"];
  s.aspect_ratio = r["aspect_ratio"];
  s.fluid = r["fluid"] == "water" ? Fluid::water : Fluid::none;
  s.seed = static_cast<std::uint32_t>(r["seed"].get<std::int64_t>());
  s.t_end_tau_c = r["t_end_tau_c"];
  const json& g = r["grains"];
  s.grains = {g["r_min_m"],
              g["r_max_m"],
              g["distribution"] == "beta" ? RadiusDistribution::beta : RadiusDistribution::uniform,
              g["beta_a"],
              g["beta_b"],
              g["density_kg_m3"],
              g["scale"]};
  const ContactModel model = r["contact"].value("model", std::string("tsuji")) == "paper_code"
                                 ? ContactModel::paper_code
                                 : ContactModel::tsuji;
  s.contact = contact_from(r, "contact", model);
  s.walls = contact_from(r, "walls", model);
  s.dem = {r["dem"]["dt_factor"], r["dem"]["skin_radii"], r["dem"]["gravity_m_s2"],
           r["contact"].value("rotation", std::string("contact")) == "contact",
           r["dem"].value("velocity_perturbation_m_s", default_number("dem.velocity_perturbation_m_s"))};
  if (r.contains("column")) {
    const json& c = r["column"];
    s.column = {true, c["from_file"].get<std::string>(), c["sha256"].get<std::string>(), c["length_m"],
                c["height_m"]};
  }
  const json& d = r["deposition"];
  s.deposition = {d["overfill_diameters"],    d["compaction_damping_per_tau_c"],
                  d["compaction_time_tau_c"], d["relax_ke_threshold"],
                  d["relax_hold_tau_c"],      d["relax_max_tau_c"]};
  s.domain = {r["domain"]["length_factor"], r["domain"]["height_factor"]};
  const json& o = r["output"];
  s.output = {o["sample_interval_tau_c"],
              o["profile_times_tau_c"].get<std::vector<double>>(),
              o["profile_dx_diameters"],
              o["dump_interval_tau_c"],
              o.value("checkpoint_interval_tau_c", default_number("output.checkpoint_interval_tau_c")),
              o.value("grain_states_tau_c", std::vector<double>{})};
  const json& st = r["stop"];
  s.stop = {st["settle_ke_threshold"], st["settle_hold_tau_c"], st["settle_after_tau_c"]};
  if (r.contains("water")) {
    const json& w = r["water"];
    s.water = {w["density_kg_m3"],
               w["viscosity_m2_s"],
               w["dx_m"],
               w["tau"],
               w["target_lattice_velocity"],
               w["umax_factor"],
               w["collision"].get<std::string>(),
               w["les"] == "smagorinsky",
               w["smagorinsky_constant"],
               w["hydrodynamic_radius_factor"],
               w["psm_weighting"].get<std::string>(),
               w["tank"] == "paper",
               w["length_factor"],
               w["depth_factor"],
               w["rest_tau_c"],
               static_cast<int>(w["substeps"].get<std::int64_t>()),
               static_cast<int>(w["check_interval"].get<std::int64_t>()),
               w["vti_times_tau_c"].get<std::vector<double>>(),
               w["failure_plane_deg"],
               w.value("precision", case_table().default_of("water.precision").get<std::string>()),
               w.value("buoyancy", true),
               w.value("coupling", case_table().default_of("water.coupling").get<std::string>())};
  }
  const json& m = r["measure"];
  const auto choice = [&](const char* key) {
    return m.value(key, case_table().default_of(std::string("measure.") + key).get<std::string>());
  };
  const std::string u = choice("froude_velocity"), h = choice("froude_height");
  s.measure = {m["front_min_contacts"].get<int>(),
               m["contact_gap_tolerance"],
               m["aoa_time_tau_c"],
               m["aoa_skip_diameters"],
               m["aoa_window_diameters"],
               {m.value("froude_window_diameters", default_number("measure.froude_window_diameters")),
                u == "mean"          ? measure::FroudeVelocity::mean
                : u == "front_grain" ? measure::FroudeVelocity::front_grain
                : u == "max"         ? measure::FroudeVelocity::max
                                     : measure::FroudeVelocity::mass_weighted,
                h == "mean"  ? measure::FroudeHeight::mean
                : h == "max" ? measure::FroudeHeight::max
                             : measure::FroudeHeight::rear,
                choice("froude_density") == "reduced"}};
  return s;
}

nlohmann::json read_json_file(const std::string& path) { return read_json_input(path, "case file"); }

std::string case_parameter_doc() { return case_table().markdown(); }

double driving_gravity(const CaseSpec& spec) {
  const bool buoyant = spec.fluid == Fluid::water && spec.water.buoyancy;
  return spec.dem.gravity * (buoyant ? 1.0 - spec.water.density / spec.grains.density : 1.0);
}

CaseGeometry case_geometry(const CaseSpec& spec) {
  CaseGeometry g{};
  if (spec.column.from_file) {  // the file's bounding box from the walls (column.from_file)
    g.L_i = spec.column.length;
    g.H_i = spec.column.height;
    g.area = g.L_i * g.H_i;
  } else {
    g.area = spec.volume_cm3 * 1e-6 / 1.0;  // cm^3 per 1 m depth -> m^2
    g.L_i = std::sqrt(g.area / spec.aspect_ratio);
    g.H_i = spec.aspect_ratio * g.L_i;
  }
  g.tau_c = std::sqrt(g.H_i / spec.dem.gravity);
  g.r_min = spec.grains.r_min * spec.grains.scale;
  g.r_max = spec.grains.r_max * spec.grains.scale;
  g.mean_radius = expected_radius(spec);
  g.mean_diameter = 2.0 * g.mean_radius;
  return g;
}

}  // namespace runout
