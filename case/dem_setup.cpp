#include "case/dem_setup.hpp"

#include <cmath>
#include <sstream>

#include "case/contact_law.hpp"
#include "common/math_constants.hpp"

namespace runout {

namespace {
double tan_deg(double deg) { return std::tan(deg * kPi / 180.0); }

/// The authors' law (cb-geo/2d-lbm-dem, src/main.c, force_grains and force_WallB) in pair granular's words.
/// Theirs, per metre of depth (masses rho pi r^2, as ours): fn = -kg dn - nug vn, then `if (fn < 0) fn = 0`;
/// ft = -kt vt dt capped at mu fn; force_WallB: fn = -km dn - num vn clipped the same way, ft = ktm vt capped
/// at mumb fn. kn, eta_n and eta_t are therefore the same numbers in our units (N/m^2 and N s/m^2 per metre
/// of depth; LAMMPS's forces on per-metre masses are per metre too):
///   hooke kn eta_n ... damping velocity: Fn = kn dn - eta_n vn, a constant coefficient (their nug, num);
///   limit_damping: Fn clipped at >= 0 (their `if (fn < 0) fn = 0`), so friction also vanishes there;
///   tangential linear_nohistory x mu: Ft = -x eta_n vt capped at mu Fn, no spring, no history; x = eta_t /
///     eta_n gives their viscous coefficient (kt dt = 1.11 N s/m^2 between grains, ktm = 2e6 on the base);
///   no rolling keyword: their murf torque is not a rolling resistance (contact_law.hpp, docs/CASE.md).
/// Not reproduced: their contact torque -max(ft r_i, fn murf r_i r_j) (one-signed, tiny); LAMMPS applies Ft
/// at the contact point (torque r x Ft); dem.rotation "suppressed" (contact.rotation) removes spin
/// altogether.
std::string paper_code_law_words(const ContactParams& c, double mu) {
  return "hooke " + num(c.kn) + " " + num(c.normal_damping) + " tangential linear_nohistory " +
         num(c.tangential_damping / c.normal_damping) + " " + num(mu) + " damping velocity limit_damping";
}

/// True when the law has `rolling sds` (runout's law with rolling friction and friction).
bool has_rolling(const ContactParams& c, double friction_deg) {
  return c.model != ContactModel::paper_code && c.rolling_friction > 0.0 && friction_deg > 0.0;
}

/// The shared contact-law words of pair_coeff and wall/gran granular.
std::string law_words(const ContactParams& c, double tsuji_input, double friction_deg) {
  const double mu = tan_deg(friction_deg);
  if (c.model == ContactModel::paper_code) return paper_code_law_words(c, mu);
  std::string s = "hooke " + num(c.kn) + " " + num(tsuji_input) + " tangential linear_history " + num(c.kt) +
                  " " + num(c.tangential_damping_ratio) + " " + num(mu) + " damping tsuji";
  if (has_rolling(c, friction_deg))
    s += " rolling sds " + num(c.rolling_stiffness) + " 0 " + num(c.rolling_friction);
  return s;
}
}  // namespace

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

DemParameters derive_dem(const CaseSpec& spec) {
  DemParameters d{};
  const double r_min = spec.grains.r_min * spec.grains.scale;
  const double m_min = disc_mass(spec.grains.density, r_min);
  d.rotation = spec.dem.rotation;
  if (spec.contact.model == ContactModel::paper_code) {
    // No Tsuji inputs. The step is the authors' rule on the undamped contact time (dem.dt_factor's default
    // for this law is 0.01 sqrt(2)): pi / omega_0 of two r_min discs, or of an r_min disc on a wall.
    d.zeta = dashpot_zeta(spec.contact.normal_damping, spec.contact.kn, 0.5 * m_min);
    d.contact_time_min =
        std::min(contact_time(spec.contact.kn, 0.5 * m_min, 1.0), contact_time(spec.walls.kn, m_min, 1.0));
  } else {
    d.zeta = zeta_from_restitution(spec.contact.restitution);
    d.tsuji_grains = tsuji_input_for_restitution(spec.contact.restitution, "contact.restitution");
    d.tsuji_walls = tsuji_input_for_restitution(spec.walls.restitution, "walls.restitution");
    // Smallest pair: two r_min discs (m_eff = m/2). A disc on a wall has m_eff = m: a longer contact.
    d.contact_time_min = contact_time(spec.contact.kn, 0.5 * m_min, spec.contact.restitution);
    d.contact_time_min =
        std::min(d.contact_time_min, contact_time(spec.walls.kn, m_min, spec.walls.restitution));
  }
  d.dt = spec.dem.dt_factor * d.contact_time_min;
  d.skin = spec.dem.skin_radii * spec.grains.r_max * spec.grains.scale;
  return d;
}

std::vector<std::string> pair_commands(const ContactParams& c, double tsuji_input, double friction_deg) {
  std::vector<std::string> commands = {"pair_style granular",
                                       "pair_coeff * * " + law_words(c, tsuji_input, friction_deg)};
  // The history is tangential displacement (3 values), then rolling (3): fix runout/rolling_history keeps
  // the rolling part the same on both sides of a contact, which this LAMMPS does not (docs/fix_lbm_psm.md).
  if (has_rolling(c, friction_deg))
    commands.push_back(std::string("fix ") + kRollingHistoryFix + " all runout/rolling_history index 3");
  return commands;
}

std::string wall_fix_command(const std::string& id, const ContactParams& c, double tsuji_input,
                             double friction_deg, const std::string& wall) {
  return "fix " + id + " all wall/gran granular " + law_words(c, tsuji_input, friction_deg) + " " + wall +
         " contacts";
}

std::vector<std::string> box_commands(double xlo, double xhi, double ylo, double yhi, double skin, double dt,
                                      bool rotation) {
  const double zhalf = 0.5 * (xhi - xlo + yhi - ylo);  // any positive depth: 2D
  std::vector<std::string> c = {
      "units si",
      "dimension 2",
      "atom_style sphere",
      "boundary f f p",
      "atom_modify map array",
      "comm_modify vel yes",
      "region box block " + num(xlo) + " " + num(xhi) + " " + num(ylo) + " " + num(yhi) + " " + num(-zhalf) +
          " " + num(zhalf),
      "create_box 1 box",
  };
  for (auto& line : dynamics_commands(skin, dt, rotation)) c.push_back(std::move(line));
  return c;
}

std::vector<std::string> dynamics_commands(double skin, double dt, bool rotation) {
  // comm_modify vel is stored in a restart file (COMM_VEL) but is repeated: granular pairs need it. Without
  // rotation, fix nve integrates positions only: omega stays 0 and contact torques are dropped.
  return {
      "comm_modify vel yes",
      "neighbor " + num(skin) + " bin",
      "neigh_modify delay 0 every 1 check yes",
      rotation ? "fix integrate all nve/sphere disc" : "fix integrate all nve",
      "fix plane all enforce2d",
      "timestep " + num(dt),
      "thermo_modify lost ignore",
  };
}

}  // namespace runout
