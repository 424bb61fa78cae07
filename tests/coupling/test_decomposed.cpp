// fix lbm/psm on several MPI ranks (issue 17), both couplings (psm, ibb): run under mpirun with 2 or 4 ranks
// (ctest does), the same scene decomposed over MPI_COMM_WORLD and whole on rank 0 alone (MPI_COMM_SELF). The
// lattice update is the same arithmetic per cell, the loads of a disc on two ranks the same terms summed in
// another order: the two runs agree to round-off, step by step (the total momentum of fluid, grains and the
// impulse the coupling still owes) and at the end (every population, every grain), across a `balance` halfway
// that moves the cuts.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "atom.h"
#include "case/case_spec.hpp"
#include "case/contact_law.hpp"
#include "collapse/column.hpp"
#include "comm.h"
#include "coupled_scene.hpp"
#include "lammps-fix/fix_psm_cuts.h"
#include "lbmcore/solver.hpp"
#include "tests/support/temp_dir.hpp"

namespace runout {
namespace {

using testing::total_momentum;

testing::SceneSpec scene_spec() {
  testing::SceneSpec s;
  s.width = 96e-4;
  s.height = 40e-4;
  s.dx = 1e-4;
  s.tau = 0.6;
  s.substeps = 5;
  s.gravity = 1.0;  // settling, slowly enough to stay clear of the bottom in the run
  s.x_slabs = true;
  // Discs on and near every cut of 2 and 4 slabs (columns 24, 48, 72), moving across them, and one inside.
  s.discs = {{24.2e-4, 26e-4, 4e-4},
             {47.5e-4, 22e-4, 5e-4},
             {71e-4, 28e-4, 4.5e-4},
             {60e-4, 18e-4, 3e-4},
             {10e-4, 30e-4, 3.5e-4}};
  return s;
}

// Round-off bounds of a decomposed run against one rank (measured values and why these bounds: in
// expect_matches_one_rank): relative momentum at the worst step and grain velocity, position [m] (a grain is
// 6e-4 m across), population.
constexpr double kMomentumBound = 1e-12, kVelocityBound = 1e-12, kPositionBound = 1e-15,
                 kPopulationBound = 1e-13;

/// How far a decomposed run's end state lies from the whole run's: grain velocities relative to the largest
/// speed, positions [m], populations (rank 0, the gathered lattice `a` against the whole run's `b`).
struct EndStateDifference {
  double velocity = 0.0, position = 0.0, population = 0.0;
};
EndStateDifference end_state_difference(const GrainState& g, const GrainState& h, const lbm::Solver& a,
                                        const lbm::Solver& b) {
  EndStateDifference d;
  double vscale = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    vscale = std::max(vscale, std::hypot(h.vx[i], h.vy[i]));
    d.velocity = std::max({d.velocity, std::abs(g.vx[i] - h.vx[i]), std::abs(g.vy[i] - h.vy[i])});
    d.position = std::max({d.position, std::abs(g.x[i] - h.x[i]), std::abs(g.y[i] - h.y[i])});
  }
  d.velocity /= vscale;
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i)
      for (int q = 0; q < 9; ++q)
        d.population = std::max(d.population, std::abs(a.population(q, i, j) - b.population(q, i, j)));
  return d;
}

// The decomposed scene and (rank 0) the whole one stepped side by side, one fluid step at a time, keeping the
// worst difference of their total momenta relative to the largest momentum of the whole run.
struct SideBySide {
  testing::CoupledScene& split;
  testing::CoupledScene* whole;  // rank 0 only
  int substeps;
  double worst_momentum = 0.0, scale = 0.0;

