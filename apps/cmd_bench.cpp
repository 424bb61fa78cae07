// `runout bench dem|coupled|lbm`: throughput benchmarks, each with a measured reference in the same run
// (docs/PERFORMANCE.md). `bench lbm` lives in apps/cmd_bench_lbm.cpp; this file holds the two that drive
// LAMMPS: the DEM collapse phase and the coupled step of a submerged case.
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/case_input.hpp"
#include "apps/commands.hpp"
#include "case/case_identity.hpp"
#include "case/case_spec.hpp"
#include "case/dem_setup.hpp"
#include "collapse/collapse_run.hpp"
#include "collapse/submerged.hpp"
#include "common/errors.hpp"
#include "lammps-fix/fix_lbm_psm.h"
#include "lammps-fix/fix_psm_cuts.h"
#include "lammps.h"
#include "lbmcore/benchmark.hpp"
#include "lbmcore/solver.hpp"
#include "modify.h"

namespace runout::cli {
namespace {

struct BenchOptions {
  std::string case_path;
  std::string column_dir;
  double tau_c = 1.0;
  bool json = false;
  std::vector<int> ranks;  // bench coupled --ranks: one run under mpirun per count
};

/// STREAM-like copy bandwidth of the whole machine as the ranks see it: every rank copies at once.
double machine_bandwidth_gbs() {
  MPI_Barrier(MPI_COMM_WORLD);
  const double mine = lbm::measure_bandwidth(0, 3).gbs;
  double total = 0.0;
  MPI_Allreduce(&mine, &total, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

/// DEM throughput of the collapse phase of a case: the column is prepared, the gate removed, and
/// `tau_c` characteristic times are timed. The memory bandwidth measured before and after in the same
/// process is the machine-noise reference (DEM is not bandwidth bound: compare ratios between runs).
int bench_dem(const std::string& case_path, double tau_c, bool as_json) {
  const int rank = rank_of_world();
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  CaseSpec spec{};
  try {
    nlohmann::json resolved;
    spec = load_case(case_path, resolved);
  } catch (const InputError& e) {
    if (rank == 0) std::cerr << "runout: error: " << case_path << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const double bw_before = machine_bandwidth_gbs();
  PreparedColumn column = prepare_column(spec, MPI_COMM_WORLD, "");
  const CaseGeometry geo = case_geometry(spec);
  const DemParameters dem = derive_dem(spec);
  if (has_gate(spec)) column.lmp->command(std::string("unfix ") + kGateFix);
  column.next_run_needs_setup = true;
  const long long steps = std::llround(tau_c * geo.tau_c / dem.dt);
  const long long natoms = static_cast<long long>(column.lmp->gather().size());
  long long n = natoms;
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  run_steps(*column.lmp, steps, column.next_run_needs_setup);
  MPI_Barrier(MPI_COMM_WORLD);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double bw_after = machine_bandwidth_gbs();
  if (rank != 0) return kExitOk;
  const double rate = static_cast<double>(steps) * static_cast<double>(n) / seconds;
  const nlohmann::json out = {{"case", case_path},
                              {"discs", n},
                              {"dem_steps", steps},
                              {"tau_c_timed", tau_c},
                              {"mpi_ranks", ranks},
                              {"seconds", seconds},
                              {"atom_steps_per_s", rate},
                              {"bandwidth_gbs_before", bw_before},
                              {"bandwidth_gbs_after", bw_after},
                              {"atom_steps_per_s_per_gbs", rate / (0.5 * (bw_before + bw_after))}};
  if (as_json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "bench dem: " << n << " discs, " << steps << " steps (" << tau_c << " tau_c of collapse), "
              << ranks << " rank(s): " << rate / 1e6 << " M atom-steps/s; memory bandwidth " << bw_before
              << " / " << bw_after << " GB/s (before / after)\n";
  }
  return kExitOk;
}

/// Fix lbm/psm's timers over the timed collapse of `bench coupled`, with the wall time and the lbm-only rate
/// of the same grid before and after: what bench_coupled prints.
struct CoupledTiming {
  long long n_discs = 0;
  double prep_s = 0, wall_s = 0;
  FixLbmPsm::Timers t0, t1;
  double mlups_before = 0, mlups_after = 0;
  int ranks = 1;
  /// Several ranks: each rank's seconds over the timed run (fluid, mapping, exchange, comm, halo, columns).
  std::vector<double> per_rank;
  /// Several ranks: fix runout/psm_cuts at the end of the timed run (checks and re-sets since the setup).
  FixPsmCuts::Stats cuts;
};
constexpr int kPerRankFields = 6;

/// The result of `bench coupled`, as JSON or as text.
void print_coupled(const std::string& case_path, const CaseGeometry& geo, const FluidPlan& plan,
                   const CoupledTiming& t, bool as_json) {
  const double wall_s = t.wall_s;
  const double steps = static_cast<double>(t.t1.fluid_steps - t.t0.fluid_steps);
  const double fluid_s = t.t1.fluid_s - t.t0.fluid_s, map_s = t.t1.mapping_s - t.t0.mapping_s,
               exch_s = t.t1.exchange_s - t.t0.exchange_s;
  const double dem_s = std::max(0.0, wall_s - fluid_s - map_s - exch_s);
  const double cells = static_cast<double>(plan.nx) * plan.ny;
  const double per_tau_c = wall_s / steps * (geo.tau_c / plan.dt_fluid);
  const std::string coupling = plan.fix_params.coupling == FluidCoupling::ibb ? "ibb" : "psm";
  nlohmann::json out = {{"case", case_path},
                        {"coupling", coupling},
                        {"discs", t.n_discs},
                        {"nx", plan.nx},
                        {"ny", plan.ny},
                        {"tau", plan.tau},
                        {"dt_fluid_s", plan.dt_fluid},
                        {"substeps", plan.substeps},
                        {"fluid_steps", steps},
                        {"tau_c_timed", steps * plan.dt_fluid / geo.tau_c},
                        {"tau_c_s", geo.tau_c},
                        {"preparation_s", t.prep_s},
                        {"wall_s", wall_s},
                        {"per_fluid_step_ms",
                         {{"total", 1e3 * wall_s / steps},
                          {"fluid", 1e3 * fluid_s / steps},
                          {"mapping", 1e3 * map_s / steps},
                          {"exchange", 1e3 * exch_s / steps},
                          {"dem", 1e3 * dem_s / steps}}},
                        {"coupling_over_fluid", (map_s + exch_s) / fluid_s},
                        {"dem_share", dem_s / wall_s},
                        {"fluid_mlups_coupled", cells * steps / fluid_s / 1e6},
                        {"lbm_only_mlups_before", t.mlups_before},
                        {"lbm_only_mlups_after", t.mlups_after},
                        {"wall_s_per_tau_c", per_tau_c},
                        {"mpi_ranks", t.ranks}};
  nlohmann::json ranks = nlohmann::json::array();
  for (int r = 0; r < t.ranks && t.ranks > 1; ++r) {
    const double* v = &t.per_rank[static_cast<std::size_t>(r) * kPerRankFields];
    const double dem = std::max(0.0, wall_s - v[0] - v[1] - v[2] - v[3] - v[4]);
    ranks.push_back({{"rank", r},
                     {"columns", v[5]},
                     {"fluid", 1e3 * v[0] / steps},
                     {"mapping", 1e3 * v[1] / steps},
                     {"exchange", 1e3 * v[2] / steps},
                     {"reverse_comm", 1e3 * v[3] / steps},
                     {"halo", 1e3 * v[4] / steps},
                     {"dem", 1e3 * dem / steps}});
  }
  if (t.ranks > 1) {
    out["per_rank_per_fluid_step_ms"] = ranks;
    out["cuts"] = {{"checks", t.cuts.checks},
                   {"resets", t.cuts.resets},
                   {"ratio_in_use", t.cuts.ratio_in_use},
                   {"ratio_measured", t.cuts.ratio_measured},
                   {"imbalance_before", t.cuts.imbalance_before},
                   {"imbalance_after", t.cuts.imbalance_after},
                   {"columns", t.cuts.cuts}};
  }
  if (as_json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "bench coupled (" << coupling << "): " << t.n_discs << " discs, " << plan.nx << " x "
              << plan.ny << " cells, tau " << plan.tau << ", " << plan.substeps
              << " DEM steps per fluid step, " << steps << " fluid steps\n  per fluid step [ms]: total "
              << 1e3 * wall_s / steps << ", fluid " << 1e3 * fluid_s / steps << ", mapping "
              << 1e3 * map_s / steps << ", exchange " << 1e3 * exch_s / steps << ", DEM "
              << 1e3 * dem_s / steps << "\n  (mapping + exchange) / fluid = " << (map_s + exch_s) / fluid_s
              << "; fluid in the coupled run " << cells * steps / fluid_s / 1e6
              << " MLUPS, lbm only (same grid) " << t.mlups_before << " / " << t.mlups_after
              << " MLUPS (before / after)\n  wall time per simulated tau_c: " << per_tau_c << " s\n";
    for (const auto& r : ranks)
      std::cout << "  rank " << r["rank"] << " (" << r["columns"] << " columns) [ms]: fluid " << r["fluid"]
                << ", mapping " << r["mapping"] << ", exchange " << r["exchange"] << ", reverse comm "
                << r["reverse_comm"] << ", halo (waiting included) " << r["halo"] << ", DEM + waiting "
                << r["dem"] << "\n";
  }
}

/// Coupled step of a submerged case, part by part: the column is prepared, submerged (tank, fix lbm/psm; no
/// coupled rest: the timing does not depend on it), the gate removed, and `tau_c` characteristic times of the
/// collapse are timed with the fix's timers (fluid step, mapping, force exchange; DEM = the rest of the wall
/// time). The lbm-only rate of the same grid and operator (lbmcore's benchmark, no discs) is measured in the
/// same process, before and after, as the reference.
int bench_coupled(const std::string& case_path, double tau_c, const std::string& column_dir, bool as_json) {
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  CaseSpec spec{};
  nlohmann::json resolved;
  try {
    spec = load_case(case_path, resolved);
    if (spec.fluid != Fluid::water)
      throw InputError("fluid", "\"none\"", "bench coupled needs a submerged case (fluid \"water\")");
  } catch (const InputError& e) {
    if (rank_of_world() == 0) std::cerr << "runout: error: " << case_path << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const CaseGeometry geo = case_geometry(spec);
  CoupledTiming timing;
  const auto t_prep = Clock::now();
  // The preparation is untimed; with --column-dir a rerun loads the prepared column as `simulate` does.
  PreparedColumn column = obtain_column(
      spec, MPI_COMM_WORLD, "",
      {column_dir, column_dir.empty() ? "" : preparation_key(resolved, code_version_for_keys())});
  timing.prep_s = since(t_prep);
  CaseSpec no_rest = spec;
  no_rest.water.rest_tau_c = 0.0;
  const FluidPlan plan = submerge_column(no_rest, *column.lmp, column.next_run_needs_setup);
  FixLbmPsm& fix = fluid_fix(*column.lmp);

  // lbm-only reference: the same grid, operator, LES and tau, doubly periodic, no discs.
  lbm::BenchmarkConfig ref;
  ref.nx = plan.nx;
  ref.ny = plan.ny;
  ref.op = lbm::operator_from_string(spec.water.collision);
  ref.les = spec.water.les;
  ref.tau = plan.tau;
  ref.threads = 1;
  ref.steps = std::max(5L, std::min(50L, static_cast<long>(2e8 / (double(plan.nx) * plan.ny))));
  // One rank only: on several the reference would run the whole grid on every rank at once.
  if (ranks == 1) timing.mlups_before = lbm::benchmark_lbm(ref).mlups;

  if (has_gate(spec)) column.lmp->command(std::string("unfix ") + kGateFix);
  column.next_run_needs_setup = true;
  const long long fluid_steps = std::max(1LL, std::llround(tau_c * geo.tau_c / plan.dt_fluid));
  timing.n_discs = static_cast<long long>(column.lmp->gather().size());
  run_steps(*column.lmp, plan.substeps, column.next_run_needs_setup);  // setup outside the timing
  timing.t0 = fix.timers();
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t_run = Clock::now();
  run_steps(*column.lmp, fluid_steps * plan.substeps, column.next_run_needs_setup);
  MPI_Barrier(MPI_COMM_WORLD);
  timing.wall_s = since(t_run);
  timing.t1 = fix.timers();
  timing.ranks = ranks;
  if (ranks > 1) {
    const FixLbmPsm::Timers &a = timing.t0, &b = timing.t1;
    const double mine[kPerRankFields] = {b.fluid_s - a.fluid_s,       b.mapping_s - a.mapping_s,
                                         b.exchange_s - a.exchange_s, b.comm_s - a.comm_s,
                                         b.halo_s - a.halo_s,         static_cast<double>(fix.solver().nx())};
    timing.per_rank.resize(static_cast<std::size_t>(ranks) * kPerRankFields);
    MPI_Gather(mine, kPerRankFields, MPI_DOUBLE, timing.per_rank.data(), kPerRankFields, MPI_DOUBLE, 0,
               MPI_COMM_WORLD);
    auto* modify = column.lmp->lammps()->modify;
    const int cuts = modify->find_fix("cuts");
    if (cuts >= 0) timing.cuts = dynamic_cast<FixPsmCuts&>(*modify->fix[cuts]).stats();
  }
  if (ranks == 1) timing.mlups_after = lbm::benchmark_lbm(ref).mlups;
  if (rank_of_world() == 0) print_coupled(case_path, geo, plan, timing, as_json);
  return kExitOk;
}

/// `bench coupled --ranks 1,2,...`: the same benchmark once per rank count, each under
/// `mpirun -np N --oversubscribe` of this executable (--json), one after the other; prints each run's
/// breakdown and the speed-up of the wall time per fluid step against the first count.
int bench_coupled_ranks(const BenchOptions& o) {
  std::vector<nlohmann::json> runs;
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();  // mpirun's is not
  if (ec) throw SimulationError("cannot find this executable (/proc/self/exe): " + ec.message());
  for (int n : o.ranks) {
    std::string cmd = "mpirun -np " + std::to_string(n) + " --oversubscribe";
    if (geteuid() == 0) cmd += " --allow-run-as-root";
    cmd += " '" + self + "' bench coupled '" + o.case_path + "' --json --tau-c " + std::to_string(o.tau_c);
    // A prepared column belongs to the rank count that prepared it (column.cpp): one directory per count.
    if (!o.column_dir.empty()) cmd += " --column-dir '" + o.column_dir + "/ranks-" + std::to_string(n) + "'";
    cmd += " 2>&1";
    std::FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) throw SimulationError("cannot run " + cmd);
    std::string out, line;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, pipe)) out += buf;
    const int status = pclose(pipe);
    for (std::size_t a = 0, b; a < out.size(); a = b + 1) {
      b = out.find('\n', a);
      if (b == std::string::npos) b = out.size();
      if (out[a] == '{') line = out.substr(a, b - a);
    }
    if (status != 0 || line.empty())
      throw SimulationError("`" + cmd + "` failed (status " + std::to_string(status) + "): " + out);
    runs.push_back(nlohmann::json::parse(line));
  }
  const double base = runs.front()["per_fluid_step_ms"]["total"].get<double>();
  nlohmann::json all = nlohmann::json::array();
  for (auto& r : runs) {
    r["speedup"] = base / r["per_fluid_step_ms"]["total"].get<double>();
    all.push_back(r);
  }
  if (o.json) {
    std::cout << nlohmann::json{{"case", o.case_path}, {"runs", all}}.dump() << "\n";
    return kExitOk;
  }
  for (const auto& r : runs) {
    const auto& t = r["per_fluid_step_ms"];
    std::cout << r["mpi_ranks"] << " rank(s): " << r["nx"] << " x " << r["ny"] << " cells, " << r["discs"]
              << " discs, " << r["fluid_steps"] << " fluid steps; per fluid step " << t["total"]
              << " ms (fluid " << t["fluid"] << ", mapping " << t["mapping"] << ", exchange " << t["exchange"]
              << ", DEM " << t["dem"] << "); speed-up " << r["speedup"] << "\n";
    if (r.contains("per_rank_per_fluid_step_ms"))
      for (const auto& p : r["per_rank_per_fluid_step_ms"])
        std::cout << "  rank " << p["rank"] << " (" << p["columns"] << " columns) [ms]: fluid " << p["fluid"]
                  << ", mapping " << p["mapping"] << ", exchange " << p["exchange"] << ", reverse comm "
                  << p["reverse_comm"] << ", halo (waiting included) " << p["halo"] << ", DEM + waiting "
                  << p["dem"] << "\n";
    if (r.contains("cuts"))
      std::cout << "  cuts (fix runout/psm_cuts): " << r["cuts"]["checks"] << " checks, "
                << r["cuts"]["resets"] << " re-sets; grain/column cost measured "
                << r["cuts"]["ratio_measured"] << ", in use " << r["cuts"]["ratio_in_use"]
                << "; predicted max/mean " << r["cuts"]["imbalance_before"] << " -> "
                << r["cuts"]["imbalance_after"] << "; cuts at columns " << r["cuts"]["columns"] << "\n";
  }
  return kExitOk;
}

/// Runs one of the LAMMPS-driving benchmarks; whatever fails past the input checks exits 1.
int run_guarded(const std::function<int()>& bench) {
  try {
    return bench();
  } catch (const std::exception& e) {
    std::cerr << "runout: bench failed: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace

std::vector<Command> add_bench_commands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (a measured bound in the same run)");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchOptions>();
  std::vector<Command> commands;

  Command dem;
  dem.app = bench->add_subcommand("dem", "DEM throughput (atom-steps/s) of a case's collapse phase");
  dem.app->add_option("case", o->case_path, "case JSON")->required();
  dem.app->add_option("--tau-c", o->tau_c, "collapse time to time, in tau_c")
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  dem.app->add_flag("--json", o->json, "one JSON object");
  dem.needs_mpi = true;  // drives LAMMPS; may run under mpirun
  dem.run = [o] { return run_guarded([&o] { return bench_dem(o->case_path, o->tau_c, o->json); }); };
  commands.push_back(std::move(dem));

  Command coupled;
  coupled.app = bench->add_subcommand(
      "coupled", "Coupled step of a submerged case: fluid, mapping, force exchange and DEM per fluid step");
  coupled.app->add_option("case", o->case_path, "case JSON (fluid \"water\")")->required();
  coupled.app->add_option("--tau-c", o->tau_c, "collapse time to time, in tau_c")
      ->check(finite_number())
      ->check(CLI::PositiveNumber);
  coupled.app->add_option("--column-dir", o->column_dir,
                          "share prepared columns as `simulate --column-dir` does (the preparation "
                          "is not timed; this only saves its minutes on a rerun)");
  coupled.app->add_flag("--json", o->json, "one JSON object");
  coupled.app
      ->add_option("--ranks", o->ranks,
                   "MPI rank counts, e.g. 1,2: runs the benchmark once per count under mpirun "
                   "(--oversubscribe) and prints each breakdown and the speed-up against the first")
      ->delimiter(',')
      ->check(CLI::Range(1, 4096));
  coupled.needs_mpi = true;  // drives LAMMPS
  coupled.run = [o] {
    return run_guarded([&o] {
      if (!o->ranks.empty()) return bench_coupled_ranks(*o);
      return bench_coupled(o->case_path, o->tau_c, o->column_dir, o->json);
    });
  };
  commands.push_back(std::move(coupled));

  commands.push_back(add_bench_lbm(*bench));
  return commands;
}

}  // namespace runout::cli
