// A lattice split along x into blocks with ghost columns (SolverConfig::ghost_column), the halo exchanged
// between them in memory the way fix lbm/psm exchanges it between MPI ranks: every owned cell must hold the
// undivided lattice's populations, and a disc straddling a cut the same load (summed over the blocks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "lbmcore/solver.hpp"

namespace runout::lbm {
namespace {

struct Case {
  Streaming streaming;
  Precision precision;
  BoundaryType bottom_top;  // walls (the top one moving), or periodic, or free slip
};

class Decomposition : public ::testing::TestWithParam<Case> {};

SolverConfig base_config(const Case& c) {
  SolverConfig cfg;
  cfg.nx = 61;
  cfg.ny = 23;
  cfg.collision.op = Operator::kMrt;
  cfg.collision.les = true;
  cfg.collision.tau = 0.52;
  for (auto& b : cfg.boundary) b.type = BoundaryType::kWall;
  cfg.boundary[static_cast<int>(Side::kBottom)].type = c.bottom_top;
  cfg.boundary[static_cast<int>(Side::kTop)].type = c.bottom_top;
  cfg.boundary[static_cast<int>(Side::kTop)].ux = 0.02;  // a lid (walls): shear across the cuts
  cfg.force_y = -1e-6;
  cfg.per_cell_force = true;
  cfg.streaming = c.streaming;
  cfg.precision = c.precision;
  cfg.check_interval = 10;
  return cfg;
}

// A non-uniform start: a vortex and a density bump, so that every direction carries something across a cut.
CellMoments start(int i, int j) {
  const double x = (i + 0.5) / 61.0, y = (j + 0.5) / 23.0;
  return {1.0 + 0.01 * std::sin(7.0 * x) * std::cos(3.0 * y), 0.03 * std::sin(3.1 * y) * std::cos(2.0 * x),
          -0.02 * std::sin(5.0 * x)};
}

double cell_force(int i, int j) { return 1e-6 * std::cos(0.3 * i + 0.7 * j); }

// The disc moves and spins; at step s its centre is here (lattice units, global).
void disc_at(long s, double& cx, double& cy) {
  cx = 24.3 + 0.05 * static_cast<double>(s);
  cy = 9.7;
}

TEST_P(Decomposition, BlocksMatchTheUndividedLattice) {
  const Case c = GetParam();
  const SolverConfig cfg = base_config(c);
  Solver whole(cfg);
  whole.init_equilibrium(start);
  // Cuts: three blocks, one of them two columns wide (its edge cells are next to both ghosts); the disc
  // (radius 4.6) crosses the cut at 25 while it moves.
  const std::vector<int> cuts = {0, 25, 27, 61};
  const int nb = static_cast<int>(cuts.size()) - 1;
  std::vector<std::unique_ptr<Solver>> blocks;
  std::vector<int> first_local;  // local column of the block's first owned column
  for (int b = 0; b < nb; ++b) {
    SolverConfig bc = cfg;
    bc.ghost_column = {b > 0, b < nb - 1};
    bc.nx = cuts[b + 1] - cuts[b] + (b > 0) + (b < nb - 1);
    const int off = cuts[b] - (b > 0 ? 1 : 0);  // global column of local column 0
    first_local.push_back(off);
    auto s = std::make_unique<Solver>(bc);
    s->init_equilibrium([&](int i, int j) { return start(i + off, j); });
    blocks.push_back(std::move(s));
  }
  const auto set_forces = [&](Solver& s, int off) {
    for (int j = 0; j < s.ny(); ++j)
      for (int i = 0; i < s.nx(); ++i)
        s.cell_force_x()[static_cast<std::size_t>(j) * s.nx() + i] = cell_force(i + off, j);
  };
  set_forces(whole, 0);
  for (int b = 0; b < nb; ++b) set_forces(*blocks[b], first_local[b]);
  whole.enable_psm(PsmWeighting::kNobleTorczynski);
  for (auto& s : blocks) s->enable_psm(PsmWeighting::kNobleTorczynski);

  const int n = blocks[0]->halo_size();
  std::vector<double> buf(static_cast<std::size_t>(n));
  const auto exchange = [&](Solver::HaloPart part) {
    for (int b = 0; b + 1 < nb; ++b) {
      blocks[b]->pack_halo(Side::kRight, part, buf.data());
      blocks[b + 1]->unpack_halo(Side::kLeft, part, buf.data());
      blocks[b + 1]->pack_halo(Side::kLeft, part, buf.data());
      blocks[b]->unpack_halo(Side::kRight, part, buf.data());
    }
  };
  double worst = 0.0, worst_load = 0.0;
  long differing = 0;
  for (long step = 0; step < 60; ++step) {
    double cx, cy;
    disc_at(step, cx, cy);
    whole.psm().clear();
    whole.psm().add_disc(0, cx, cy, 4.6, 0.01, -0.005, 0.002);
    for (int b = 0; b < nb; ++b) {
      blocks[b]->psm().clear();
      blocks[b]->psm().add_disc(0, cx - first_local[b], cy, 4.6, 0.01, -0.005, 0.002);
    }
    whole.step();
    if (blocks[0]->halo_edge_due()) exchange(Solver::HaloPart::kEdge);  // every block is in the same phase
    for (auto& s : blocks) s->step();
    if (blocks[0]->halo_return_due()) exchange(Solver::HaloPart::kPushed);
    double load_x = 0.0, load_y = 0.0, load_t = 0.0;
    for (auto& s : blocks) {
      if (s->psm().loads().empty()) continue;
      load_x += s->psm().loads()[0].fx;
      load_y += s->psm().loads()[0].fy;
      load_t += s->psm().loads()[0].torque;
    }
    const ParticleLoad& w = whole.psm().loads()[0];
    worst_load =
        std::max({worst_load, std::abs(load_x - w.fx), std::abs(load_y - w.fy), std::abs(load_t - w.torque)});
  }
  for (int b = 0; b < nb; ++b) {
    const Solver& s = *blocks[b];
    for (int j = 0; j < s.ny(); ++j)
      for (int i = 0; i < s.nx(); ++i) {
        if (s.is_ghost_column(i)) continue;
        for (int q = 0; q < 9; ++q) {
          const double a = s.population(q, i, j), e = whole.population(q, i + first_local[b], j);
          worst = std::max(worst, std::abs(a - e));
          differing += a != e;
        }
      }
  }
  // The same arithmetic per cell: equal up to the compiler's choice of fused multiply-adds between the
  // vector and the scalar loop (a cell near a cut may fall into either), 1e-15 per step at most.
  EXPECT_LE(worst, 1e-13) << differing << " populations differ";
  EXPECT_LE(worst_load, 1e-12);
  RecordProperty("max_population_difference", std::to_string(worst));
  std::printf("max |f_block - f_whole| = %.3g (%ld populations differ), max load difference %.3g\n", worst,
              differing, worst_load);
}

INSTANTIATE_TEST_SUITE_P(
    Streaming, Decomposition,
    ::testing::Values(Case{Streaming::kInPlace, Precision::kFloat64, BoundaryType::kWall},
                      Case{Streaming::kTwoGrid, Precision::kFloat64, BoundaryType::kWall},
                      Case{Streaming::kInPlace, Precision::kFloat32, BoundaryType::kWall},
                      Case{Streaming::kInPlace, Precision::kFloat64, BoundaryType::kPeriodic},
                      Case{Streaming::kTwoGrid, Precision::kFloat64, BoundaryType::kPeriodic},
                      Case{Streaming::kInPlace, Precision::kFloat64, BoundaryType::kFreeSlip}),
    [](const auto& info) {
      return std::string(info.param.streaming == Streaming::kInPlace ? "InPlace" : "TwoGrid") +
             (info.param.precision == Precision::kFloat32 ? "F32" : "F64") +
             (info.param.bottom_top == BoundaryType::kWall       ? "Walls"
              : info.param.bottom_top == BoundaryType::kPeriodic ? "PeriodicY"
                                                                 : "FreeSlipY");
    });

}  // namespace
}  // namespace runout::lbm
