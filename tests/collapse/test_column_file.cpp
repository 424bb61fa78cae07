// column.from_file: a column read from a grain list (case/column_file.hpp) in each of the three layouts, its
// hash and bounding box recorded in the resolved case and its run id, and every kind of bad file an
// InputError on column.from_file naming the file, the line and the value. The files are made here: a
// 20 x 4 square packing of 0.7 mm discs (L_i 28 mm, H_i 5.6 mm: 156.8 cm^3 per metre, a = 0.2).
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "case/column_file.hpp"
#include "common/errors.hpp"
#include "tests/support/temp_dir.hpp"

namespace runout {
namespace {

using nlohmann::json;
using runout::testing::TempDir;

constexpr double kR = 0.7e-3;
constexpr int kColumns = 20, kRows = 4;

/// Centres of the square packing: (2i + 1) r, (2j + 1) r.
std::vector<measure::Disc> packing() {
  std::vector<measure::Disc> d;
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i < kColumns; ++i) d.push_back({(2 * i + 1) * kR, (2 * j + 1) * kR, kR});
  return d;
}

std::string csv_text(const std::vector<measure::Disc>& discs) {
  std::ostringstream s;
  s.precision(17);
  s << "x,y,r\n";
  for (const auto& d : discs) s << d.x << "," << d.y << "," << d.r << "\n";
  return s.str();
}

/// The authors' grain state: "i r x1 x2" then 24 more columns (velocities, forces, ..., z).
std::string authors_state_text(const std::vector<measure::Disc>& discs) {
  std::ostringstream s;
  s.precision(7);
  s << std::scientific;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    s << i << '\t' << discs[i].r << '\t' << discs[i].x << '\t' << discs[i].y;
    for (int k = 0; k < 23; ++k) s << '\t' << 1.5e-3;
    s << "\t2\n";
  }
  return s.str();
}

/// The authors' sample file: comment, count, "r x y;" in mm.
std::string authors_sample_text(const std::vector<measure::Disc>& discs) {
  std::ostringstream s;
  s << "sample made by the test\n" << discs.size() << "\n";
  for (const auto& d : discs) s << d.r * 1e3 << " " << d.x * 1e3 << " " << d.y * 1e3 << ";\n";
  return s.str();
}

json file_case(const std::string& path) {
  return {{"volume_cm3", 156.8}, {"aspect_ratio", 0.2}, {"fluid", "none"},
          {"seed", 1},           {"t_end_tau_c", 1},    {"column", {{"from_file", path}}}};
}

