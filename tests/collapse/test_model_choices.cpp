// The model choices of issue 16 (water.buoyancy, contact.model, contact.rotation): unset, every case keeps
// its resolved form, its run id and its LAMMPS commands; each new parameter is read (it reaches the LAMMPS
// command or the coupling fix's arguments), bounded (bad values are InputErrors naming field and value) and
// recorded (in the resolved case, a fixed point).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "case/contact_law.hpp"
#include "case/dem_setup.hpp"
#include "case/fluid_plan.hpp"
#include "common/errors.hpp"

namespace runout {
namespace {

using nlohmann::json;

json minimal(const char* fluid = "none") {
  return {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", fluid}, {"seed", 3}, {"t_end_tau_c", 10}};
}

/// The InputError of resolving `input`: its field and value.
std::pair<std::string, std::string> input_error(const json& input) {
  try {
    resolve_case_json(input);
  } catch (const InputError& e) {
    return {e.field(), e.value()};
  }
  ADD_FAILURE() << "no error for " << input.dump();
  return {"", ""};
}

std::string pair_words(const CaseSpec& spec) {
  const DemParameters dem = derive_dem(spec);
  return pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg).at(1);
}

std::string base_wall(const CaseSpec& spec) {
  const DemParameters dem = derive_dem(spec);
  return wall_fix_command("base", spec.walls, dem.tsuji_walls, spec.walls.friction_deg, "yplane 0 NULL");
}

// The run ids `runout plan campaigns/smoke.json` gave before these fields existed (4eb23a4), its runs 0 and 2
// built as the study builds them; the default values written out give the same resolved case.
TEST(ModelChoices, UnsetTheyLeaveRunIdsAndResolvedCasesAsBefore) {
  json dry = {{"volume_cm3", 2000}, {"aspect_ratio", 0.2}, {"fluid", "none"},
              {"seed", 1},          {"t_end_tau_c", 2},    {"grains", {{"scale", 4}}}};
  json wet = dry;
  wet["fluid"] = "water";
  wet["water"] = {{"target_lattice_velocity", 0.1}, {"les", "smagorinsky"}};
  EXPECT_EQ(run_id(resolve_case_json(dry)).substr(0, 12), "fcb10524be63");
  EXPECT_EQ(run_id(resolve_case_json(wet)).substr(0, 12), "1a2491cad09f");

  json explicit_wet = wet;
  explicit_wet["water"]["buoyancy"] = true;
  explicit_wet["contact"] = {{"model", "tsuji"}, {"rotation", "contact"}};
  explicit_wet["column"] = {{"from_file", ""}};
  EXPECT_EQ(resolve_case_json(explicit_wet), resolve_case_json(wet));
  const json resolved = resolve_case_json(wet);
  EXPECT_FALSE(resolved["water"].contains("buoyancy"));
  EXPECT_FALSE(resolved["contact"].contains("model"));
  EXPECT_FALSE(resolved["contact"].contains("rotation"));
  EXPECT_FALSE(resolved["contact"].contains("normal_damping_N_s_m2"));
  EXPECT_FALSE(resolved["walls"].contains("tangential_damping_N_s_m2"));
  EXPECT_FALSE(resolved.contains("column"));
}

// The LAMMPS commands of a default case, byte for byte as 4eb23a4 wrote them (printed from its build).
TEST(ModelChoices, UnsetTheLammpsCommandsAreByteIdentical) {
  const CaseSpec spec = resolve_case(minimal());
  EXPECT_EQ(pair_words(spec),
            "pair_coeff * * hooke 1600000 0.164213265152378 tangential linear_history 1000000 0.5 "
            "0.53170943166147877 damping tsuji rolling sds 1000000 0 0.01");
  EXPECT_EQ(
      base_wall(spec),
      "fix base all wall/gran granular hooke 1600000 0.164213265152378 tangential linear_history 1000000 "
      "0.5 0.53170943166147877 damping tsuji rolling sds 1000000 0 0.01 yplane 0 NULL contacts");
  const DemParameters dem = derive_dem(spec);
  EXPECT_EQ(num(dem.dt), "1.133072656008283e-06");
  const std::vector<std::string> dyn = dynamics_commands(dem.skin, dem.dt, dem.rotation);
  EXPECT_EQ(dyn.at(3), "fix integrate all nve/sphere disc");
}

// water.buoyancy false: the fix gets `buoyancy 0` (full weight), the expected speed scales with g, not g';
// recorded and a fixed point; not a boolean, or in a dry case, refused by name.
TEST(ModelChoices, BuoyancyOffReachesTheFixAndIsRecorded) {
  json in = minimal("water");
  const CaseSpec on = resolve_case(in);
  const FluidPlan plan_on = plan_fluid(on, case_geometry(on), derive_dem(on));
  EXPECT_NE(plan_on.fix_command.find(" buoyancy 9.8100000000000005 "), std::string::npos);
  in["water"] = {{"buoyancy", false}};
  const json resolved = resolve_case_json(in);
  EXPECT_EQ(resolved["water"]["buoyancy"], false);
  EXPECT_EQ(resolve_case_json(resolved), resolved);
  EXPECT_NE(run_id(resolved), run_id(resolve_case_json(minimal("water"))));
  const CaseSpec off = case_from_resolved(resolved);
  EXPECT_FALSE(off.water.buoyancy);
  EXPECT_DOUBLE_EQ(driving_gravity(off), 9.81);
  EXPECT_NEAR(driving_gravity(on), 9.81 * (1.0 - 1000.0 / 2650.0), 1e-12);
  const FluidPlan plan_off = plan_fluid(off, case_geometry(off), derive_dem(off));
  EXPECT_NE(plan_off.fix_command.find(" buoyancy 0 "), std::string::npos) << plan_off.fix_command;
  EXPECT_DOUBLE_EQ(plan_off.reduced_gravity, 9.81);
  EXPECT_NEAR(plan_off.umax / plan_on.umax, std::sqrt(2650.0 / 1650.0), 1e-12);

  in["water"] = {{"buoyancy", "no"}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("water.buoyancy"), std::string("\"no\"")));
  json dry = minimal();
  dry["water"] = {{"buoyancy", false}};
  EXPECT_EQ(input_error(dry).first, "water");  // as every water.* field of a dry case
}

// contact.model paper_code: the authors' law in LAMMPS's words (case/dem_setup.cpp), their walls, the
// authors' step rule on the undamped contact time; the tsuji-only rows gone from the resolved case.
TEST(ModelChoices, PaperCodeLawReachesTheLammpsCommands) {
  json in = minimal();
  in["contact"] = {{"model", "paper_code"}};
  const json resolved = resolve_case_json(in);
  EXPECT_EQ(resolved["contact"]["model"], "paper_code");
  EXPECT_EQ(resolved["contact"]["normal_damping_N_s_m2"], 64.0);
  EXPECT_EQ(resolved["contact"]["tangential_damping_N_s_m2"], 1.11);
  EXPECT_EQ(resolved["walls"]["normal_damping_N_s_m2"], 87.0);
  EXPECT_EQ(resolved["walls"]["tangential_damping_N_s_m2"], 2e6);
  EXPECT_EQ(resolved["walls"]["kn_N_m"], 3e6);
  EXPECT_NEAR(std::tan(resolved["walls"]["friction_deg"].get<double>() * M_PI / 180.0), 0.466, 1e-12);
  for (const char* key :
       {"restitution", "kt_N_m", "tangential_damping_ratio", "rolling_friction", "rolling_stiffness_N_m"}) {
    EXPECT_FALSE(resolved["contact"].contains(key)) << key;
    EXPECT_FALSE(resolved["walls"].contains(key)) << key;
  }
  EXPECT_EQ(resolve_case_json(resolved), resolved);
  EXPECT_NEAR(resolved["dem"]["dt_factor"].get<double>(), 0.01 * std::sqrt(2.0), 1e-15);

  const CaseSpec spec = case_from_resolved(resolved);
  EXPECT_EQ(pair_words(spec), "pair_coeff * * hooke 1600000 64 tangential linear_nohistory " +
                                  num(1.11 / 64.0) + " 0.53170943166147877 damping velocity limit_damping");
  EXPECT_EQ(base_wall(spec), "fix base all wall/gran granular hooke 3000000 87 tangential linear_nohistory " +
                                 num(2e6 / 87.0) + " " + num(std::tan(std::atan(0.466))) +
                                 " damping velocity limit_damping yplane 0 NULL contacts");
  // The authors' dt_max = pi r_min sqrt(pi rho / kn) / 100 with their kn and r_min.
  const DemParameters dem = derive_dem(spec);
  EXPECT_NEAR(dem.dt, M_PI * 0.5e-3 * std::sqrt(M_PI * 2650.0 / 1.6e6) / 100.0, 1e-18);

  // Their values given explicitly (walls friction too) resolve to the same case; others are read.
  in["contact"]["normal_damping_N_s_m2"] = 32.0;
  in["walls"] = {{"tangential_damping_N_s_m2", 100.0}, {"kn_N_m", 2e6}};
  const CaseSpec other = resolve_case(in);
  EXPECT_NE(pair_words(other).find("hooke 1600000 32 tangential linear_nohistory " + num(1.11 / 32.0)),
            std::string::npos);
  EXPECT_NE(base_wall(other).find("hooke 2000000 87 tangential linear_nohistory " + num(100.0 / 87.0)),
            std::string::npos);
}

TEST(ModelChoices, ContactModelFieldsAreBoundedAndBelongToTheirLaw) {
  json in = minimal();
  in["contact"] = {{"model", "hertz"}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("contact.model"), std::string("\"hertz\"")));
  in["contact"] = {{"model", "paper_code"}, {"normal_damping_N_s_m2", 0}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("contact.normal_damping_N_s_m2"), std::string("0")));
  in["contact"] = {{"model", "paper_code"}, {"tangential_damping_N_s_m2", -1}};
  EXPECT_EQ(input_error(in),
            std::make_pair(std::string("contact.tangential_damping_N_s_m2"), std::string("-1")));
  in["contact"] = {{"model", "paper_code"}};
  in["walls"] = {{"normal_damping_N_s_m2", -87}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("walls.normal_damping_N_s_m2"), std::string("-87")));
  // A row of the other law is refused, not silently unused.
  in["walls"] = {{"restitution", 0.5}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("walls.restitution"), std::string("0.5")));
  json tsuji = minimal();
  tsuji["contact"] = {{"normal_damping_N_s_m2", 64}};
  EXPECT_EQ(input_error(tsuji),
            std::make_pair(std::string("contact.normal_damping_N_s_m2"), std::string("64")));
}

