// Studies: expansion (vary, zip, order, labels), identity, the shipped study files, and bad study files
// (exit 2, one message naming the JSON path and the value, the database untouched).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "campaigns/study.hpp"
#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "common/errors.hpp"
#include "db/study_name.hpp"
#include "tests/support/read_file.hpp"

namespace runout::campaigns {
namespace {

using runout::testing::read_file;

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

fs::path source(const std::string& rel) { return fs::path(RUNOUT_SOURCE_DIR) / rel; }

Study parse(const std::string& text) { return parse_study(ojson::parse(text), default_schema_path()); }

TEST(Study, PaperStudyIsSixVolumesDryAndSubmergedThreeSeeds) {
  const Study s = load_study(source("campaigns/paper.json"), default_schema_path());
  EXPECT_EQ(s.name, "paper");
  ASSERT_EQ(s.runs.size(), 6u * 2u * 3u);
  EXPECT_EQ(s.dimensions, (std::vector<std::string>{"volume_cm3", "fluid", "seed"}));
  // First dimension slowest: runs 0-5 are 10,000 cm^3 (dry seeds 1-3, then water seeds 1-3).
  EXPECT_EQ(s.runs[0].labels, nlohmann::json::parse(R"({"volume_cm3":10000,"fluid":"none","seed":1})"));
  EXPECT_EQ(s.runs[4].labels, nlohmann::json::parse(R"({"volume_cm3":10000,"fluid":"water","seed":2})"));
  EXPECT_EQ(s.runs[35].labels, nlohmann::json::parse(R"({"volume_cm3":60000,"fluid":"water","seed":3})"));
  std::set<std::string> ids;
  for (const auto& r : s.runs) {
    ids.insert(r.id);
    EXPECT_EQ(r.id, run_id(r.resolved_case));
    EXPECT_EQ(r.resolved_case["grains"]["scale"], 1.0);  // paper grain sizes
    EXPECT_EQ(r.resolved_case["aspect_ratio"], 0.2);
  }
  EXPECT_EQ(ids.size(), s.runs.size());
  // The dry and the submerged run of a volume and seed share one prepared column.
  EXPECT_EQ(preparation_key(s.runs[0].resolved_case, "c"), preparation_key(s.runs[3].resolved_case, "c"));
  EXPECT_NE(preparation_key(s.runs[0].resolved_case, "c"), preparation_key(s.runs[1].resolved_case, "c"));
}

TEST(Study, QuickStudyKeepsEightGrainDiametersInTheSmallestColumn) {
  const Study s = load_study(source("campaigns/quick.json"), default_schema_path());
  ASSERT_EQ(s.runs.size(), 36u);
  double min_height_in_diameters = 1e9;
  for (const auto& r : s.runs) {
    const CaseSpec spec = case_from_resolved(r.resolved_case);
    const CaseGeometry geo = case_geometry(spec);
    // Mean diameter of the beta(4,4) radius sample on [r_min, r_max] (symmetric: the midpoint), scaled.
    const double mean_d = (spec.grains.r_min + spec.grains.r_max) * spec.grains.scale;
    min_height_in_diameters = std::min(min_height_in_diameters, geo.H_i / mean_d);
  }
  EXPECT_GT(min_height_in_diameters, 7.9);  // issue 3: "at least ~8 grain diameters"
  EXPECT_LT(min_height_in_diameters, 8.5);  // and no finer than that (the quick study must stay quick)
}

// The quick design under both models (issue 16): its physical runs are the quick study's own (same ids), its
// paper_code runs carry the preset (dry: their contact law; submerged: also no buoyancy, ibb at 0.85 R) but
// keep the base's LES, which the preset does not override; without it, every paper_code submerged case is
// refused (the target lattice velocity's tau is below MRT's limit).
TEST(Study, QuickModelsIsTheQuickStudyUnderBothModels) {
  const Study quick = load_study(source("campaigns/quick.json"), default_schema_path());
  const Study both = load_study(source("campaigns/quick_models.json"), default_schema_path());
  ASSERT_EQ(both.runs.size(), 72u);
  std::set<std::string> quick_ids;
  for (const auto& r : quick.runs) quick_ids.insert(r.id);
  std::size_t physical = 0, paper_wet = 0;
  for (const auto& r : both.runs) {
    const bool paper = r.labels.at("model") == "paper_code";
    if (!paper) {
      EXPECT_EQ(quick_ids.count(r.id), 1u) << r.labels.dump();
      ++physical;
      continue;
    }
    EXPECT_EQ(r.resolved_case.at("model"), "paper_code");
    EXPECT_EQ(r.resolved_case.at("contact").at("model"), "paper_code");
    if (r.resolved_case.at("fluid") != "water") continue;
    ++paper_wet;
    const auto& w = r.resolved_case.at("water");
    EXPECT_EQ(w.at("les"), "smagorinsky") << r.labels.dump();
    EXPECT_EQ(w.at("coupling"), "ibb");
    EXPECT_EQ(w.at("buoyancy"), false);
    EXPECT_EQ(w.at("hydrodynamic_radius_factor"), 0.85);
  }
  EXPECT_EQ(physical, 36u);
  EXPECT_EQ(paper_wet, 18u);

  std::ifstream in(source("campaigns/quick_models.json"));
  ojson without_les = ojson::parse(in);
  without_les["base"]["water"].erase("les");
  try {
    (void)parse_study(without_les, default_schema_path());
    ADD_FAILURE() << "paper_code at quick scale without LES was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stability limits of mrt"), std::string::npos) << e.what();
  }
}

