// In-place (AA pattern) streaming against the two-grid pull: the same populations, obstacle forces and PSM
// loads after every step, on scenes that exercise every boundary rule, their corners, obstacles touching the
// sides, forces, PSM discs, single precision, checkpoints and geometry changes between the two half-steps.
//
// The two patterns run the same collision on the same cells (bulk vectors and boundary-aware cells are the
// same sets), so populations agree to the last bit but for the order of floating-point sums (obstacle forces
// summed over threads; FMA contraction in differently inlined copies of the operator): the tolerance is
// 1e-13 relative to the populations' scale (~0.1), far below any physical effect and far above nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"

namespace {

namespace lbm = runout::lbm;
using lbm::BoundaryType;

constexpr double kTol = 1e-13;
// Single precision: at a moving wall the in-place pattern stores f* + the wall term as one float where the
// two-grid pull stores f* and adds the term in double, one rounding of the shifted float apart; these
// roundings then feed the following steps. Allowed: 8 float ulps of a shifted population below 1/16
// (8 x 2^-27 = 6e-8), against the 1e-3 to 0.4 that a population in a wrong slot gives.
constexpr double kTolSingle = 8.0 * 0x1p-27;
constexpr double kRelSingle = 4.0 * 1.1920929e-7;  // 4 x FLT_EPSILON, for sums over cells

lbm::SolverConfig base(int nx, int ny, lbm::Streaming streaming) {
  lbm::SolverConfig c;
  c.nx = nx;
  c.ny = ny;
  c.collision.op = lbm::Operator::kMrt;
  c.collision.les = true;
  c.collision.tau = 0.52;
  c.streaming = streaming;
  c.check_interval = 7;
  return c;
}

struct Scene {
  std::string name;
  std::array<BoundaryType, 4> sides;
  bool psm = false;
  bool cell_force = false;
  lbm::Precision precision = lbm::Precision::kFloat64;
};

// A solver for the scene: a moving bottom wall where it is a wall, Zou-He inflow (a profile) on the left and
// outflow density on the right where they are Zou-He, a staircase disc in the middle, a second one cutting
// the bottom-left corner (obstacle cells on the domain edge), a body force or a per-cell force, and a
// non-uniform start.
lbm::Solver make(const Scene& sc, lbm::Streaming streaming) {
  const int nx = 45, ny = 29;  // not multiples of 8: vector heads and tails in every row
  lbm::SolverConfig c = base(nx, ny, streaming);
  c.precision = sc.precision;
  for (int s = 0; s < 4; ++s) c.boundary[s].type = sc.sides[s];
  if (sc.sides[0] == BoundaryType::kVelocity) {
    c.boundary[0].profile_ux.resize(ny);
    for (int j = 0; j < ny; ++j) c.boundary[0].profile_ux[j] = 0.03 * std::sin(M_PI * (j + 0.5) / ny);
    c.boundary[0].uy = 0.0;
  }
  if (sc.sides[1] == BoundaryType::kPressure) c.boundary[1].rho = 0.999;
  if (sc.sides[2] == BoundaryType::kWall) c.boundary[2].ux = 0.02, c.boundary[2].uy = 0.004;
  if (sc.sides[3] == BoundaryType::kWall) c.boundary[3].ux = -0.01;
  if (sc.cell_force) {
    c.per_cell_force = true;
  } else {
    c.force_x = 2e-6;
    c.force_y = -1e-6;
  }
  lbm::Solver s(c);
  s.add_solid_disc(22.3, 14.1, 4.2, 0);
  s.add_solid_disc(0.5, 0.5, 2.6, 1);
  if (sc.cell_force) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) s.cell_force_x()[j * nx + i] = 1e-6 * std::cos(0.3 * i + 0.2 * j);
  }
  s.init_equilibrium([&](int i, int j) {
    return lbm::CellMoments{1.0 + 1e-3 * std::sin(0.4 * i), 0.02 * std::cos(0.3 * j),
                            0.01 * std::sin(0.25 * i)};
  });
  if (sc.psm) s.enable_psm(lbm::PsmWeighting::kNobleTorczynski);
  return s;
}

void map_discs(lbm::Solver& s, long n) {
  if (!s.psm_enabled()) return;
  lbm::PsmField& f = s.psm();
  f.clear();
  f.add_disc(0, 10.3 + 0.05 * n, 20.6, 3.4, 0.01, -0.005, 0.002);
  f.add_disc(1, 35.7, 1.9, 3.1, -0.004, 0.0, -0.001);  // across the bottom edge
  f.add_disc(2, 44.2, 24.4, 2.8, 0.0, 0.003, 0.0);     // across the right edge
  f.add_disc(3, 16.8, 9.2, 2.0, 0.002, 0.002, 0.004);  // next to the staircase disc
  f.finalize();
}

// Over fluid cells (obstacle cells hold no state: each pattern leaves whatever its grid had there).
double max_population_difference(const lbm::Solver& a, const lbm::Solver& b) {
  double d = 0.0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i)
      for (int q = 0; q < 9 && !a.is_solid(i, j); ++q)
        d = std::max(d, std::fabs(a.population(q, i, j) - b.population(q, i, j)));
  return d;
}

