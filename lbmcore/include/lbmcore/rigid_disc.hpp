#pragma once
// The rigid-body motion of a disc in lattice units, shared by the two moving-disc couplings (PsmField,
// IbbField): the lever arm to a point and the surface velocity there.
#include <cmath>

namespace runout::lbm {

/// Centre (cells), velocity (cells/step) and angular velocity (1/step) of one disc.
struct RigidDisc {
  double cx = 0.0, cy = 0.0, vx = 0.0, vy = 0.0, omega = 0.0;
};

/// Lever arm (rx, ry) from the disc's centre to the point (x, y), minimum image on the periodic axes of an
/// nx x ny lattice.
inline void lever_arm(const RigidDisc& d, double x, double y, int nx, int ny, bool periodic_x,
                      bool periodic_y, double& rx, double& ry) {
  rx = x - d.cx;
  ry = y - d.cy;
  if (periodic_x) rx -= nx * std::round(rx / nx);
  if (periodic_y) ry -= ny * std::round(ry / ny);
}

/// Rigid-body velocity v + omega x r of the disc at lever arm (rx, ry).
inline void surface_velocity(const RigidDisc& d, double rx, double ry, double& ux, double& uy) {
  ux = d.vx - d.omega * ry;
  uy = d.vy + d.omega * rx;
}

}  // namespace runout::lbm