// Every study committed in campaigns/ parses, validates and expands, and is named after its file: a change
// to the case model or the schema that invalidates one (a renamed field, a tightened stability limit) fails
// here instead of when a researcher runs it. Run ids are unique within each study.
TEST(Study, EveryCommittedStudyLoadsAndIsNamedAfterItsFile) {
  std::size_t studies = 0;
  for (const auto& entry : fs::directory_iterator(source("campaigns"))) {
    const fs::path& path = entry.path();
    if (path.extension() != ".json" || path.filename() == "study.schema.json") continue;
    SCOPED_TRACE(path.filename().string());
    Study study;
    try {
      study = load_study(path, default_schema_path());
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ++studies;
    EXPECT_EQ(study.name, path.stem().string());
    EXPECT_FALSE(study.description.empty());
    ASSERT_FALSE(study.runs.empty());
    std::set<std::string> ids;
    for (const auto& r : study.runs) ids.insert(r.id);
    EXPECT_EQ(ids.size(), study.runs.size());
  }
  EXPECT_GE(studies, 14u);  // the studies of campaigns/README.md
}

// The schema's name pattern and the database's rule for imported studies are one rule (issue 19 row 15).
TEST(Study, TheSchemaNamePatternIsTheDatabaseRule) {
  std::ifstream in(default_schema_path());
  const nlohmann::json schema = nlohmann::json::parse(in);
  EXPECT_EQ(schema["properties"]["name"]["pattern"].get<std::string>(), runout::db::kStudyNamePattern);
  for (const char* good : {"quick", "paper_smallest", "a.b-c_1", "9lives"})
    EXPECT_TRUE(runout::db::is_valid_study_name(good)) << good;
  for (const std::string& bad : std::vector<std::string>{"", "../x", "a b", "_x", "-x", std::string(65, 'a'),
                                                         std::string("jos\xc3\xa9")})
    EXPECT_FALSE(runout::db::is_valid_study_name(bad)) << bad;
}

TEST(Study, SmokeStudyValidates) {
  const Study s = load_study(source("campaigns/smoke.json"), default_schema_path());
  EXPECT_EQ(s.runs.size(), 8u);
}

TEST(Study, ZipVariesListsTogetherAndProductsWithVary) {
  const Study s = parse(R"({"name": "z", "description": "d",
      "base": {"fluid": "none", "t_end_tau_c": 5},
      "vary": {"seed": [1, 2]},
      "zip": [{"volume_cm3": [10000, 20000, 30000], "aspect_ratio": [0.2, 0.3, 0.4]}]})");
  ASSERT_EQ(s.runs.size(), 6u);
  EXPECT_EQ(s.dimensions, (std::vector<std::string>{"seed", "volume_cm3", "aspect_ratio"}));
  EXPECT_EQ(s.runs[1].labels, nlohmann::json::parse(R"({"seed":1,"volume_cm3":20000,"aspect_ratio":0.3})"));
  EXPECT_EQ(s.runs[5].resolved_case["aspect_ratio"], 0.4);
  EXPECT_EQ(s.runs[5].resolved_case["volume_cm3"], 30000);
  EXPECT_EQ(s.runs[5].resolved_case["seed"], 2);
}