// Steps both solvers side by side and compares everything the caller can see after every step.
void expect_same_evolution(const Scene& sc, lbm::Solver& in_place, lbm::Solver& two_grid, long steps,
                           long first_step = 0) {
  ASSERT_TRUE(in_place.in_place_streaming());
  ASSERT_FALSE(two_grid.in_place_streaming());
  const bool single = sc.precision == lbm::Precision::kFloat32;
  const double tol = single ? kTolSingle : kTol;
  // A sum over cells: a few float roundings of its size apart in single precision.
  const auto sum_tol = [&](double v) { return single ? kTolSingle + kRelSingle * std::fabs(v) : kTol; };
  for (long n = first_step; n < first_step + steps; ++n) {
    map_discs(in_place, n);
    map_discs(two_grid, n);
    in_place.step();
    two_grid.step();
    ASSERT_LE(max_population_difference(in_place, two_grid), tol) << sc.name << ", step " << n + 1;
    for (int id = 0; id < 2; ++id) {
      const auto fa = in_place.obstacle_force(id), fb = two_grid.obstacle_force(id);
      ASSERT_NEAR(fa[0], fb[0], sum_tol(fb[0])) << sc.name << ", obstacle " << id << ", step " << n + 1;
      ASSERT_NEAR(fa[1], fb[1], sum_tol(fb[1])) << sc.name << ", obstacle " << id << ", step " << n + 1;
    }
    if (in_place.psm_enabled()) {
      const auto& la = in_place.psm().loads();
      const auto& lb = two_grid.psm().loads();
      ASSERT_EQ(la.size(), lb.size());
      for (std::size_t k = 0; k < la.size(); ++k) {
        ASSERT_NEAR(la[k].fx, lb[k].fx, sum_tol(lb[k].fx))
            << sc.name << ", particle " << k << ", step " << n + 1;
        ASSERT_NEAR(la[k].fy, lb[k].fy, sum_tol(lb[k].fy))
            << sc.name << ", particle " << k << ", step " << n + 1;
        ASSERT_NEAR(la[k].torque, lb[k].torque, 10 * sum_tol(lb[k].torque))
            << sc.name << ", particle " << k << ", step " << n + 1;
      }
    }
    const double ma = in_place.total_mass(), mb = two_grid.total_mass();
    ASSERT_NEAR(ma, mb, 1e-10 * mb) << sc.name << ", step " << n + 1;
  }
}

const std::vector<Scene>& scenes() {
  using B = BoundaryType;
  static const std::vector<Scene> s = {
      {"Zou-He in/out, moving wall below, free slip above, PSM",
       {B::kVelocity, B::kPressure, B::kWall, B::kFreeSlip},
       true},
      {"periodic x, moving walls, per-cell force, PSM",
       {B::kPeriodic, B::kPeriodic, B::kWall, B::kWall},
       true,
       true},
      {"free slip x, periodic y", {B::kFreeSlip, B::kFreeSlip, B::kPeriodic, B::kPeriodic}},
      {"free slip left and top, walls right and bottom",
       {B::kFreeSlip, B::kWall, B::kWall, B::kFreeSlip},
       true},
      {"all free slip", {B::kFreeSlip, B::kFreeSlip, B::kFreeSlip, B::kFreeSlip}},
      {"doubly periodic, PSM", {B::kPeriodic, B::kPeriodic, B::kPeriodic, B::kPeriodic}, true},
      {"pressure left, velocity top, walls", {B::kPressure, B::kWall, B::kWall, B::kVelocity}},
      {"single precision, Zou-He and walls, PSM",
       {B::kVelocity, B::kPressure, B::kWall, B::kWall},
       true,
       false,
       lbm::Precision::kFloat32},
  };
  return s;
}

TEST(AaStreaming, MatchesTheTwoGridPullOnEveryBoundaryCombination) {
  for (const Scene& sc : scenes()) {
    lbm::Solver a = make(sc, lbm::Streaming::kInPlace);
    lbm::Solver b = make(sc, lbm::Streaming::kTwoGrid);
    // The starting state reads back the same through both layouts.
    ASSERT_EQ(max_population_difference(a, b), 0.0) << sc.name;
    expect_same_evolution(sc, a, b, 41);  // odd: ends after a streaming step (layout 1)
    // The observables read layout 1 through its mapping.
    const double tol = sc.precision == lbm::Precision::kFloat32 ? 10 * kTolSingle : 10 * kTol;
    std::vector<double> ra, ua, va, rb, ub, vb;
    a.fields(ra, ua, va);
    b.fields(rb, ub, vb);
    for (std::size_t k = 0; k < ra.size(); ++k) {
      ASSERT_NEAR(ra[k], rb[k], tol) << sc.name;
      ASSERT_NEAR(ua[k], ub[k], tol) << sc.name;
      ASSERT_NEAR(va[k], vb[k], tol) << sc.name;
    }
    const auto ja = a.total_momentum(), jb = b.total_momentum();
    const double jtol =
        sc.precision == lbm::Precision::kFloat32 ? kRelSingle * std::hypot(jb[0], jb[1]) : 1e-10;
    EXPECT_NEAR(ja[0], jb[0], jtol) << sc.name;
    EXPECT_NEAR(ja[1], jb[1], jtol) << sc.name;
  }
}