  void fluid_step() {
    split.run(substeps);
    const auto p = total_momentum(split);  // collective
    if (!whole) return;
    whole->run(substeps);
    const auto q = total_momentum(*whole);
    scale = std::max(scale, std::hypot(q[0], q[1]));
    worst_momentum = std::max(worst_momentum, std::hypot(p[0] - q[0], p[1] - q[1]));
  }
  // Gathers the decomposed end state (collective) and, on rank 0, asserts it and the worst step's momentum
  // against the whole run within the round-off bounds above; prints the measured differences after `label`.
  void expect_end_states_match(const std::string& label) {
    const GrainState g = split.lmp().gather();
    split.fix().gather_lattice();
    if (!whole) return;
    const GrainState h = whole->lmp().gather();
    ASSERT_EQ(g.size(), h.size());
    const lbm::Solver& a = split.fix().lattice();
    const lbm::Solver& b = whole->fix().solver();
    ASSERT_EQ(a.nx(), b.nx());
    EXPECT_EQ(a.step_count(), b.step_count());
    const EndStateDifference d = end_state_difference(g, h, a, b);
    EXPECT_LT(worst_momentum / scale, kMomentumBound);
    EXPECT_LT(d.velocity, kVelocityBound);
    EXPECT_LT(d.position, kPositionBound);
    EXPECT_LT(d.population, kPopulationBound);
    std::printf(
        "%s vs 1 rank: momentum %.3g relative (worst step), grain velocity %.3g relative, position %.3g m, "
        "population %.3g\n",
        label.c_str(), worst_momentum / scale, d.velocity, d.position, d.population);
  }
};

// Runs the scene decomposed and whole (rank 0) for 120 fluid steps with a `balance` halfway and asserts the
// round-off agreement below; prepare sets the grains' velocities (and anything else) in both.
void expect_matches_one_rank(const testing::SceneSpec& s, void (*prepare)(testing::CoupledScene&),
                             const char* what) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  testing::CoupledScene split(s);
  std::unique_ptr<testing::CoupledScene> whole;
  if (rank == 0) whole = std::make_unique<testing::CoupledScene>(s, MPI_COMM_SELF);
  prepare(split);
  if (whole) prepare(*whole);
  EXPECT_EQ(split.fix().decomposed(), ranks > 1);
  split.run(0);
  if (whole) whole->run(0);
  SideBySide run{split, whole.get(), s.substeps};
  constexpr int kFluidSteps = 120;
  int moved = 0;  // ranks whose block moved with LAMMPS's cuts
  for (int k = 0; k < kFluidSteps; ++k) {
    if (k == kFluidSteps / 2) {
      // Halfway, explicit cuts (balance) and a setup run in both: the blocks follow the cuts.
      const int before = split.fix().block_origin();
      std::string cuts = " x";
      for (int r = 1; r < ranks; ++r) cuts += " " + std::to_string(0.3 + 0.5 * (r - 1) / (ranks - 1));
      if (ranks > 1) split.lmp().command("balance 1.0" + cuts);
      split.lmp().command("run 0 post no");
      if (whole) whole->lmp().command("run 0 post no");
      int mine = split.fix().block_origin() != before ? 1 : 0;
      MPI_Allreduce(&mine, &moved, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    }
    run.fluid_step();
  }
  if (ranks > 1) {
    EXPECT_GT(moved, 0) << "balance did not move the blocks";
  }
  // Round-off: 4e-16 per step in the lbmcore block test (vector against scalar FMA contraction at the
  // cuts); measured here 3e-15 (momentum), 1e-15 (grain velocity), 2e-18 m, 6e-16 (populations) at 2 and 4
  // ranks after 120 coupled steps (ibb: 3.6e-15, 3.5e-15, 3.5e-18 m, 6e-16; its lever arms to the wall points
  // are also rounded from the block's coordinates). The bounds leave a factor ~100 for another CPU's
  // contraction choices.
  run.expect_end_states_match(std::string(what) + ", " + std::to_string(ranks) + " ranks");
}

void set_velocities(testing::CoupledScene& sc) {
  sc.lmp().command("velocity all set 0.015 -0.005 0");  // lattice velocity 0.05: across a cut in ~20 steps
  sc.lmp().command("set atom 2 omega 0 0 40");
}

