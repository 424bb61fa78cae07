// `runout fluid permeability ...` (apps/cmd_permeability.cpp): Darcy permeability of windows of a grain list,
// registered under `runout fluid`. Declared here, not in commands.hpp, which is part of the simulation-code
// fingerprint (cmake/git_version.cmake): a new measurement command must not make done runs stale.
#pragma once

#include "apps/commands.hpp"

namespace runout::cli {

Command add_fluid_permeability(CLI::App& fluid);

}  // namespace runout::cli