TEST(Study, NullInAZipLeavesTheBaseOrDefaultValue) {
  // A one-at-a-time sweep as one zip group: null keeps the field as the base has it or, when the base does
  // not set it, the case model's (derived) default.
  const Study s = parse(R"({"name": "o", "description": "d",
      "base": {"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 5, "seed": 1},
      "zip": [{"dem.dt_factor": [null, 0.005, null], "contact.rolling_friction": [null, null, 0.2]}]})");
  ASSERT_EQ(s.runs.size(), 3u);
  const Study plain = parse(R"({"name": "p", "description": "d",
      "base": {"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 5, "seed": 1}})");
  EXPECT_EQ(s.runs[0].id, plain.runs[0].id);  // all null: the base case itself
  EXPECT_EQ(s.runs[0].resolved_case["dem"]["dt_factor"], plain.runs[0].resolved_case["dem"]["dt_factor"]);
  EXPECT_EQ(s.runs[1].resolved_case["dem"]["dt_factor"], 0.005);
  EXPECT_EQ(s.runs[1].resolved_case["contact"]["rolling_friction"],
            plain.runs[0].resolved_case["contact"]["rolling_friction"]);
  EXPECT_EQ(s.runs[2].resolved_case["contact"]["rolling_friction"], 0.2);
  EXPECT_EQ(s.runs[1].labels["contact.rolling_friction"], nullptr);
}

TEST(Study, NestedPathsAndDefaultsAreResolvedAndIdsIgnoreKeyOrderAndNumberSpelling) {
  const Study a = parse(R"({"name": "n", "description": "d",
      "base": {"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 5},
      "vary": {"grains.scale": [2, 4], "seed": [7]}})");
  ASSERT_EQ(a.runs.size(), 2u);
  EXPECT_EQ(a.runs[1].resolved_case["grains"]["scale"], 4);
  EXPECT_TRUE(a.runs[1].resolved_case["grains"].contains("r_min_m"));  // defaults filled in
  const Study b = parse(R"({"description": "d", "name": "n",
      "vary": {"grains.scale": [2.0, 4e0], "seed": [7]},
      "base": {"t_end_tau_c": 5.0, "fluid": "none", "aspect_ratio": 0.2, "volume_cm3": 1e4}})");
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(a.runs[k].id, b.runs[k].id);
}