TEST(Decomposed, MatchesOneRankStepByStepAndAtTheEnd) {
  expect_matches_one_rank(scene_spec(), set_velocities, "psm");
}

// The authors' coupling (interpolated bounce-back, hydrodynamic radius 0.85, ibb.hpp) across the cuts: the
// same discs, and one more sliding along the base across the cut at column 48 (2 and 4 ranks) with its
// hydrodynamic surface 0.6 cells above the wall, where the narrow-gap rule holds the links under it (its
// vertical force is cancelled: no contacts here). What crosses a cut besides psm's halo: the edge column's
// 9 populations before the refill of the uncovered nodes (their neighbours' density), the 3 crossing ones
// after it, and the discs on the ghost columns.
TEST(Decomposed, IbbMatchesOneRankStepByStepAndAtTheEnd) {
  testing::SceneSpec s = scene_spec();
  s.extra_fix_words = "coupling ibb hradius 0.85";
  s.discs.push_back({46e-4, 4e-4, 4e-4});
  expect_matches_one_rank(
      s,
      [](testing::CoupledScene& sc) {
        set_velocities(sc);
        sc.lmp().commands(
            {"group base id 6", "velocity base set 0.015 0 0", "fix slide base setforce NULL 0 NULL"});
      },
      "ibb");
}

// A run restored between two fluid steps (a checkpoint's lattice and state, as the collapse does at its
// t = 0 rebuild and at every checkpoint) continues as the uninterrupted run. The whole lattice and its
// state come from a one-rank run of the same scene on every rank (identical), saved and loaded as a
// checkpoint does; the decomposed fix takes its block and the loads still to be applied. Before the fix in
// restore(), the setup's post_neighbor zeroed every stored load on several ranks (the grains went without
// their hydrodynamic load for the rest of the fluid interval: here 3 of 5 DEM steps).
void expect_restore_continues(const testing::SceneSpec& s, const char* what) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  testing::CoupledScene whole(s, MPI_COMM_SELF);  // on every rank: the saved run
  set_velocities(whole);
  whole.run(0);
  constexpr int kFluidSteps = 30, kIntoInterval = 2;
  whole.run(static_cast<long long>(kFluidSteps) * s.substeps + kIntoInterval);
  const long long step = whole.lmp().step();
  const FixLbmPsm::State state = whole.fix().state();
  ASSERT_GT(state.remaining_substeps, 0);
  const testing::TempDir dir("runout-restore");
  const std::string lattice = (dir.path() / "lattice.bin").string();
  whole.fix().solver().save_checkpoint(lattice);

  // The restored run: the grains where the saved run has them, then the lattice and the state.
  testing::CoupledScene restored(s);
  const GrainState g = whole.lmp().gather();
  for (std::size_t i = 0; i < g.size(); ++i) {
    char line[320];
    std::snprintf(line, sizeof line, "set atom %ld x %.17g y %.17g vx %.17g vy %.17g omega 0 0 %.17g",
                  static_cast<long>(g.tag[i]), g.x[i], g.y[i], g.vx[i], g.vy[i], g.omega[i]);
    restored.lmp().command(line);
  }
  restored.lmp().command("reset_timestep " + std::to_string(step));
  restored.fix().restore(lbm::Solver::load_checkpoint(lattice), state);
  EXPECT_EQ(restored.fix().decomposed(), ranks > 1);
  constexpr int kMore = 10;  // fluid steps after the restore
  whole.run(static_cast<long long>(kMore) * s.substeps);
  restored.run(static_cast<long long>(kMore) * s.substeps);

  const GrainState a = restored.lmp().gather(), b = whole.lmp().gather();
  restored.fix().gather_lattice();
  if (rank != 0) return;
  ASSERT_EQ(a.size(), b.size());
  const EndStateDifference d = end_state_difference(a, b, restored.fix().lattice(), whole.fix().solver());
  const double worst_v = d.velocity, worst_f = d.population;
  // Round-off as in MatchesOneRankStepByStepAndAtTheEnd (same bounds). Without the stored loads for 3 DEM
  // steps the grains' velocities were off by 6e-3 relative (measured at 2 ranks).
  EXPECT_LT(worst_v, kVelocityBound);
  EXPECT_LT(worst_f, kPopulationBound);
  std::printf("%s, restored on %d ranks vs uninterrupted: grain velocity %.3g relative, population %.3g\n",
              what, ranks, worst_v, worst_f);
}

