// Geometric measurements on a 2D disc packing, as the paper measures a collapse.
// Pure functions on positions and radii: no LAMMPS, no I/O, so every construction is unit-tested on
// hand-built configurations (tests/collapse/test_measure.cpp).
#pragma once

#include <cstddef>
#include <vector>

namespace runout::measure {

/// One disc: centre (x, y) and radius r, SI units [m]. The base is the line y = 0.
struct Disc {
  double x;
  double y;
  double r;
};

/// Undirected contact graph in compressed-row form: the contacts of disc i are
/// neighbours[offsets[i] .. offsets[i+1]). Two discs are in contact when they overlap:
/// |c_i - c_j| < r_i + r_j (strictly; touching without overlap carries no force in a linear spring law).
struct ContactGraph {
  std::vector<std::size_t> offsets;  // size n + 1
  std::vector<int> neighbours;       // size 2 * number of contacts
  std::size_t degree(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// Builds the contact graph with a uniform cell list (cell size = 2 max radius): O(n).
ContactGraph build_contacts(const std::vector<Disc>& discs);

/// As above, but discs closer than (r_i + r_j)(1 + gap_tolerance) count as in contact. Resting contacts
/// carry overlaps of ~1e-5 d under a surface grain's weight; a residual vibration opens and closes them,
/// which makes a strict count flicker. A tolerance of ~1e-3 (a micrometre at the paper's grain size) counts
/// what is touching in any practical sense (collapse/time_loop.cpp uses measure.contact_gap_tolerance).
ContactGraph build_contacts(const std::vector<Disc>& discs, double gap_tolerance);

/// Membership mask of the largest contact-connected cluster (the paper's "main mass").
/// Ties between equally large clusters go to the one holding the lowest disc index (deterministic).
std::vector<bool> main_cluster(const ContactGraph& graph);

/// Discs that count for the front and height: members of the main mass with at least `min_contacts`
/// contacts to other members of the main mass (the paper: "furthest grain with at least three contacts to
/// the main mass", so that a runaway grain, or one resting loosely on the surface, does not count).
std::vector<bool> qualifying_discs(const ContactGraph& graph, const std::vector<bool>& main_mask,
                                   int min_contacts);

/// Front and height of the mass formed by `mask`.
struct Extent {
  double front_x = 0.0;   // max over masked discs of x + r [m]; 0 when the mask is empty
  int front_index = -1;   // the disc that defines it; -1 when the mask is empty
  double height = 0.0;    // max over masked discs of y + r [m]
  std::size_t count = 0;  // number of masked discs
};
Extent extent(const std::vector<Disc>& discs, const std::vector<bool>& mask);

/// Upper envelope of the masked discs, h(x) = max_i (y_i + sqrt(r_i^2 - (x - x_i)^2)) over the discs that
/// cover x, sampled at x_k = x0 + (k + 0.5) dx for k = 0..n-1. Where no masked disc covers x_k, h = 0 (bare
/// base). Exact for each sample point (not binned by centre).
std::vector<double> surface_profile(const std::vector<Disc>& discs, const std::vector<bool>& mask, double x0,
                                    double dx, std::size_t n);

/// Angle of attack of the flow front (Table 1 of the paper gives min and max at 3 tau_c but no construction;
/// this one is ours, see docs/METRICS.md). With the front tip at (front_x, 0) on the base, for every sample
/// of the surface profile at a distance s behind the front with skip <= s <= window (both in metres, the
/// defaults being 3 and 15 mean grain diameters), the chord angle theta(s) = atan(h(front_x - s) / s).
/// min_deg and max_deg range over those samples. A wedge of slope alpha gives alpha for every s.
struct AngleOfAttack {
  double min_deg = 0.0;
  double max_deg = 0.0;
  std::size_t samples = 0;  // 0 when no profile sample lies in the window (then min/max are NaN)
};
AngleOfAttack angle_of_attack(const std::vector<double>& profile_x, const std::vector<double>& profile_h,
                              double front_x, double skip, double window);

/// The front of a flow (docs/METRICS.md, `flow_front_m`): from the main mass's contact front front_x, the
/// furthest disc edge reached through discs whose left edge lies within `gap` of the front found so far
/// (the sparse leading grains of a submerged flow run out along the base with fewer than three enduring
/// contacts, so the contact front lags them).
double flow_front(const std::vector<Disc>& discs, const std::vector<bool>& main, double front_x, double gap);

/// The grains of the flow behind a flow front: the main mass plus every disc whose left edge is at or
/// before the front.
std::vector<bool> flow_grains(const std::vector<Disc>& discs, const std::vector<bool>& main, double front);

/// How U and H of the densimetric Froude number Fr_d = U / sqrt(R g H) are built over the front window
/// (issue 16, point 7; the paper says "mean velocity of the front" and "mean front thickness" and no more).
/// The defaults are the construction of every run before it.
enum class FroudeVelocity {
  mean,          // mean horizontal velocity of the window's grains
  front_grain,   // horizontal velocity of the window's grain with the furthest edge (the flow front's grain)
  max,           // the largest horizontal velocity in the window
  mass_weighted  // sum m vx / sum m (discs of one density: weighted by r^2)
};
enum class FroudeHeight {
  mean,  // mean free-surface height of the flow over the window
  max,   // its largest sample
  rear   // its sample at the window's rear end (the first one)
};
struct FroudeConstruction {
  double window_diameters = 15.0;  // window length in mean diameters (the authors' post-processing: ~15 d)
  FroudeVelocity velocity = FroudeVelocity::mean;
  FroudeHeight height = FroudeHeight::mean;
  bool reduced_density = false;  // R = rho_d/rho_w - 1 (Kumar's thesis); false: rho_d/rho_w (the paper)
};

/// Fr_d at a front: the window is [front - window, front]; its grains are the `in_flow` discs whose right
/// edge lies in it; H from the flow's surface profile sampled every profile_dx over the window; the mixture
/// density rho_d = phi rho_s + (1 - phi) rho_w with phi = grain area in the window / (window x mean H),
/// whatever H the construction takes (phi is the layer's solid fraction).
struct FroudeSample {
  double velocity = 0.0;         // U [m/s]
  double thickness = 0.0;        // H [m]
  double mixture_density = 0.0;  // rho_d [kg/m^3]
  double froude = 0.0;           // 0 when the window holds no grain or H = 0
  std::size_t grains = 0;        // grains in the window
};
FroudeSample front_froude(const std::vector<Disc>& discs, const std::vector<double>& vx,
                          const std::vector<bool>& in_flow, double front, double window, double profile_dx,
                          const FroudeConstruction& c, double rho_s, double rho_w, double g);

}  // namespace runout::measure
