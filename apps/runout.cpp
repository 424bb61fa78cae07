// runout: the command-line front end. Each command lives in its own apps/cmd_*.cpp (apps/commands.hpp); this
// file parses, holds the MPI environment of the commands that need it, and runs the selected command.
// Exit codes: 0 ok, 1 failed, 2 bad input, 3 a paper check failed.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "apps/commands.hpp"

#ifndef RUNOUT_VERSION
#define RUNOUT_VERSION "unknown"
#endif
#include "runout_git_version.hpp"  // RUNOUT_GIT_COMMIT (generated at build time)

namespace {

using runout::cli::kExitBadInput;
using runout::cli::kExitOk;

/// MPI for the lifetime of the program (LAMMPS needs it even on one rank).
class MpiEnvironment {
 public:
  MpiEnvironment(int& argc, char**& argv) { MPI_Init(&argc, &argv); }
  ~MpiEnvironment() { MPI_Finalize(); }
  MpiEnvironment(const MpiEnvironment&) = delete;
  MpiEnvironment& operator=(const MpiEnvironment&) = delete;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"runout: submerged granular column collapse (LAMMPS DEM + lattice Boltzmann)", "runout"};
  app.require_subcommand(1);
  // `--help` shows each option's default (issue 19): subcommands inherit this from the app.
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", std::string(RUNOUT_VERSION) + " (" + RUNOUT_GIT_COMMIT + ")");

  // Registered in the order `runout --help` lists them.
  std::vector<runout::cli::Command> modules;
  modules.push_back(runout::cli::add_simulate(app));
  modules.push_back(runout::cli::add_resolve(app));
  for (auto& c : runout::cli::add_bench_commands(app)) modules.push_back(std::move(c));
  modules.push_back(runout::cli::add_case_doc(app));
  modules.push_back(runout::cli::add_fluid(app));
  for (auto& c : runout::cli::add_campaign_commands(app)) modules.push_back(std::move(c));
  for (auto& c : runout::cli::add_db_commands(app)) modules.push_back(std::move(c));
  for (auto& c : runout::cli::add_exchange_commands(app)) modules.push_back(std::move(c));
  for (auto& c : runout::cli::add_report_commands(app)) modules.push_back(std::move(c));
  modules.push_back(runout::cli::add_crosscheck(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  } catch (const CLI::CallForVersion& e) {
    app.exit(e);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  for (const auto& c : modules)
    if (*c.app) {
      // `bench coupled --ranks N,M`: launches mpirun once per count itself, so runs without MPI here.
      const CLI::Option* ranks = c.app->get_option_no_throw("--ranks");
      if (!c.needs_mpi || (ranks && ranks->count() > 0)) return c.run();
      MpiEnvironment mpi(argc, argv);  // LAMMPS-driving commands, or ones that may run under mpirun
      return c.run();
    }
  return kExitBadInput;
}
