// Solver configuration checks, boundaries, cell classification, instability detection (label quick).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "lbmcore/errors.hpp"
#include "test_helpers.hpp"

using namespace lbmtest;

TEST(SolverConfig, RejectsBadParametersWithNamedValues) {
  auto c = periodic_box(16, 16, lbm::Operator::kBgk, 0.50001);
  try {
    lbm::Solver s(c);
    FAIL();
  } catch (const lbm::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("tau = 0.50001"), std::string::npos) << e.what();
  }
  c = periodic_box(16, 16, lbm::Operator::kBgk, 0.8);
  c.boundary[0].type = lbm::BoundaryType::kWall;  // left wall with periodic right
  EXPECT_THROW(lbm::Solver{c}, lbm::ParameterError);
  c = channel(16, 8, lbm::Operator::kTrt, 0.8);
  c.boundary[0].type = lbm::BoundaryType::kVelocity;
  c.boundary[1].type = lbm::BoundaryType::kPressure;
  c.boundary[0].profile_ux.assign(7, 0.01);  // needs ny = 8 values
  EXPECT_THROW(lbm::Solver{c}, lbm::ParameterError);
  EXPECT_THROW(lbm::operator_from_string("lbgk"), lbm::ParameterError);
  EXPECT_EQ(lbm::operator_from_string("mrt"), lbm::Operator::kMrt);
}

TEST(Solver, UniformFlowInPeriodicBoxIsSteady) {
  for (auto op : {lbm::Operator::kBgk, lbm::Operator::kTrt, lbm::Operator::kMrt}) {
    lbm::Solver s(periodic_box(12, 10, op, 0.6));
    s.init_equilibrium(1.0, 0.05, -0.02);
    s.run(50);
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i) {
        const auto m = s.moments(i, j);
        EXPECT_NEAR(m.ux, 0.05, 1e-14);
        EXPECT_NEAR(m.uy, -0.02, 1e-14);
        EXPECT_NEAR(m.rho, 1.0, 1e-14);
      }
  }
}

TEST(Solver, FreeSlipChannelAcceleratesAsPlugFlow) {
  // With free-slip walls a body force accelerates the fluid uniformly: u = F t / rho, no shear anywhere.
  auto c = periodic_box(8, 12, lbm::Operator::kTrt, 0.7);
  c.boundary[2].type = lbm::BoundaryType::kFreeSlip;
  c.boundary[3].type = lbm::BoundaryType::kFreeSlip;
  c.force_x = 1e-5;
  lbm::Solver s(c);
  s.run(100);
  for (int j = 0; j < 12; ++j) {
    const auto m = s.moments(3, j);
    // After 100 collisions j = 100 F; the velocity of the last step is (j - F/2) / rho = 99.5 F.
    EXPECT_NEAR(m.ux, 99.5e-5, 1e-14) << "j = " << j;
    EXPECT_NEAR(m.uy, 0.0, 1e-14);
  }
}

TEST(Solver, ClassifiesBulkGenericAndSolidCells) {
  auto c = channel(20, 10, lbm::Operator::kTrt, 0.7);
  lbm::Solver s(c);
  auto n = s.cell_counts();
  // Periodic x: columns 0 and 19 plus rows 0 and 9 are generic.
  EXPECT_EQ(n.bulk, 18 * 8);
  EXPECT_EQ(n.generic, 200 - 18 * 8);
  EXPECT_EQ(n.solid, 0);
  s.set_solid(10, 5, 0);
  n = s.cell_counts();
  EXPECT_EQ(n.solid, 1);
  EXPECT_EQ(n.generic, 200 - 18 * 8 + 8);  // its 8 neighbours leave the fast path
}

TEST(Solver, InstabilityStopsTheRunWithStepCellAndValue) {
  auto c = periodic_box(16, 16, lbm::Operator::kBgk, 0.8);
  c.check_interval = 5;
  c.max_lattice_velocity = 0.3;
  lbm::Solver s(c);
  s.init_equilibrium([](int i, int j) { return lbm::CellMoments{1.0, (i == 7 && j == 9) ? 2.0 : 0.0, 0.0}; });
  try {
    s.run(20);
    FAIL() << "expected InstabilityError";
  } catch (const lbm::InstabilityError& e) {
    EXPECT_EQ(e.step(), 5);
    EXPECT_GT(e.value(), 0.3);
    EXPECT_NE(std::string(e.what()).find("step 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_lattice_velocity"), std::string::npos) << e.what();
  }
  // A NaN is reported as such, at its cell.
  lbm::Solver t(periodic_box(16, 16, lbm::Operator::kTrt, 0.8));
  t.set_population(0, 4, 3, std::nan(""));
  try {
    t.check_stability();
    FAIL();
  } catch (const lbm::InstabilityError& e) {
    EXPECT_EQ(e.i(), 4);
    EXPECT_EQ(e.j(), 3);
    EXPECT_NE(std::string(e.what()).find("density = nan"), std::string::npos) << e.what();
  }
}

