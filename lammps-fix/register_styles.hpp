// Registers runout's own LAMMPS styles into a LAMMPS instance created by our program.
//
// The Debian LAMMPS package has no PLUGIN package, so styles cannot be loaded at run time. In this LAMMPS
// version Modify::fix_map (style name -> creator) is public: inserting our creators before the first `fix`
// command that names them is exactly what PLUGIN does internally. Call once per instance, right after
// constructing it.
#pragma once

namespace LAMMPS_NS {
class LAMMPS;
}

namespace runout {

/// Style names this project adds (for --help and tests).
inline constexpr const char* kRegisteredFixStyles[] = {"runout/guard", "lbm/psm", "runout/rolling_history"};

void register_styles(LAMMPS_NS::LAMMPS* lmp);

}  // namespace runout
