// The case model: required fields, defaults with their sources, unknown keys, limits, derived values.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "case/case_spec.hpp"
#include "case/contact_law.hpp"
#include "case/dem_setup.hpp"
#include "case/fluid_plan.hpp"
#include "common/errors.hpp"
#include "tests/support/source_tags.hpp"

namespace runout {
namespace {

using nlohmann::json;

json minimal() {
  return {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", "none"}, {"seed", 3}, {"t_end_tau_c", 10}};
}

/// Expects an InputError whose field is `field`; returns its message.
std::string error_field(const json& input, const std::string& field) {
  try {
    resolve_case_json(input);
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for " << input.dump();
  return "";
}

TEST(CaseSpec, MinimalCaseGetsThePapersDefaults) {
  const CaseSpec s = resolve_case(minimal());
  EXPECT_DOUBLE_EQ(s.grains.r_min, 0.5e-3);
  EXPECT_DOUBLE_EQ(s.grains.r_max, 0.9e-3);
  EXPECT_DOUBLE_EQ(s.grains.density, 2650.0);
  EXPECT_DOUBLE_EQ(s.contact.kn, 1.6e6);
  EXPECT_DOUBLE_EQ(s.contact.friction_deg, 28.0);
  EXPECT_DOUBLE_EQ(s.contact.restitution, 0.26);
  EXPECT_EQ(s.measure.front_min_contacts, 3);
  EXPECT_EQ(s.grains.distribution, RadiusDistribution::beta);
  EXPECT_DOUBLE_EQ(s.grains.beta_a, 4.0);
}

// The columns the paper's set-up implies (docs/SOURCES.md): L_i, H_i and tau_c of the six volumes at a = 0.2.
TEST(CaseSpec, GeometryOfThePapersColumns) {
  const double expected[6][3] = {{223.6, 44.7, 0.0675}, {316.2, 63.2, 0.0803},  {387.3, 77.5, 0.0889},
                                 {447.2, 89.4, 0.0955}, {500.0, 100.0, 0.1010}, {547.7, 109.5, 0.1057}};
  for (int k = 0; k < 6; ++k) {
    json in = minimal();
    in["volume_cm3"] = 10000 * (k + 1);
    const CaseGeometry g = case_geometry(resolve_case(in));
    EXPECT_NEAR(g.L_i * 1e3, expected[k][0], 0.06);
    EXPECT_NEAR(g.H_i * 1e3, expected[k][1], 0.06);
    EXPECT_NEAR(g.tau_c, expected[k][2], 0.00006);
  }
}

TEST(CaseSpec, ResolvedCaseIsCompleteAndAFixedPoint) {
  const json r = resolve_case_json(minimal());
  EXPECT_TRUE(r.contains("grains") && r["grains"].contains("scale"));
  EXPECT_EQ(resolve_case_json(r), r);  // resolving the resolved case changes nothing: it reproduces the run
}

TEST(CaseSpec, DerivedTimeStepFactorIsTheAuthorsRule) {
  const CaseSpec s = resolve_case(minimal());
  EXPECT_NEAR(s.dem.dt_factor, 0.0130, 5e-5);
  EXPECT_DOUBLE_EQ(s.dem.dt_factor, authors_dt_factor(0.26));
  json in = minimal();
  in["dem"] = {{"dt_factor", 0.02}};
  EXPECT_DOUBLE_EQ(resolve_case(in).dem.dt_factor, 0.02);
}

TEST(CaseSpec, MissingRequiredField) {
  for (const char* key : {"volume_cm3", "aspect_ratio", "fluid", "seed", "t_end_tau_c"}) {
    json in = minimal();
    in.erase(key);
    EXPECT_NE(error_field(in, key).find("required"), std::string::npos);
  }
}

TEST(CaseSpec, UnknownKeysAreErrorsWithTheirPath) {
  json in = minimal();
  in["volume"] = 3;
  error_field(in, "volume");
  in = minimal();
  in["grains"] = {{"r_minimum_m", 1e-3}};
  error_field(in, "grains.r_minimum_m");
  in = minimal();
  in["grains"] = 5;
  error_field(in, "grains");
}

TEST(CaseSpec, ValuesOutOfRangeNameFieldAndValue) {
  struct Bad {
    json patch;
    std::string field;
  };
  const std::vector<Bad> cases = {
      {{{"aspect_ratio", 0}}, "aspect_ratio"},
      {{{"aspect_ratio", -0.2}}, "aspect_ratio"},
      {{{"volume_cm3", -10}}, "volume_cm3"},
      {{{"volume_cm3", "big"}}, "volume_cm3"},
      {{{"fluid", "oil"}}, "fluid"},
      {{{"seed", 1.5}}, "seed"},
      {{{"seed", -1}}, "seed"},
      {{{"t_end_tau_c", 0}}, "t_end_tau_c"},
      {{{"grains", {{"r_min_m", -5e-4}}}}, "grains.r_min_m"},
      {{{"grains", {{"r_min_m", 1e-3}, {"r_max_m", 0.5e-3}}}}, "grains.r_max_m"},
      {{{"contact", {{"restitution", 1.5}}}}, "contact.restitution"},
      {{{"contact", {{"friction_deg", 90}}}}, "contact.friction_deg"},
      {{{"output", {{"profile_times_tau_c", {1, -2}}}}}, "output.profile_times_tau_c[1]"},
      {{{"output", {{"checkpoint_interval_tau_c", -0.5}}}}, "output.checkpoint_interval_tau_c"},
      {{{"output", {{"checkpoint_interval_tau_c", "often"}}}}, "output.checkpoint_interval_tau_c"},
  };
  for (const auto& c : cases) {
    json in = minimal();
    in.merge_patch(c.patch);
    const std::string msg = error_field(in, c.field);
    EXPECT_NE(msg.find(c.field), std::string::npos) << msg;
  }
}

// Checkpoints off (the default, or 0 given) leave the resolved case, and so the run id, as they were before
// the field existed; on, the interval is part of both (a run with checkpoints is another computation).
TEST(CaseSpec, CheckpointIntervalIsOmittedWhenOffAndKeptWhenOn) {
  const json off = resolve_case_json(minimal());
  EXPECT_FALSE(off["output"].contains("checkpoint_interval_tau_c"));
  EXPECT_DOUBLE_EQ(case_from_resolved(off).output.checkpoint_interval_tau_c, 0.0);
  json in = minimal();
  in["output"] = {{"checkpoint_interval_tau_c", 0}};
  EXPECT_EQ(resolve_case_json(in), off);
  in["output"] = {{"checkpoint_interval_tau_c", 0.5}};
  const json on = resolve_case_json(in);
  EXPECT_EQ(on["output"]["checkpoint_interval_tau_c"], 0.5);
  EXPECT_EQ(resolve_case_json(on), on);
  EXPECT_DOUBLE_EQ(case_from_resolved(on).output.checkpoint_interval_tau_c, 0.5);
}

// water.precision: the default double storage is left out of the resolved case (cases written before the
// field keep their run ids); "f32" is kept and reaches the fix command; anything else is refused by name.
TEST(CaseSpec, LatticePrecisionIsOmittedWhenDoubleAndReachesTheFixWhenSingle) {
  json in = minimal();
  in["fluid"] = "water";
  const json f64 = resolve_case_json(in);
  EXPECT_FALSE(f64["water"].contains("precision"));
  EXPECT_EQ(case_from_resolved(f64).water.precision, "f64");
  in["water"] = {{"precision", "f64"}};
  EXPECT_EQ(resolve_case_json(in), f64);
  in["water"] = {{"precision", "f32"}};
  const json f32 = resolve_case_json(in);
  EXPECT_EQ(f32["water"]["precision"], "f32");
  EXPECT_EQ(resolve_case_json(f32), f32);
  const CaseSpec spec = case_from_resolved(f32);
  const FluidPlan plan = plan_fluid(spec, case_geometry(spec), derive_dem(spec));
  EXPECT_NE(plan.fix_command.find(" precision f32"), std::string::npos) << plan.fix_command;
  in["water"] = {{"precision", "f16"}};
  try {
    resolve_case_json(in);
    ADD_FAILURE() << "f16 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "water.precision");
  }
}

// water.coupling: the default PSM is left out of the resolved case (cases written before the field keep
// their run ids and fix commands); "ibb" is kept and reaches the fix command; anything else is refused by
// name.
TEST(CaseSpec, CouplingIsOmittedWhenPsmAndReachesTheFixWhenIbb) {
  json in = minimal();
  in["fluid"] = "water";
  const json psm = resolve_case_json(in);
  EXPECT_FALSE(psm["water"].contains("coupling"));
  EXPECT_EQ(case_from_resolved(psm).water.coupling, "psm");
  {
    const CaseSpec spec = case_from_resolved(psm);
    const FluidPlan plan = plan_fluid(spec, case_geometry(spec), derive_dem(spec));
    EXPECT_EQ(plan.fix_command.find(" coupling "), std::string::npos) << plan.fix_command;
  }
  in["water"] = {{"coupling", "psm"}};
  EXPECT_EQ(resolve_case_json(in), psm);
  in["water"] = {{"coupling", "ibb"}};
  const json ibb = resolve_case_json(in);
  EXPECT_EQ(ibb["water"]["coupling"], "ibb");
  EXPECT_EQ(resolve_case_json(ibb), ibb);
  const CaseSpec spec = case_from_resolved(ibb);
  const FluidPlan plan = plan_fluid(spec, case_geometry(spec), derive_dem(spec));
  EXPECT_NE(plan.fix_command.find(" coupling ibb"), std::string::npos) << plan.fix_command;
  in["water"] = {{"coupling", "imb"}};
  try {
    resolve_case_json(in);
    ADD_FAILURE() << "imb accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "water.coupling");
  }
}

TEST(CaseSpec, ParameterDocListsEveryGroup) {
  const std::string doc = case_parameter_doc();
  for (const char* p : {"`volume_cm3`", "`grains.scale`", "`contact.kn_N_m`", "`walls.friction_deg`",
                        "`dem.dt_factor`", "`stop.settle_ke_threshold`", "`measure.aoa_window_diameters`"})
    EXPECT_NE(doc.find(p), std::string::npos) << p;
}

}  // namespace
}  // namespace runout

namespace runout {
namespace {
// docs/CASE.md carries the parameter table generated by `runout case-doc`: it must not go stale.
TEST(CaseSpec, DocumentationTableIsCurrent) {
  std::ifstream in(std::string(RUNOUT_SOURCE_DIR) + "/docs/CASE.md");
  ASSERT_TRUE(in) << "docs/CASE.md missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(case_parameter_doc()), std::string::npos)
      << "regenerate the table: build/runout case-doc, paste it into docs/CASE.md";
}
}  // namespace
}  // namespace runout

namespace runout {
namespace {
// Every source of the case table carries a tag that docs/SOURCES.md defines: the table cites the paper, the
// authors' public code and data, or this project, never a file outside the repository.
TEST(CaseSpec, EverySourceTagIsDefinedInDocsSources) {
  test::expect_source_tags(case_parameter_doc(), {"[paper]", "[authors' code]", "[authors' data]", "[ours]"},
                           RUNOUT_SOURCE_DIR);
}
}  // namespace
}  // namespace runout
