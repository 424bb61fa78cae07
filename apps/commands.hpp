// Subcommand modules of the runout CLI. Each module registers its options on a parent CLI11 app and returns
// what to run when the user selected it; main() parses, then runs the selected one. Modules live in their own
// files (cmd_*.cpp) so that the CLI grows without one file knowing every command.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

namespace runout::cli {

/// Exit codes shared by every command (README): 0 ok, 1 failed, 2 bad input, 3 a paper check failed.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitCheckFailed = 3;

/// A check for floating-point options: the value is a finite number. CLI11's Range and PositiveNumber compare
/// with < and >, which NaN passes ("--timeout nan" was accepted); chain this before them.
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(v))
          return "Value " + text + " is not a finite number";
        return {};
      },
      "FINITE");
}

struct Command {
  CLI::App* app = nullptr;   // the registered subcommand
  std::function<int()> run;  // runs it (after parsing); returns the exit code
  bool needs_mpi = false;    // main() initialises MPI only for commands that drive LAMMPS
};

/// `runout simulate CASE --out DIR` (apps/cmd_simulate.cpp): one collapse case.
Command add_simulate(CLI::App& app);
/// `runout resolve CASE` (apps/cmd_case.cpp): the resolved case, every default filled in.
Command add_resolve(CLI::App& app);
/// `runout case-doc` (apps/cmd_case.cpp): every case parameter as Markdown.
Command add_case_doc(CLI::App& app);
/// `runout bench dem|coupled|lbm` (apps/cmd_bench.cpp): the group, its LAMMPS-driving benchmarks and lbm's.
std::vector<Command> add_bench_commands(CLI::App& app);
/// `runout bench lbm ...` (apps/cmd_bench_lbm.cpp): lbmcore throughput against its roofline bound.
Command add_bench_lbm(CLI::App& bench);
/// `runout fluid SCENE.json --out DIR` (apps/cmd_fluid.cpp): a fluid-only scene.
Command add_fluid(CLI::App& app);
/// `runout validate|plan|run` (apps/cmd_campaign.cpp): studies, the runner, the database.
std::vector<Command> add_campaign_commands(CLI::App& app);
/// `runout status|show` (apps/cmd_db.cpp): what a results database holds.
std::vector<Command> add_db_commands(CLI::App& app);
/// `runout export|import` (apps/cmd_exchange.cpp): a study's results as a small file, and back.
std::vector<Command> add_exchange_commands(CLI::App& app);
/// `runout report|check` (apps/cmd_report.cpp): tables, figures and the paper's claims from a database.
std::vector<Command> add_report_commands(CLI::App& app);

}  // namespace runout::cli