TEST(Decomposed, RestoredBetweenFluidStepsContinuesAsTheUninterruptedRun) {
  expect_restore_continues(scene_spec(), "psm");
}

// ibb: the restored blocks rebuild the saved step's solid nodes from the saved discs (keyed by tag), so that
// the first step after the restore covers and refills as the uninterrupted run does.
TEST(Decomposed, IbbRestoredBetweenFluidStepsContinuesAsTheUninterruptedRun) {
  testing::SceneSpec s = scene_spec();
  s.extra_fix_words = "coupling ibb hradius 0.85";
  expect_restore_continues(s, "ibb");
}

// The settling disc of tests/coupling/test_settling.cpp (radius 1 mm, hydrodynamic 0.8 mm, 1008 kg/m^3 in
// water, Re ~ 20, 4 cells per hydrodynamic radius, tau 0.6, 10 sub-steps, a 40 x 30 D_h closed tank) released
// on the middle cut of 2 and 4 slabs, so that it spans two blocks all the way down: its terminal velocity and
// its drag are those of the same disc on one rank to round-off (a single laminar disc amplifies no
// round-off), and the drag balances the buoyant weight at the end. Compared: the speed every 0.1 s of 2 s.
TEST(Decomposed, SettlingDiscOnACutReachesTheOneRankTerminalVelocity) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  constexpr double kRadius = 1e-3, kDensity = 1008.0, kG = 9.81, kRhoWater = 1000.0;
  constexpr double kPi = 3.14159265358979323846;
  const double d_h = 2.0 * 0.8 * kRadius;
  testing::SceneSpec s;
  s.width = 40.0 * d_h;
  s.height = 30.0 * d_h;
  s.dx = 2e-4;
  s.tau = 0.6;
  s.substeps = 10;
  s.gravity = kG;
  s.grain_density = kDensity;
  s.x_slabs = true;
  s.discs = {{0.5 * s.width, s.height - 4.0 * d_h, kRadius}};
  testing::CoupledScene split(s);
  std::unique_ptr<testing::CoupledScene> whole;
  if (rank == 0) whole = std::make_unique<testing::CoupledScene>(s, MPI_COMM_SELF);
  EXPECT_EQ(split.fix().decomposed(), ranks > 1);
  split.run(0);
  if (whole) whole->run(0);
  const long long chunk = std::llround(0.1 / split.fix().dt_fluid()) * s.substeps;
  double worst = 0.0, speed = 0.0, speed_whole = 0.0;
  for (int k = 0; k < 20; ++k) {
    split.run(chunk);
    const GrainState g = split.lmp().gather();
    if (!whole) continue;
    whole->run(chunk);
    const GrainState h = whole->lmp().gather();
    speed = -g.vy[0];
    speed_whole = -h.vy[0];
    worst = std::max(worst, std::abs(speed - speed_whole));
  }
  // The drag on the disc: its owner's stored load, summed over the ranks (0 on the others).
  LAMMPS_NS::Atom& atoms = *split.lmp().lammps()->atom;
  const int local = atoms.map(1);
  const double drag_here = local >= 0 && local < atoms.nlocal ? split.fix().load_of(1).fy : 0.0;
  double drag = 0.0;
  MPI_Allreduce(&drag_here, &drag, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  if (rank != 0) return;
  const double buoyant_weight = (kDensity - kRhoWater) * kPi * kRadius * kRadius * kG;
  std::printf(
      "settling on a cut, %d ranks: U = %.6g m/s (1 rank %.6g), worst difference %.3g relative; "
      "drag / buoyant weight %.5f (1 rank %.5f)\n",
      ranks, speed, speed_whole, worst / speed_whole, drag / buoyant_weight,
      whole->fix().load_of(1).fy / buoyant_weight);
  EXPECT_GT(speed_whole, 1e-3);                    // it settles: Re ~ 20 means ~0.012 m/s
  EXPECT_LT(worst / speed_whole, kVelocityBound);  // round-off, as in MatchesOneRankStepByStepAndAtTheEnd
  EXPECT_NEAR(drag / whole->fix().load_of(1).fy, 1.0, 1e-10);
  EXPECT_NEAR(drag / buoyant_weight, 1.0, 0.02);  // terminal: the drag carries the buoyant weight
}