TEST(AaStreaming, InPlaceByDefaultTwoGridsWhenAskedOrForInterpolatedObstacles) {
  lbm::Solver a(base(40, 20, lbm::Streaming::kInPlace));
  EXPECT_TRUE(a.in_place_streaming());
  lbm::Solver b(base(40, 20, lbm::Streaming::kTwoGrid));
  EXPECT_FALSE(b.in_place_streaming());
  // Interpolated bounce-back (Bouzidi) reads a second node along the link: the solver switches, keeping
  // its state, and then evolves as one configured with two grids from the start.
  const Scene sc{
      "interpolated disc",
      {BoundaryType::kPeriodic, BoundaryType::kPeriodic, BoundaryType::kWall, BoundaryType::kWall}};
  lbm::Solver c = make(sc, lbm::Streaming::kInPlace);
  lbm::Solver d = make(sc, lbm::Streaming::kTwoGrid);
  for (int n = 0; n < 3; ++n) c.step(), d.step();  // ends in layout 1
  c.add_solid_disc(33.0, 20.0, 3.3, 2, true);
  d.add_solid_disc(33.0, 20.0, 3.3, 2, true);
  EXPECT_FALSE(c.in_place_streaming());
  ASSERT_LE(max_population_difference(c, d), kTol);
  for (int n = 0; n < 20; ++n) c.step(), d.step();
  EXPECT_LE(max_population_difference(c, d), kTol);
  EXPECT_NEAR(c.obstacle_force(2)[0], d.obstacle_force(2)[0], kTol);
}

TEST(AaStreaming, GeometryChangesBetweenTheHalfStepsKeepTheState) {
  const Scene& sc = scenes()[0];
  lbm::Solver a = make(sc, lbm::Streaming::kInPlace);
  lbm::Solver b = make(sc, lbm::Streaming::kTwoGrid);
  expect_same_evolution(sc, a, b, 5);  // layout 1: where pushed populations went depends on the geometry
  for (lbm::Solver* s : {&a, &b}) {
    s->add_solid_disc(38.0, 8.0, 2.5, 0);
    s->set_solid(22, 14, -1);  // a cell of the first disc back to fluid (refilled at rest)
  }
  ASSERT_LE(max_population_difference(a, b), kTol);
  expect_same_evolution(sc, a, b, 12, 5);
}

TEST(AaStreaming, SetPopulationReadsBackInBothLayouts) {
  const Scene& sc = scenes()[3];  // moving wall below: bounced populations carry the wall term
  lbm::Solver a = make(sc, lbm::Streaming::kInPlace);
  for (int layout = 0; layout < 2; ++layout) {
    for (int j : {0, 1, 14, 28})
      for (int i : {0, 3, 22, 44})
        for (int q = 0; q < 9; ++q) {
          const double v = 0.01 * (q + 1) + 1e-4 * i + 1e-5 * j;
          a.set_population(q, i, j, v);
          EXPECT_NEAR(a.population(q, i, j), v, 1e-16) << "layout " << layout << ", " << i << ", " << j;
        }
    a.step();
  }
}

TEST(AaStreaming, CheckpointInEitherLayoutContinuesBitIdentically) {
  const Scene& sc = scenes()[0];
  for (long before : {6L, 7L}) {  // layout 0 and layout 1
    lbm::Solver a = make(sc, lbm::Streaming::kInPlace);
    for (long n = 0; n < before; ++n) map_discs(a, n), a.step();
    const std::string path = testing::TempDir() + "aa_checkpoint_" + std::to_string(before) + ".lbm";
    a.save_checkpoint(path);
    lbm::Solver b = lbm::Solver::load_checkpoint(path);
    std::remove(path.c_str());
    EXPECT_TRUE(b.in_place_streaming());
    if (sc.psm) b.enable_psm(lbm::PsmWeighting::kNobleTorczynski);
    for (long n = before; n < before + 9; ++n) {
      map_discs(a, n), a.step();
      map_discs(b, n), b.step();
      ASSERT_EQ(max_population_difference(a, b), 0.0) << "after " << before << " + " << n - before + 1;
      ASSERT_EQ(a.obstacle_force(0)[0], b.obstacle_force(0)[0]);
      ASSERT_EQ(a.obstacle_force(1)[1], b.obstacle_force(1)[1]);
    }
  }
}

TEST(AaStreaming, InstabilityIsReportedFromLayoutOne) {
  lbm::SolverConfig c = base(32, 16, lbm::Streaming::kInPlace);
  c.check_interval = 1;
  lbm::Solver s(c);
  s.set_population(1, 5, 7, 5.0);  // a huge local jet: |u| far above the limit after one step
  try {
    s.step();
    FAIL() << "no instability reported";
  } catch (const lbm::InstabilityError& e) {
    EXPECT_EQ(e.step(), 1);
    EXPECT_NE(std::string(e.what()).find("exceeds the limit"), std::string::npos) << e.what();
  }
}

}  // namespace