// contact.rotation suppressed: fix nve instead of nve/sphere (no spin), recorded; other words refused.
TEST(ModelChoices, RotationSuppressedChangesTheIntegratorAndIsRecorded) {
  json in = minimal();
  in["contact"] = {{"rotation", "suppressed"}};
  const json resolved = resolve_case_json(in);
  EXPECT_EQ(resolved["contact"]["rotation"], "suppressed");
  EXPECT_EQ(resolve_case_json(resolved), resolved);
  const CaseSpec spec = case_from_resolved(resolved);
  EXPECT_FALSE(spec.dem.rotation);
  const DemParameters dem = derive_dem(spec);
  EXPECT_EQ(dynamics_commands(dem.skin, dem.dt, dem.rotation).at(3), "fix integrate all nve");
  in["contact"] = {{"rotation", "none"}};
  EXPECT_EQ(input_error(in), std::make_pair(std::string("contact.rotation"), std::string("\"none\"")));
}

// The restitution of the authors' constant damping, clipped at Fn >= 0 as their code does, against the
// unclipped spring-dashpot's: for two 0.5 mm discs 0.184 (unclipped 0.019), for two 1 mm discs 0.370 (0.262).
// The clipped form's closed expression against a direct integration of the clipped oscillator.
TEST(ModelChoices, ClippedRestitutionOfTheAuthorsDamping) {
  auto zeta_of_pair = [](double r) {
    const double m = disc_mass(2650.0, r);
    return dashpot_zeta(64.0, 1.6e6, 0.5 * m);
  };
  EXPECT_NEAR(restitution_from_zeta(zeta_of_pair(0.5e-3)), 0.0189, 0.0005);
  EXPECT_NEAR(restitution_from_zeta(zeta_of_pair(1.0e-3)), 0.262, 0.001);
  EXPECT_NEAR(clipped_restitution_from_zeta(zeta_of_pair(0.5e-3)), 0.1842, 0.0005);
  EXPECT_NEAR(clipped_restitution_from_zeta(zeta_of_pair(1.0e-3)), 0.370, 0.001);
  EXPECT_NEAR(clipped_restitution_from_zeta(0.0), 1.0, 1e-15);
  for (double zeta : {0.1, 0.4, 0.7071, 0.9}) {
    // delta'' = -delta - 2 zeta delta' (omega_0 = 1), force delta + 2 zeta delta' clipped: ends at force 0.
    double x = 0.0, v = 1.0;
    const double h = 1e-6;
    while (true) {
      const double a = -x - 2.0 * zeta * v;
      v += h * a;
      x += h * v;
      if (x + 2.0 * zeta * v <= 0.0) break;
    }
    EXPECT_NEAR(-v, clipped_restitution_from_zeta(zeta), 1e-4) << zeta;
  }
}

}  // namespace
// model "paper_code" (the preset): every field it sets reaches the resolved case (listed there, a fixed
// point), the fix and the LAMMPS commands; a field the case sets itself keeps the case's value (a study can
// vary one piece); a dry case takes the contact part only; "physical" (the default) changes nothing; a bad
// value is refused by name.
TEST(ModelChoices, PaperCodePresetSetsItsGroupAndTheCaseCanOverrideAPiece) {
  json wet = minimal("water");
  wet["model"] = "paper_code";
  const json r = resolve_case_json(wet);
  EXPECT_EQ(r["model"], "paper_code");
  EXPECT_EQ(r["contact"]["model"], "paper_code");
  EXPECT_EQ(r["contact"]["rotation"], "suppressed");
  EXPECT_EQ(r["water"]["buoyancy"], false);
  EXPECT_EQ(r["water"]["coupling"], "ibb");
  EXPECT_EQ(r["water"]["hydrodynamic_radius_factor"], 0.85);
  EXPECT_EQ(r["water"]["les"], "none");
  EXPECT_EQ(r["water"]["tank"], "paper");
  EXPECT_EQ(r["water"]["rest_tau_c"], 0.0);
  EXPECT_EQ(resolve_case_json(r), r);
  // The same case written out field by field is the same run, except for the label `model` itself.
  json by_hand = minimal("water");
  by_hand["contact"] = {{"model", "paper_code"}, {"rotation", "suppressed"}};
  by_hand["water"] = {{"buoyancy", false}, {"coupling", "ibb"}, {"hydrodynamic_radius_factor", 0.85},
                      {"les", "none"},     {"tank", "paper"},   {"rest_tau_c", 0.0}};
  json labelled = resolve_case_json(by_hand);
  labelled["model"] = "paper_code";
  EXPECT_EQ(labelled, r);
  // Read: the fix gets ibb at 0.85 R without buoyancy; LAMMPS the authors' law without spin.
  const CaseSpec spec = case_from_resolved(r);
  const FluidPlan plan = plan_fluid(spec, case_geometry(spec), derive_dem(spec));
  EXPECT_NE(plan.fix_command.find(" coupling ibb"), std::string::npos) << plan.fix_command;
  EXPECT_NE(plan.fix_command.find(" buoyancy 0 "), std::string::npos) << plan.fix_command;
  EXPECT_NE(plan.fix_command.find(" hradius 0.84999999999999998"), std::string::npos) << plan.fix_command;
  EXPECT_NE(pair_words(spec).find("damping velocity limit_damping"), std::string::npos);
  const DemParameters dem = derive_dem(spec);
  EXPECT_EQ(dynamics_commands(dem.skin, dem.dt, dem.rotation).at(3), "fix integrate all nve");

  // A piece set by the case wins: the preset with PSM and buoyancy.
  json partial = wet;
  partial["water"] = {{"coupling", "psm"}, {"buoyancy", true}};
  const json rp = resolve_case_json(partial);
  EXPECT_FALSE(rp["water"].contains("coupling"));  // psm, the default: left out as always
  EXPECT_FALSE(rp["water"].contains("buoyancy"));
  EXPECT_EQ(rp["water"]["tank"], "paper");
  EXPECT_EQ(rp["contact"]["model"], "paper_code");

  // Dry: the contact part only (a dry case has no water group).
  json dry = minimal();
  dry["model"] = "paper_code";
  const json rd = resolve_case_json(dry);
  EXPECT_FALSE(rd.contains("water"));
  EXPECT_EQ(rd["contact"]["model"], "paper_code");
  EXPECT_EQ(rd["contact"]["rotation"], "suppressed");

  // physical, the default, written out or not: the same resolved case and run id as before.
  json physical = minimal("water");
  physical["model"] = "physical";
  EXPECT_EQ(resolve_case_json(physical), resolve_case_json(minimal("water")));

  json bad = minimal("water");
  bad["model"] = "paper";
  EXPECT_EQ(input_error(bad), std::make_pair(std::string("model"), std::string("\"paper\"")));
}

}  // namespace runout