FixPsmCuts& cuts_fix(LammpsSession& lmp) {
  auto* modify = lmp.lammps()->modify;
  return *dynamic_cast<FixPsmCuts*>(modify->fix[modify->find_fix("cuts")]);
}

// fix runout/psm_cuts re-sets the cuts during a run (no `balance` command) as the grains move: the discs of
// the scene drift right across the cuts; a grain costs 20 lattice columns (measure no: the cuts follow the
// grains alone), the threshold is 1.01. The cuts move at least twice, each time to a predicted cost more even
// than before, the lattice's blocks follow, and the run matches the one-rank run of the same scene (without
// the fix) step by step and at the end within the round-off of MatchesOneRankStepByStepAndAtTheEnd.
TEST(Decomposed, CutsReSetByCostDuringTheRunFollowTheGrains) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks == 1) GTEST_SKIP() << "several ranks only";
  const testing::SceneSpec s = scene_spec();
  testing::CoupledScene split(s);
  split.lmp().command("timer full");
  split.lmp().command("fix cuts all runout/psm_cuts every 20 fluid fluid ratio 20 threshold 1.01 measure no");
  std::unique_ptr<testing::CoupledScene> whole;
  if (rank == 0) whole = std::make_unique<testing::CoupledScene>(s, MPI_COMM_SELF);
  set_velocities(split);
  if (whole) set_velocities(*whole);
  split.run(0);
  if (whole) whole->run(0);
  const FixPsmCuts& cuts = cuts_fix(split.lmp());
  const std::vector<int> first_cuts = split.fix().lammps_cuts();
  SideBySide run{split, whole.get(), s.substeps};
  constexpr int kFluidSteps = 160;
  long resets = 0;
  int block_moves = 0, worse = 0;
  int origin = split.fix().block_origin();
  for (int k = 0; k < kFluidSteps; ++k) {
    run.fluid_step();
    if (cuts.stats().resets > resets) {
      resets = cuts.stats().resets;
      if (!(cuts.stats().imbalance_after < cuts.stats().imbalance_before)) ++worse;
      EXPECT_EQ(split.fix().lammps_cuts(), cuts.stats().cuts);
    }
    if (split.fix().block_origin() != origin) {
      ++block_moves;
      origin = split.fix().block_origin();
    }
  }
  int moves_all = 0;
  MPI_Allreduce(&block_moves, &moves_all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_GE(resets, 2) << "the cuts were re-set " << resets << " times";
  EXPECT_EQ(worse, 0) << "a re-set did not make the predicted cost more even";
  EXPECT_NE(split.fix().lammps_cuts(), first_cuts);
  EXPECT_GE(moves_all, 2) << "the lattice's blocks did not follow the cuts";
  // Equal shares to within one column (1 + a grain's 20) over the mean share (96 columns + 5 grains).
  EXPECT_LE(cuts.stats().imbalance_after, 1.0 + 21.0 / (196.0 / ranks)) << "predicted max/mean at the end";
  // The bounds of MatchesOneRankStepByStepAndAtTheEnd.
  run.expect_end_states_match(std::to_string(ranks) + " ranks, " + std::to_string(resets) +
                              " re-sets of the cuts,");
}

