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

/// One halo part across every cut of a row of blocks, both ways (what the fix's MPI messages carry).
void exchange_halos(std::vector<std::unique_ptr<Solver>>& blocks, Solver::HaloPart part,
                    std::vector<double>& buf) {
  for (std::size_t b = 0; b + 1 < blocks.size(); ++b) {
    blocks[b]->pack_halo(Side::kRight, part, buf.data());
    blocks[b + 1]->unpack_halo(Side::kLeft, part, buf.data());
    blocks[b + 1]->pack_halo(Side::kLeft, part, buf.data());
    blocks[b]->unpack_halo(Side::kRight, part, buf.data());
  }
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
  const auto exchange = [&](Solver::HaloPart part) { exchange_halos(blocks, part, buf); };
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

// Moving discs by interpolated bounce-back (ibb.hpp) on blocks: one disc crossing both cuts while it moves
// and spins, one resting 0.3 cells above the bottom wall across the cut at 27 (the narrow-gap rule: the node
// beyond the wall is not fluid) and drifting. Per step the halo carries all 9 populations of the edge
// columns (kWhole) before prepare_ibb_step() and the crossing 3 (kEdge) after it, as fix lbm/psm does. The
// blocks add their discs in the reverse order on every other step (the order of a rank's atoms changes as
// they migrate): the keys keep each refill on its own disc. Every owned population, each disc's load and
// the momentum bookkeeping (links, covered and refilled nodes) summed over the blocks must be the undivided
// lattice's.
TEST(IbbDecomposition, BlocksMatchTheUndividedLattice) {
  SolverConfig cfg = base_config(Case{Streaming::kTwoGrid, Precision::kFloat64, BoundaryType::kWall});
  cfg.per_cell_force = false;
  Solver whole(cfg);
  whole.init_equilibrium(start);
  const std::vector<int> cuts = {0, 25, 27, 61};
  const int nb = static_cast<int>(cuts.size()) - 1;
  std::vector<std::unique_ptr<Solver>> blocks;
  std::vector<int> first_local;
  for (int b = 0; b < nb; ++b) {
    SolverConfig bc = cfg;
    bc.ghost_column = {b > 0, b < nb - 1};
    bc.nx = cuts[b + 1] - cuts[b] + (b > 0) + (b < nb - 1);
    const int off = cuts[b] - (b > 0 ? 1 : 0);
    first_local.push_back(off);
    auto s = std::make_unique<Solver>(bc);
    s->init_equilibrium([&](int i, int j) { return start(i + off, j); });
    blocks.push_back(std::move(s));
  }
  whole.enable_ibb();
  for (auto& s : blocks) s->enable_ibb();
  struct Disc {
    long key;
    double cx, cy, r, vx, vy, omega;
  };
  const auto discs_at = [](long step) {
    const double t = static_cast<double>(step);
    return std::vector<Disc>{{7, 21.3 + 0.1 * t, 11.2, 4.6, 0.1, 0.0, 0.004},
                             {3, 27.4 + 0.02 * t, 3.3, 3.0, 0.02, 0.0, -0.003}};
  };
  std::vector<double> buf(static_cast<std::size_t>(blocks[0]->halo_size(Solver::HaloPart::kWhole)));
  const auto exchange = [&](Solver::HaloPart part) { exchange_halos(blocks, part, buf); };
  double worst_load = 0.0, worst_exchange = 0.0;
  long whole_refilled = 0, whole_covered = 0, cut_refills = 0;
  constexpr long kSteps = 60;
  for (long step = 0; step < kSteps; ++step) {
    const std::vector<Disc> discs = discs_at(step);
    whole.ibb().clear();
    for (std::size_t k = 0; k < discs.size(); ++k) {
      const Disc& d = discs[k];
      whole.ibb().add_disc(static_cast<int>(k), d.cx, d.cy, d.r, d.vx, d.vy, d.omega, d.key);
    }
    // Each block: the discs that reach its columns (ghosts included), reversed every other step.
    std::vector<std::vector<long>> keys_of_index(nb);
    for (int b = 0; b < nb; ++b) {
      IbbField& field = blocks[b]->ibb();
      field.clear();
      const double lo = first_local[b], hi = first_local[b] + blocks[b]->nx();
      for (std::size_t n = 0; n < discs.size(); ++n) {
        const Disc& d = discs[step % 2 ? discs.size() - 1 - n : n];
        if (d.cx + d.r < lo || d.cx - d.r > hi) continue;
        field.add_disc(static_cast<int>(keys_of_index[b].size()), d.cx - lo, d.cy, d.r, d.vx, d.vy, d.omega,
                       d.key);
        keys_of_index[b].push_back(d.key);
      }
    }
    whole.step();
    exchange(Solver::HaloPart::kWhole);
    for (auto& s : blocks) s->prepare_ibb_step();
    exchange(Solver::HaloPart::kEdge);
    for (auto& s : blocks) s->step();
    // Loads by key, summed over the blocks; the bookkeeping summed.
    for (std::size_t k = 0; k < discs.size(); ++k) {
      ParticleLoad sum;
      for (int b = 0; b < nb; ++b)
        for (std::size_t n = 0; n < keys_of_index[b].size(); ++n)
          if (keys_of_index[b][n] == discs[k].key) {
            const ParticleLoad& l = blocks[b]->ibb().loads()[n];
            sum.fx += l.fx, sum.fy += l.fy, sum.torque += l.torque;
          }
      const ParticleLoad& w = whole.ibb().loads()[k];
      worst_load = std::max(
          {worst_load, std::abs(sum.fx - w.fx), std::abs(sum.fy - w.fy), std::abs(sum.torque - w.torque)});
    }
    IbbField::Exchange sum;
    for (auto& s : blocks) {
      const IbbField::Exchange& e = s->ibb().exchange();
      for (int d = 0; d < 2; ++d) {
        sum.link[d] += e.link[d];
        sum.covered[d] += e.covered[d];
        sum.refilled[d] += e.refilled[d];
      }
      sum.covered_nodes += e.covered_nodes;
      sum.refilled_nodes += e.refilled_nodes;
    }
    const IbbField::Exchange& w = whole.ibb().exchange();
    EXPECT_EQ(sum.covered_nodes, w.covered_nodes) << "step " << step;
    EXPECT_EQ(sum.refilled_nodes, w.refilled_nodes) << "step " << step;
    for (int d = 0; d < 2; ++d)
      worst_exchange =
          std::max({worst_exchange, std::abs(sum.link[d] - w.link[d]),
                    std::abs(sum.covered[d] - w.covered[d]), std::abs(sum.refilled[d] - w.refilled[d])});
    whole_refilled += w.refilled_nodes;
    whole_covered += w.covered_nodes;
    // Refills next to a cut (an edge column of a block), where the ghost's density enters.
    for (std::uint32_t idx : whole.ibb().previous_solid_nodes()) {
      const int i = static_cast<int>(idx % static_cast<std::uint32_t>(whole.nx()));
      if (whole.ibb().owner(idx) < 0 && (i == 24 || i == 25 || i == 26 || i == 27)) ++cut_refills;
    }
  }
  double worst = 0.0;
  long differing = 0;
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
  EXPECT_GT(whole_refilled, 0);
  EXPECT_GT(whole_covered, 0);
  EXPECT_GT(cut_refills, 0) << "no node next to a cut was uncovered";
  // Round-off only: the blocks' lever arms to a wall point x_f + q c_p are summed from local coordinates
  // (another rounding of the same number), and the loads in another order; 1e-15 per step at most.
  EXPECT_LE(worst, 1e-13) << differing << " populations differ";
  EXPECT_LE(worst_load, 1e-12);
  EXPECT_LE(worst_exchange, 1e-12);
  std::printf(
      "ibb blocks: max |f_block - f_whole| = %.3g (%ld populations differ), load %.3g, bookkeeping %.3g; %ld "
      "refills (%ld next to a cut), %ld covered\n",
      worst, differing, worst_load, worst_exchange, whole_refilled, cut_refills, whole_covered);
}

}  // namespace
}  // namespace runout::lbm