TEST(Solver, StabilityScanNamesTheFirstFailingCellAndReturnsTheLargestSpeed) {
  // The scan is a parallel reduction; the cell it names must still be the first failing one in row-major
  // order, whatever the thread count, and its maximum must be max_velocity()'s.
  auto c = periodic_box(40, 30, lbm::Operator::kMrt, 0.8);
  lbm::Solver s(c);
  s.init_equilibrium([](int i, int j) { return lbm::CellMoments{1.0, 1e-3 * i, -2e-3 * j}; });
  EXPECT_EQ(s.check_stability(), s.max_velocity());
  EXPECT_NEAR(s.max_velocity(), std::hypot(1e-3 * 39, 2e-3 * 29), 1e-12);
  s.set_population(0, 31, 25, std::nan(""));
  s.set_population(0, 12, 7, std::nan(""));  // first in row-major order (j = 7 before j = 25)
  s.set_population(0, 35, 7, std::nan(""));
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    try {
      s.check_stability();
      FAIL() << "expected InstabilityError with " << threads << " threads";
    } catch (const lbm::InstabilityError& e) {
      EXPECT_EQ(e.i(), 12) << threads << " threads";
      EXPECT_EQ(e.j(), 7) << threads << " threads";
    }
  }
  omp_set_num_threads(1);
  // step() keeps the scan's result for its caller (the LAMMPS fix samples the lattice speed from it).
  auto d = periodic_box(16, 16, lbm::Operator::kBgk, 0.8);
  d.check_interval = 4;
  lbm::Solver t(d);
  t.init_equilibrium([](int i, int) { return lbm::CellMoments{1.0, 0.01 * std::sin(0.4 * i), 0.0}; });
  EXPECT_EQ(t.scanned_step(), -1);
  t.run(4);
  EXPECT_EQ(t.scanned_step(), 4);
  EXPECT_EQ(t.scanned_max_velocity(), t.max_velocity());
}

TEST(Solver, ZouHeVelocityInletImposesTheVelocity) {
  auto c = channel(30, 12, lbm::Operator::kTrt, 0.8);
  c.boundary[0].type = lbm::BoundaryType::kVelocity;
  c.boundary[0].ux = 0.02;
  c.boundary[1].type = lbm::BoundaryType::kPressure;
  c.boundary[1].rho = 1.0;
  // Walls are half-way at y = 0 and y = 12: only the wall-adjacent nodes see the wall, keep them fluid.
  lbm::Solver s(c);
  s.run(200);
  for (int j = 1; j < 11; ++j) EXPECT_NEAR(s.moments(0, j).ux, 0.02, 1e-12);
  EXPECT_NEAR(s.moments(29, 6).rho, 1.0, 1e-12);
}

TEST(Solver, NontemporalStoresMatchPlainStores) {
  // The streaming-store path of the bulk kernel (blocks of 8 cells, scalar head) must compute the same flow
  // as the plain loop, on a grid whose rows are not multiples of 8 and with a per-cell force. The two loops
  // are vectorised differently, so FMA contraction may differ in the last bit (with -ffp-contract=off they
  // are bit-identical; measured): compare to 1e-14.
  auto c = channel(53, 21, lbm::Operator::kMrt, 0.52);
  c.collision.les = true;
  c.per_cell_force = true;
  lbm::Solver a(c), b(c);
  for (auto* s : {&a, &b}) {
    s->init_equilibrium([](int i, int j) {
      return lbm::CellMoments{1.0, 0.03 * std::sin(0.3 * j + 0.1 * i), 0.02 * std::cos(0.2 * i)};
    });
    for (std::size_t k = 0; k < s->cell_force_x().size(); ++k) s->cell_force_x()[k] = 1e-6 * (k % 5);
  }
  a.set_nontemporal_stores(true);
  b.set_nontemporal_stores(false);
  a.run(25);
  b.run(25);
  for (int q = 0; q < 9; ++q)
    for (int j = 0; j < 21; ++j)
      for (int i = 0; i < 53; ++i)
        ASSERT_NEAR(a.population(q, i, j), b.population(q, i, j), 1e-14) << q << " " << i << " " << j;
}