// A re-set of the cuts is no LAMMPS init: the wall fix's Tsuji damping is not converted again, and a disc
// thrown at a wall/gran wall (the case's wall law, as in WallCollision.RestitutionAndContactTime) rebounds
// with the case's restitution, 0.26 +- 0.01, while the cuts move during its contact. Below the lattice (no
// fluid on the discs): the bouncing disc and four discs drifting right at 10 m/s, whose cost moves the cuts.
// With one more conversion the restitution would be ~0.83 (WallCollision.ThisLammpsConverts...).
TEST(Decomposed, CutsReSetDuringAWallContactKeepTheCasesRestitution) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks == 1) GTEST_SKIP() << "several ranks only";
  const CaseSpec spec = resolve_case(
      {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", "none"}, {"seed", 7}, {"t_end_tau_c", 1}});
  const DemParameters dem = derive_dem(spec);
  const double r = 0.7e-3, v = 0.1;
  const double tc = contact_time(spec.walls.kn, disc_mass(spec.grains.density, r), spec.walls.restitution);
  const double dt = tc / 400.0;
  constexpr int kSubsteps = 10;
  constexpr double kDx = 1e-4, kWidth = 96e-4, kWallY = -8e-3;
  const double nu = 0.1 * kDx * kDx / (3.0 * kSubsteps * dt);  // tau 0.6
  LammpsSession lmp(MPI_COMM_WORLD, "");
  std::vector<std::string> box = box_commands(0.0, kWidth, -1e-2, 4e-3, dem.skin, dt);
  box.insert(box.begin() + 2, "processors * 1 1");
  lmp.commands(box);
  std::vector<measure::Disc> discs = {{5e-3, kWallY + 1.01 * r, r}};
  for (int k = 0; k < 4; ++k) discs.push_back({(0.8 + 0.8 * k) * 1e-3, -3e-3, 0.35e-3});
  lmp.create_discs(discs, spec.grains.density);
  lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  lmp.command(wall_fix_command("base", spec.walls, dem.tsuji_walls, spec.walls.friction_deg,
                               "yplane " + num(kWallY) + " NULL"));
  lmp.command("fix fluid all lbm/psm dx " + num(kDx) + " size 96 40 origin 0 0 nu " + num(nu) + " substeps " +
              std::to_string(kSubsteps));
  lmp.command("timer full");
  lmp.command("fix cuts all runout/psm_cuts every 20 fluid fluid ratio 50 threshold 1.01 measure no");
  lmp.command("velocity all set 10 0 0");
  lmp.command("group bouncer id 1");
  lmp.command("velocity bouncer set 0 " + num(-v) + " 0");
  bool needs_setup = true;
  long steps_in_contact = 0;
  double restitution = 0.0;
  long resets_in_contact = 0, resets_before = 0;
  const FixPsmCuts& cuts = cuts_fix(lmp);
  for (int k = 0; k < 20000; ++k) {
    run_steps(lmp, 1, needs_setup);
    const GrainState s = lmp.gather();
    const int me = lmp.lammps()->comm->me;
    double state[2] = {0.0, 0.0};  // y, vy of the bouncer, on rank 0
    if (me == 0)
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.tag[i] == 1) state[0] = s.y[i], state[1] = s.vy[i];
    MPI_Bcast(state, 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (state[0] - kWallY < r) {
      if (steps_in_contact == 0) resets_before = cuts.stats().resets;
      ++steps_in_contact;
    } else if (steps_in_contact > 0) {
      restitution = state[1] / v;
      resets_in_contact = cuts.stats().resets - resets_before;
      break;
    }
  }
  EXPECT_GT(steps_in_contact, 0);
  EXPECT_GE(resets_in_contact, 1) << "no re-set of the cuts during the contact";
  EXPECT_NEAR(restitution, 0.26, 0.01);
  if (lmp.lammps()->comm->me == 0)
    std::printf(
        "%d ranks: wall restitution %.4f with %ld re-sets of the cuts during the contact (%ld steps)\n",
        ranks, restitution, resets_in_contact, steps_in_contact);
}

}  // namespace
}  // namespace runout
