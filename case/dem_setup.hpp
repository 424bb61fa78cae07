// The LAMMPS commands of the granular model: box, contact law, walls, integration. One place, used by the
// collapse and by the contact tests, so the tests exercise exactly what the simulation runs.
#pragma once

#include <string>
#include <vector>

#include "case/case_spec.hpp"

namespace runout {

/// DEM quantities derived from a case.
struct DemParameters {
  double zeta;              // damping ratio of every grain-grain pair (tsuji: from contact.restitution;
                            // paper_code: of the smallest pair, the most damped)
  double tsuji_grains;      // `damping tsuji` input giving contact.restitution for every pair (tsuji only)
  double tsuji_walls;       // the same for walls.restitution
  double contact_time_min;  // contact time of two smallest discs [s]
  double dt;                // DEM time step = dt_factor * contact_time_min [s]
  double skin;              // neighbour skin [m]
  bool rotation;            // grains rotate (fix nve/sphere disc) or not (fix nve): dem.rotation
};
DemParameters derive_dem(const CaseSpec& spec);

/// `pair_style granular` + `pair_coeff` for grain-grain contacts, in the words of the case's contact.model
/// (paper_code ignores `tsuji_input`). `friction_deg` overrides the case's
/// friction (the deposition runs frictionless); rolling resistance is off when friction is zero. With
/// rolling resistance, a third command defines fix runout/rolling_history (ID kRollingHistoryFix) after the
/// pair: this LAMMPS negates a contact's rolling history when the contact changes sides in the neighbour
/// list (lammps-fix/fix_rolling_history.h).
inline constexpr const char* kRollingHistoryFix = "rolling_history";
std::vector<std::string> pair_commands(const ContactParams& c, double tsuji_input, double friction_deg);

/// `fix ID all wall/gran granular ...` with the wall contact law and a wall specification such as
/// "yplane 0 NULL". `contacts` stores per-atom wall forces (for force balances).
std::string wall_fix_command(const std::string& id, const ContactParams& c, double tsuji_input,
                             double friction_deg, const std::string& wall);

/// Units, 2D, atom style, box [xlo, xhi] x [ylo, yhi], then dynamics_commands.
std::vector<std::string> box_commands(double xlo, double xhi, double ylo, double yhi, double skin, double dt,
                                      bool rotation = true);

/// What a LAMMPS restart file does not restore: neighbour list, time integration of discs (with rotation:
/// nve/sphere disc; without: nve), time step. box_commands ends with these; a column read from its restart
/// file gets them again.
std::vector<std::string> dynamics_commands(double skin, double dt, bool rotation);

/// Formats a double for a LAMMPS command with full precision.
std::string num(double v);

}  // namespace runout