TEST(Study, NoVaryIsOneRun) {
  const Study s = parse(R"({"name": "one", "description": "d",
      "base": {"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "seed": 1, "t_end_tau_c": 5}})");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_TRUE(s.runs[0].labels.empty());
}

// ---- Bad study files through the CLI ------------------------------------------------------------------

struct BadStudy {
  const char* name;
  const char* text;
  const char* path_in_message;   // the JSON path the message must name
  const char* value_in_message;  // and the value
};

class BadStudyTest : public ::testing::TestWithParam<BadStudy> {};

int run_shell(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST_P(BadStudyTest, ExitTwoOneMessageDatabaseUntouched) {
  const BadStudy& bad = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("runout-bad-study-" + std::string(bad.name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path study = dir / "study.json";
  std::ofstream(study) << bad.text;
  for (const char* command : {"validate", "plan", "run"}) {
    std::string cmd = std::string(RUNOUT_EXE) + " " + command + " " + study.string();
    if (std::string(command) != "validate") cmd += " --db " + (dir / "results.db").string();
    cmd += " > " + (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
    EXPECT_EQ(run_shell(cmd), 2) << command;
    const std::string err = read_file(dir / "err.txt");
    EXPECT_NE(err.find(bad.path_in_message), std::string::npos) << command << ": " << err;
    EXPECT_NE(err.find(bad.value_in_message), std::string::npos) << command << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << command << ": one message: " << err;
    EXPECT_FALSE(fs::exists(dir / "results.db")) << command;
    EXPECT_FALSE(fs::exists(dir / "results.runs")) << command;
  }
  fs::remove_all(dir);
}

constexpr const char* kOk = R"("name": "s", "description": "d")";

INSTANTIATE_TEST_SUITE_P(
    Campaigns, BadStudyTest,
    ::testing::Values(
        BadStudy{"malformed_json", R"({"name": "s", "description": )", "study file", "malformed JSON"},
        BadStudy{"missing_name", R"({"description": "d", "base": {}})", "name", "(missing)"},
        BadStudy{"missing_base", R"({"name": "s", "description": "d"})", "base", "(missing)"},
        BadStudy{"unknown_top_key", R"({"name": "s", "description": "d", "base": {}, "varry": {}})", "varry",
                 "unknown key"},
        BadStudy{"name_with_space", R"({"name": "a b", "description": "d", "base": {}})", "name", "\"a b\""},
        BadStudy{"empty_description", R"({"name": "s", "description": "", "base": {}})", "description",
                 "\"\""},
        BadStudy{"base_not_object", R"({"name": "s", "description": "d", "base": [1]})", "base", "[1]"},
        BadStudy{"vary_not_list", R"({"name": "s", "description": "d", "base": {}, "vary": {"seed": 3}})",
                 "vary.seed", "3"},
        BadStudy{"vary_empty_list", R"({"name": "s", "description": "d", "base": {}, "vary": {"seed": []}})",
                 "vary.seed", "[]"},
        BadStudy{"vary_unknown_field",
                 R"({"name": "s", "description": "d", "base": {"fluid": "none", "seed": 1, "t_end_tau_c": 2,
                     "aspect_ratio": 0.2}, "vary": {"volume": [10000]}})",
                 "vary.volume[0]", "10000"},
        BadStudy{"vary_value_out_of_range",
                 R"({"name": "s", "description": "d", "base": {"fluid": "none", "seed": 1, "t_end_tau_c": 2,
                     "aspect_ratio": 0.2}, "vary": {"volume_cm3": [10000, -5]}})",
                 "vary.volume_cm3[1]", "-5"},
        BadStudy{
            "vary_bad_choice",
            R"({"name": "s", "description": "d", "base": {"volume_cm3": 10000, "seed": 1, "t_end_tau_c": 2,
                     "aspect_ratio": 0.2}, "vary": {"fluid": ["none", "lava"]}})",
            "vary.fluid[1]", "lava"},
        BadStudy{
            "base_bad_type",
            R"({"name": "s", "description": "d", "base": {"volume_cm3": 10000, "seed": 1, "t_end_tau_c": 2,
                     "aspect_ratio": "tall", "fluid": "none"}})",
            "base.aspect_ratio", "tall"},
        BadStudy{
            "derived_value_typed",
            R"({"name": "s", "description": "d", "base": {"volume_cm3": 10000, "seed": 1, "t_end_tau_c": 2,
                     "aspect_ratio": 0.2, "fluid": "none", "L_i": 0.22}})",
            "base.L_i", "0.22"},
        BadStudy{"field_in_base_and_vary",
                 R"({"name": "s", "description": "d", "base": {"seed": 1}, "vary": {"seed": [1, 2]}})",
                 "vary.seed", "[1,2]"},
        BadStudy{"zip_unequal_lengths",
                 R"({"name": "s", "description": "d", "base": {},
                     "zip": [{"volume_cm3": [1, 2, 3], "aspect_ratio": [0.2, 0.3]}]})",
                 "zip[0].aspect_ratio", "[0.2,0.3]"},
        BadStudy{"zip_single_list",
                 R"({"name": "s", "description": "d", "base": {}, "zip": [{"seed": [1]}]})", "zip[0]",
                 "{\"seed\":[1]}"},
        BadStudy{"varied_twice",
                 R"({"name": "s", "description": "d", "base": {}, "vary": {"seed": [1]},
                     "zip": [{"seed": [1, 2], "volume_cm3": [1, 2]}]})",
                 "zip[0].seed", "[1,2]"},
        BadStudy{"duplicate_runs",
                 R"({"name": "s", "description": "d", "base": {"volume_cm3": 10000, "t_end_tau_c": 2,
                     "aspect_ratio": 0.2, "fluid": "none"}, "vary": {"seed": [1, 1]}})",
                 "vary", "same resolved case"},
        BadStudy{"timeout_not_positive",
                 R"({"name": "s", "description": "d", "base": {}, "run": {"timeout_s": 0}})", "run.timeout_s",
                 "0"},
        BadStudy{"ranks_zero", R"({"name": "s", "description": "d", "base": {}, "run": {"mpi_ranks": 0}})",
                 "run.mpi_ranks", "0"},
        BadStudy{"unknown_run_key", R"({"name": "s", "description": "d", "base": {}, "run": {"jobs": 4}})",
                 "run.jobs", "unknown key"},
        BadStudy{"bad_vary_path",
                 R"({"name": "s", "description": "d", "base": {}, "vary": {"Grains..x": [1]}})", "vary",
                 "Grains..x"}),
    [](const ::testing::TestParamInfo<BadStudy>& info) { return std::string(info.param.name); });

TEST(Campaigns, MissingStudyFileIsExitTwo) {
  const fs::path dir = fs::temp_directory_path() / "runout-missing-study";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = std::string(RUNOUT_EXE) + " run " + (dir / "nope.json").string() + " --db " +
                          (dir / "r.db").string() + " 2> " + (dir / "err.txt").string();
  EXPECT_EQ(run_shell(cmd), 2);
  EXPECT_NE(read_file(dir / "err.txt").find("cannot be opened"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "r.db"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace runout::campaigns
