// Binary collisions through the exact LAMMPS commands the collapse uses (case/dem_setup.cpp):
// the restitution must be the paper's 0.26 for every pair of sizes and for disc-wall contacts, and the
// contact time must match the linear spring-dashpot's analytic value (validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "atom.h"
#include "case/case_spec.hpp"
#include "case/contact_law.hpp"
#include "case/dem_setup.hpp"
#include "case/grain_sizes.hpp"
#include "collapse/collapse_run.hpp"
#include "collapse/lammps_session.hpp"
#include "lammps.h"
#include "tests/support/temp_dir.hpp"

namespace runout {
namespace {

CaseSpec paper_case() {
  return resolve_case(
      {{"volume_cm3", 10000}, {"aspect_ratio", 0.2}, {"fluid", "none"}, {"seed", 7}, {"t_end_tau_c", 1}});
}

struct Collision {
  double restitution;   // -v_n(after) / v_n(before)
  double contact_time;  // time with overlap [s]
};

/// Steps until the contact given by `in_contact` has formed and opened again; the restitution is read by
/// `rebound` on the first state after separation, the contact time counts the steps with overlap.
template <class InContact, class Rebound>
Collision run_collision(LammpsSession& lmp, double dt, InContact in_contact, Rebound rebound) {
  Collision c{0.0, 0.0};
  long steps_in_contact = 0;
  bool needs_setup = true;
  for (int k = 0; k < 200000; ++k) {
    run_steps(lmp, 1, needs_setup);
    const GrainState s = lmp.gather();
    if (in_contact(s)) {
      ++steps_in_contact;
    } else if (steps_in_contact > 0) {
      c.restitution = rebound(s);
      break;
    }
  }
  c.contact_time = steps_in_contact * dt;
  return c;
}

/// Head-on collision of two discs (no gravity, no friction effect: central impact) at relative speed v.
Collision collide_pair(const CaseSpec& spec, double r1, double r2, double v, double dt) {
  const DemParameters dem = derive_dem(spec);
  LammpsSession lmp(MPI_COMM_WORLD, "");
  const double gap = 0.2 * std::min(r1, r2);
  lmp.commands(box_commands(-0.02, 0.02, -0.02, 0.02, dem.skin, dt));
  lmp.create_discs({{-r1 - gap / 2, 0.0, r1}, {r2 + gap / 2, 0.0, r2}}, spec.grains.density);
  lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  lmp.command("velocity all set 0 0 0");
  auto* atom = lmp.lammps()->atom;
  for (int i = 0; i < atom->nlocal; ++i) atom->v[i][0] = atom->tag[i] == 1 ? v / 2 : -v / 2;
  lmp.command("run 0");
  return run_collision(
      lmp, dt, [](const GrainState& s) { return s.x[1] - s.x[0] < s.r[0] + s.r[1]; },
      [v](const GrainState& s) { return (s.vx[1] - s.vx[0]) / v; });
}

/// A disc thrown at the base wall (wall contact law of the case). extra_inits: LAMMPS inits (`run 0`) of the
/// wall fix before the collision's own setup.
// extra_inits runs 0 (each an init) between the wall's definition and the collision; tsuji_input replaces
// the case's wall input when given (> 0).
Collision collide_wall(const CaseSpec& spec, double r, double v, double dt, int extra_inits = 0,
                       double tsuji_input = 0.0) {
  DemParameters dem = derive_dem(spec);
  if (tsuji_input > 0.0) dem.tsuji_walls = tsuji_input;
  LammpsSession lmp(MPI_COMM_WORLD, "");
  lmp.commands(box_commands(-0.02, 0.02, -0.02, 0.02, dem.skin, dt));
  lmp.create_discs({{0.0, r * 1.2, r}}, spec.grains.density);
  lmp.commands(pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg));
  lmp.command(
      wall_fix_command("base", spec.walls, dem.tsuji_walls, spec.walls.friction_deg, "yplane 0 NULL"));
  for (int k = 0; k < extra_inits; ++k) lmp.command("run 0");
  lmp.command("velocity all set 0 " + num(-v) + " 0");
  return run_collision(
      lmp, dt, [](const GrainState& s) { return s.y[0] < s.r[0]; },
      [v](const GrainState& s) { return s.vy[0] / v; });
}

// Random pairs drawn from the case's own size distribution: e = 0.26 +/- 0.01 for every pair, and the
// contact time within 2% (+ one step of time resolution) of pi / (omega_0 sqrt(1 - zeta^2)).
TEST(BinaryCollision, RestitutionAndContactTimeForRandomPairs) {
  const CaseSpec spec = paper_case();
  Rng rng(2024);
  for (int trial = 0; trial < 8; ++trial) {
    const double r1 = sample_radius(spec, rng), r2 = sample_radius(spec, rng);
    const double m1 = disc_mass(spec.grains.density, r1), m2 = disc_mass(spec.grains.density, r2);
    const double m_eff = m1 * m2 / (m1 + m2);
    const double tc = contact_time(spec.contact.kn, m_eff, spec.contact.restitution);
    const double dt = tc / 400.0;  // resolve the contact finely: this tests the law, not the integrator
    const Collision c = collide_pair(spec, r1, r2, 0.1, dt);
    EXPECT_NEAR(c.restitution, 0.26, 0.01) << "r1 = " << r1 << " r2 = " << r2;
    EXPECT_NEAR(c.contact_time, tc, 0.02 * tc + dt) << "r1 = " << r1 << " r2 = " << r2;
  }
}

// The extremes of the distribution too: r_min/r_min, r_max/r_max, r_min/r_max.
TEST(BinaryCollision, RestitutionAtSizeExtremes) {
  const CaseSpec spec = paper_case();
  const double a = spec.grains.r_min, b = spec.grains.r_max;
  for (auto [r1, r2] : {std::pair{a, a}, std::pair{b, b}, std::pair{a, b}}) {
    const double m_eff =
        1.0 / (1.0 / disc_mass(spec.grains.density, r1) + 1.0 / disc_mass(spec.grains.density, r2));
    const double tc = contact_time(spec.contact.kn, m_eff, spec.contact.restitution);
    EXPECT_NEAR(collide_pair(spec, r1, r2, 0.2, tc / 400.0).restitution, 0.26, 0.01) << r1 << " " << r2;
  }
}

// Disc-wall: m_eff = m; same restitution for small and large discs.
TEST(WallCollision, RestitutionAndContactTime) {
  const CaseSpec spec = paper_case();
  for (double r : {spec.grains.r_min, 0.7e-3, spec.grains.r_max}) {
    const double m = disc_mass(spec.grains.density, r);
    const double tc = contact_time(spec.walls.kn, m, spec.walls.restitution);
    const double dt = tc / 400.0;
    const Collision c = collide_wall(spec, r, 0.1, dt);
    EXPECT_NEAR(c.restitution, 0.26, 0.01) << "r = " << r;
    EXPECT_NEAR(c.contact_time, tc, 0.02 * tc + dt) << "r = " << r;
  }
}

// A defect of the packaged LAMMPS (29 Sep 2021): fix wall/gran converts its Tsuji damping input (the
// restitution) into the damping coefficient inside init(), in place, so every further init (a run with
// setup, write_restart) converts the converted value again and the wall's restitution drifts (0.26 ->
// ~0.83 -> ~0.9). Pair contacts are not affected. The collapse therefore initialises every wall fix once
// per instance (a submerged run rebuilds its instance at gate removal: collapse/time_loop.cpp). This test
// shows the defect is still there; when a LAMMPS without it is packaged, it fails and the workaround can go.
TEST(WallCollision, ThisLammpsConvertsTheTsujiWallDampingAgainAtEveryInit) {
  const CaseSpec spec = paper_case();
  const double r = 0.7e-3;
  const double tc = contact_time(spec.walls.kn, disc_mass(spec.grains.density, r), spec.walls.restitution);
  EXPECT_NEAR(collide_wall(spec, r, 0.1, tc / 400.0, 0).restitution, 0.26, 0.01);
  const double twice = collide_wall(spec, r, 0.1, tc / 400.0, 1).restitution;
  EXPECT_GT(twice, 0.5) << "the second init no longer changes the wall damping: LAMMPS fixed?";
  std::printf("[wall/gran tsuji] restitution after 1 init 0.26 (case), after 2 inits %.3f\n", twice);
}

// The workaround for the defect above where one more init cannot be avoided (several ranks: the `balance`
// of a submerged collapse's rebuilt instance, after its walls, collapse/column.cpp resume_instance): the
// input that two conversions turn into what one conversion of the case's input gives keeps the case's
// restitution through two inits.
TEST(WallCollision, TheInputForOneMoreInitKeepsTheRestitutionThroughTwoInits) {
  const CaseSpec spec = paper_case();
  const DemParameters dem = derive_dem(spec);
  const double input = tsuji_input_for_one_more_init(dem.tsuji_walls);
  EXPECT_NEAR(tsuji_alpha(input), dem.tsuji_walls, 1e-14);
  const double r = 0.7e-3;
  const double tc = contact_time(spec.walls.kn, disc_mass(spec.grains.density, r), spec.walls.restitution);
  EXPECT_NEAR(collide_wall(spec, r, 0.1, tc / 400.0, 1, input).restitution, 0.26, 0.01);
  EXPECT_THROW(tsuji_input_for_one_more_init(tsuji_alpha(0.0) + 0.1), std::invalid_argument);
}

// At the simulation's own time step (dt_factor of the contact time) the restitution still holds.
TEST(BinaryCollision, RestitutionAtTheSimulationTimeStep) {
  const CaseSpec spec = paper_case();
  const DemParameters dem = derive_dem(spec);
  const Collision c = collide_pair(spec, spec.grains.r_min, spec.grains.r_min, 0.1, dem.dt);
  EXPECT_NEAR(c.restitution, 0.26, 0.01);
  EXPECT_NEAR(c.contact_time, dem.contact_time_min, 0.02 * dem.contact_time_min + dem.dt);
}

// contact.model paper_code (the authors' constant damping eta_n = 64 N s/m^2, Fn clipped at >= 0): the
// restitution depends on the pair's size as the clipped spring-dashpot predicts, e = exp(-theta* zeta /
// sqrt(1 - zeta^2)) with zeta = eta_n / (2 sqrt(kn m_eff)) (contact_law.hpp): 0.184 for two 0.5 mm discs,
// 0.370 for two 1 mm discs (the unclipped formula would give 0.019 and 0.262). On the base: kn 3e6, eta 87.
TEST(PaperCodeCollision, RestitutionOfTheConstantDampingDependsOnSize) {
  const CaseSpec spec = resolve_case({{"volume_cm3", 10000},
                                      {"aspect_ratio", 0.2},
                                      {"fluid", "none"},
                                      {"seed", 7},
                                      {"t_end_tau_c", 1},
                                      {"contact", {{"model", "paper_code"}}}});
  for (double r : {0.5e-3, 1.0e-3}) {
    const double m_eff = 0.5 * disc_mass(spec.grains.density, r);
    const double zeta = dashpot_zeta(spec.contact.normal_damping, spec.contact.kn, m_eff);
    const double expected = clipped_restitution_from_zeta(zeta);
    const double tc = contact_time(spec.contact.kn, m_eff, 1.0);
    const Collision c = collide_pair(spec, r, r, 0.1, tc / 400.0);
    EXPECT_NEAR(c.restitution, expected, 0.005) << "r = " << r << " zeta = " << zeta;
    std::printf("[paper_code] r = %.1f mm pair: zeta %.3f, e %.4f (clipped formula %.4f, unclipped %.4f)\n",
                r * 1e3, zeta, c.restitution, expected, restitution_from_zeta(zeta));
  }
  const double r = 0.7e-3, m = disc_mass(spec.grains.density, r);
  const double zeta = dashpot_zeta(spec.walls.normal_damping, spec.walls.kn, m);
  const double tc = contact_time(spec.walls.kn, m, 1.0);
  EXPECT_NEAR(collide_wall(spec, r, 0.1, tc / 400.0).restitution, clipped_restitution_from_zeta(zeta), 0.005);
}

/// Two discs side by side in contact (overlap 1e-3 r), held in place (forces zeroed), the right one spinning:
/// the contact's rolling (and tangential) history builds up over `steps`, then over `steps` more. Both
/// discs share one neighbour bin, so the pair list holds the pair as (lower local index, higher). The right
/// disc is created first (local index 0); `swap_sides` sorts the atoms by x before the second run (its
/// setup sorts them), so that the second list holds the pair the other way round. `with_fix`: the case's
/// pair commands as the collapse uses them (fix runout/rolling_history included); otherwise the bare pair.
/// Returns the spins of (right, left) after both runs.
/// `through_restart`: the second run in a new instance read from a restart written after the first (and
/// sorting as `swap_sides` says).
std::pair<double, double> spin_pair(bool swap_sides, bool with_fix, int steps = 400,
                                    bool through_restart = false) {
  const CaseSpec spec = paper_case();
  const DemParameters dem = derive_dem(spec);
  const double r = 1e-3;
  LammpsSession lmp(MPI_COMM_WORLD, "");
  lmp.commands(box_commands(-0.02, 0.02, -0.02, 0.02, dem.skin, dem.dt));
  lmp.commands({"atom_modify sort 0 0", "neigh_modify binsize 0.05"});
  lmp.create_discs({{r * (1.0 - 5e-4), 0.0, r}, {-r * (1.0 - 5e-4), 0.0, r}}, spec.grains.density);
  std::vector<std::string> pair = pair_commands(spec.contact, dem.tsuji_grains, spec.contact.friction_deg);
  EXPECT_EQ(pair.size(), 3u) << "the case's law has rolling resistance: a third command, the fix";
  if (!with_fix) pair.resize(2);
  lmp.commands(pair);
  lmp.commands({"fix hold all setforce 0 0 0", "velocity all set 0 0 0", "set atom 1 omega 0 0 20"});
  lmp.command("run " + std::to_string(steps) + " post no");
  if (through_restart) {
    const testing::TempDir dir("runout-rolling");
    const std::string restart = (dir.path() / "pair.restart").string();
    lmp.command("write_restart " + lmp.quoted_path(restart));
    LammpsSession next(MPI_COMM_WORLD, "");
    next.command("read_restart " + next.quoted_path(restart));
    next.commands(dynamics_commands(dem.skin, dem.dt, dem.rotation));
    next.commands({"atom_modify sort 0 0", "neigh_modify binsize 0.05"});
    next.commands(pair);
    next.command("fix hold all setforce 0 0 0");
    if (swap_sides) next.command("atom_modify sort 1 1e-4");
    next.command("run " + std::to_string(steps) + " post no");
    const GrainState s = next.gather();
    return {s.omega[0], s.omega[1]};
  }
  if (swap_sides) lmp.command("atom_modify sort 1 1e-4");
  lmp.command("run " + std::to_string(steps) + " post no");
  const GrainState s = lmp.gather();  // by tag: 1 = right, 2 = left
  return {s.omega[0], s.omega[1]};
}

// A defect of the packaged LAMMPS (Jan 2022): pair granular's rolling history (`rolling sds`) is negated like
// the tangential one when a contact moves from one grain's side to the other's in the neighbour list
// (FixNeighHistory's transfer), but the rolling displacement R_eff (omega_i - omega_j) x n_ij is the same
// seen from either grain, so the rolling spring restarts reversed. Here the contact changes sides between
// two runs by an atom sort: the right disc's spin at the end differs from the same two runs without the sort
// by 6.8e-3 rad/s (of 20; round-off would be ~1e-14). In a collapse this happens at atom sorts (every setup
// and every 1000 steps) and bin changes on one rank, and at every contact across a rank boundary and every
// rebuild on several ranks (the 1-vs-2-rank difference of docs/fix_lbm_psm.md). When a LAMMPS without the
// defect is packaged, this test fails and fix runout/rolling_history can go.
TEST(RollingHistory, ThisLammpsNegatesItWhenAContactChangesSides) {
  const auto kept = spin_pair(false, false), swapped = spin_pair(true, false);
  std::printf("[rolling history] right disc's spin: same sides %.9g, sides swapped %.9g rad/s\n", kept.first,
              swapped.first);
  // Round-off would be ~1e-15 of the spin; measured 3.4e-4 of the initial 20 rad/s.
  EXPECT_GT(std::abs(swapped.first - kept.first), 1e-6 * 20.0)
      << "the swap no longer changes the run: LAMMPS fixed?";
}

// fix runout/rolling_history (in the case's pair commands): the same two runs give the same spins with and
// without the sort, to round-off (1e-12 of the initial spin).
TEST(RollingHistory, TheFixKeepsItWhenAContactChangesSides) {
  const auto kept = spin_pair(false, true), swapped = spin_pair(true, true);
  const double lost = std::abs(20.0 - kept.first);
  ASSERT_GT(lost, 1e-3) << "the contact must slow the spinning disc for this test to mean anything";
  EXPECT_NEAR(swapped.first, kept.first, 1e-12 * 20.0);
  EXPECT_NEAR(swapped.second, kept.second, 1e-12 * 20.0);
  // Without the sort, the fix changes nothing against the bare pair either (the i-side entries are read).
  const auto bare = spin_pair(false, false);
  EXPECT_NEAR(bare.first, kept.first, 1e-12 * 20.0);
}

// Through a restart (a checkpoint, or a collapse's rebuild): this LAMMPS's NEIGH_HISTORY transfers the
// history once more when the restart is written, so the fix corrects it there too. A restart read on another
// rank count lists contacts across the cuts the other way round: before the fix, a submerged collapse
// resumed on 2 ranks from a 1-rank checkpoint had 6 of 308 grains off by 1.7e-8 m/s after one step, after
// it 1e-19 (docs/fix_lbm_psm.md). Here the sort swaps the sides in the instance read from the restart.
TEST(RollingHistory, TheFixKeepsItThroughARestart) {
  const auto uninterrupted = spin_pair(false, true);
  const auto kept = spin_pair(false, true, 400, true), swapped = spin_pair(true, true, 400, true);
  EXPECT_NEAR(kept.first, uninterrupted.first, 1e-12 * 20.0);
  EXPECT_NEAR(swapped.first, uninterrupted.first, 1e-12 * 20.0);
  EXPECT_NEAR(swapped.second, uninterrupted.second, 1e-12 * 20.0);
  const auto bare = spin_pair(true, false, 400, true);
  std::printf(
      "[rolling history] through a restart, sides swapped: right disc's spin %.9g (fix), %.9g (bare), "
      "uninterrupted %.9g rad/s\n",
      swapped.first, bare.first, uninterrupted.first);
}

}  // namespace
}  // namespace runout