/// The InputError of reading `text` as a grain list: field column.from_file and its value.
std::string file_error(const std::string& text, const std::string& expected_value_start) {
  TempDir dir;
  const std::string path = dir.write("bad.txt", text).string();
  try {
    read_column_file(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "column.from_file") << e.what();
    EXPECT_EQ(e.value().rfind(path + expected_value_start, 0), 0u) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for " << text.substr(0, 200);
  return "";
}

TEST(ColumnFile, TheThreeLayoutsGiveTheSameColumn) {
  TempDir dir;
  const auto discs = packing();
  const ColumnFile csv = read_column_file(dir.write("c.csv", csv_text(discs)).string());
  const ColumnFile state = read_column_file(dir.write("s.dat", authors_state_text(discs)).string());
  const ColumnFile sample = read_column_file(dir.write("p.txt", authors_sample_text(discs)).string());
  EXPECT_EQ(csv.format, "csv");
  EXPECT_EQ(state.format, "authors_state");
  EXPECT_EQ(sample.format, "authors_sample");
  for (const ColumnFile* f : {&csv, &state, &sample}) {
    ASSERT_EQ(f->discs.size(), discs.size()) << f->format;
    EXPECT_NEAR(f->length, 2 * kColumns * kR, 1e-9) << f->format;
    EXPECT_NEAR(f->height, 2 * kRows * kR, 1e-9) << f->format;
    EXPECT_NEAR(f->discs[21].x, 3 * kR, 1e-9) << f->format;
    EXPECT_NEAR(f->discs[21].y, 3 * kR, 1e-9) << f->format;
    EXPECT_NEAR(f->discs[21].r, kR, 1e-9) << f->format;
    EXPECT_EQ(f->sha256.size(), 64u);
  }
  EXPECT_EQ(csv.lines.front(), 2);     // after the header
  EXPECT_EQ(sample.lines.front(), 3);  // after the comment and the count
  // CSV columns in another order, with an extra one, and a comment line.
  const ColumnFile reordered =
      read_column_file(dir.write("o.csv", "id,r,y,x\n# a comment\n0,0.0007,0.0007,0.0007\n").string());
  ASSERT_EQ(reordered.discs.size(), 1u);
  EXPECT_DOUBLE_EQ(reordered.discs[0].r, 0.0007);
}

// The resolved case records the file's hash and bounding box (a fixed point); L_i, H_i come from the box; a
// changed file is another run and another prepared column; a resolved case whose file changed is refused.
TEST(ColumnFile, HashAndBoundingBoxAreTheColumnsIdentity) {
  TempDir dir;
  auto discs = packing();
  const std::string path = dir.write("c.csv", csv_text(discs)).string();
  const json resolved = resolve_case_json(file_case(path));
  EXPECT_EQ(resolved["column"]["from_file"], path);
  EXPECT_EQ(resolved["column"]["sha256"], read_column_file(path).sha256);
  EXPECT_EQ(resolve_case_json(resolved), resolved);
  const CaseSpec spec = case_from_resolved(resolved);
  EXPECT_TRUE(spec.column.from_file);
  const CaseGeometry geo = case_geometry(spec);
  EXPECT_NEAR(geo.L_i, 0.028, 1e-12);
  EXPECT_NEAR(geo.H_i, 0.0056, 1e-12);
  const std::string id = run_id(resolved), key = preparation_key(resolved, "sim:x");

  discs[5].r *= 0.99;  // same path, other content
  dir.write("c.csv", csv_text(discs));
  const json changed = resolve_case_json(file_case(path));
  EXPECT_NE(run_id(changed), id);
  EXPECT_NE(preparation_key(changed, "sim:x"), key);
  try {
    resolve_case_json(resolved);
    ADD_FAILURE() << "a resolved case whose file changed was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "column.sha256") << e.what();
  }
  // A deposited column keeps the key it had: no column group.
  json plain = file_case("");
  EXPECT_FALSE(resolve_case_json(plain).contains("column"));
}

// Submerged: no coupled rest (there is no gate); a rest asked for is refused.
TEST(ColumnFile, SubmergedFileColumnHasNoRest) {
  TempDir dir;
  const std::string path = dir.write("c.csv", csv_text(packing())).string();
  json in = file_case(path);
  in["fluid"] = "water";
  EXPECT_EQ(resolve_case_json(in)["water"]["rest_tau_c"], 0.0);
  in["water"] = {{"rest_tau_c", 1.0}};
  try {
    resolve_case_json(in);
    ADD_FAILURE() << "rest accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "water.rest_tau_c");
  }
}

TEST(ColumnFile, BadFilesNameTheLineAndTheValue) {
  const std::string good = csv_text(packing());
  EXPECT_NE(file_error("", "").find("empty"), std::string::npos);
  EXPECT_NE(file_error("x,y,r\n", "").find("none found"), std::string::npos);
  file_error("x,y,r\n0.0007,0.0007\n", " line 2: \"0.0007,0.0007\"");  // a missing column
  file_error("x,y,r\n0.0007,abc,0.0007\n", " line 2: y = \"abc\"");    // not a number
  file_error("x,y,r\n0.0007,0.0007,0.0007\n\n0.0021,0.0007,0\n",
             " line 4: r = 0");  // r <= 0, blank line kept
  file_error("x,y,r\n0.0007,0.0007,-1e-4\n", " line 2: r = -1e-4");
  file_error("x,y,r\n0.0007,0.0007,0.0007\n0.0017,0.0007,0.0007\n", " line 3: x = 0.0017");  // overlap
  file_error("x,y,r\n0.0005,0.0007,0.0007\n", " line 2: x = 0.0005");              // through the left wall
  file_error("x,y,r\n0.0007,-0.001,0.0007\n", " line 2: x = 0.0007, y = -0.001");  // below the base
  file_error("one two three\n4 5\n", " line 1:");                                  // no layout
  file_error("comment\n3\n0.7 0.7 0.7;\n0.7 2.1 0.7;\n", " line 2: 3");            // count against lines
  file_error("comment\n1\n0.7 0.7;\n", " line 3: \"0.7 0.7;\"");                   // sample line too short
  std::string state = authors_state_text(packing());
  state.replace(state.find("\t2\n"), 3, "\n");  // line 1 has 27 columns now
  file_error(state, " line 1:");
  // The missing file itself.
  try {
    read_column_file("/nonexistent/grains.csv");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), "/nonexistent/grains.csv");
  }
  // Resting contacts overlap slightly: within the tolerance is accepted.
  const double touch = 2 * kR - 0.5 * kColumnFileOverlapTolerance * kR;  // half the tolerated overlap
  TempDir dir;
  std::ostringstream s;
  s.precision(17);
  s << "x,y,r\n" << kR << "," << kR << "," << kR << "\n" << kR + touch << "," << kR << "," << kR << "\n";
  EXPECT_EQ(read_column_file(dir.write("ok.csv", s.str()).string()).discs.size(), 2u);
}

// The case around the file: radii within the grains' bounds, the nominal column within 10% of the file's.
TEST(ColumnFile, CaseChecksAgainstTheFile) {
  TempDir dir;
  const std::string path = dir.write("c.csv", csv_text(packing())).string();
  json in = file_case(path);
  in["grains"] = {{"r_max_m", 0.6e-3}};
  try {
    resolve_case_json(in);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "column.from_file");
    EXPECT_EQ(e.value(), path + " line 2: r = 0.0007") << e.what();
  }
  in = file_case(path);
  in["volume_cm3"] = 10000;
  try {
    resolve_case_json(in);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "volume_cm3") << e.what();
  }
  in = file_case(path);
  in["aspect_ratio"] = 0.5;
  try {
    resolve_case_json(in);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "aspect_ratio") << e.what();
  }
  in = file_case("");
  in["column"]["sha256"] = "abc";
  try {
    resolve_case_json(in);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "column.sha256") << e.what();
  }
}

}  // namespace
}  // namespace runout
