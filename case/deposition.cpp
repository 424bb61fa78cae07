#include "case/deposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/math_constants.hpp"

namespace runout {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

/// Cells of size 2 r_max over the column's width; rows are added as the deposit grows.
class ColumnGrid {
 public:
  ColumnGrid(double width, double cell)
      : cell_(cell), nx_(std::max(1, static_cast<int>(std::ceil(width / cell)))) {}

  void insert(int id, double x, double y) {
    const int row = std::max(0, static_cast<int>(y / cell_));
    if (static_cast<std::size_t>(row + 1) * nx_ > cells_.size())
      cells_.resize(static_cast<std::size_t>(row + 1) * nx_);
    cells_[static_cast<std::size_t>(row) * nx_ + column(x)].push_back(id);
  }

  /// Visits every disc in the columns of cells that intersect [x - reach, x + reach], rows in [y_lo, y_hi].
  template <class Visit>
  void visit(double x, double reach, double y_lo, double y_hi, Visit&& f) const {
    const int c0 = column(x - reach), c1 = column(x + reach);
    const int rows = static_cast<int>(cells_.size() / nx_);
    // Clamp in floating point first: y_hi may be huge (a disc falling from infinity).
    const int r0 = static_cast<int>(std::clamp(std::floor(y_lo / cell_), 0.0, static_cast<double>(rows)));
    const int r1 =
        static_cast<int>(std::clamp(std::floor(y_hi / cell_), -1.0, static_cast<double>(rows - 1)));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        for (int id : cells_[static_cast<std::size_t>(r) * nx_ + c]) f(id);
  }

 private:
  int column(double x) const { return std::clamp(static_cast<int>(std::floor(x / cell_)), 0, nx_ - 1); }
  double cell_;
  int nx_;
  std::vector<std::vector<int>> cells_;
};

enum class Rest { moving, base, wall, two_discs };

struct Placer {
  const DepositionBox& box;
  const std::vector<measure::Disc>& discs;
  const ColumnGrid& grid;
  double reach;  // r + r_max: the farthest centre distance of a possible contact partner

  /// Falls vertically from (x, y) (y may be +inf) onto the highest support below. Returns the support
  /// index, or -1 for the base.
  int fall(double x, double r, double& y) const {
    double best = r;  // the base
    int support = -1;
    const double y_hi = std::isfinite(y) ? y + 1e-12 : std::numeric_limits<double>::max() / 4;
    grid.visit(x, reach, 0.0, std::isfinite(y) ? y + reach : y_hi, [&](int k) {
      const auto& d = discs[k];
      const double R = r + d.r, dx = x - d.x;
      if (std::abs(dx) >= R) return;
      const double yc = d.y + std::sqrt(R * R - dx * dx);
      if (yc < y - 1e-12 && yc > best) {
        best = yc;
        support = k;
      }
    });
    y = best;
    return support;
  }
};

/// Angle travelled from theta0 to theta when rolling in direction dir (+1: clockwise, to the right).
double travelled(double theta0, double theta, int dir) {
  double phi = dir > 0 ? theta0 - theta : theta - theta0;
  phi = std::fmod(phi, kTwoPi);
  if (phi < 0) phi += kTwoPi;
  return phi;
}

}  // namespace

DepositionResult deposit_column(const DepositionBox& box, Rng& rng,
                                const std::function<double(Rng&)>& radius) {
  DepositionResult result;
  std::vector<measure::Disc> discs;
  ColumnGrid grid(box.width, 2.0 * box.r_max);
  const double target = box.height;
  // Skyline in bins of r_max / 2: deposition stops when the surface is above `target` everywhere.
  // (bins tile [0, width] exactly, so every bin centre can be covered).
  const int nbins = std::max(1, static_cast<int>(std::ceil(box.width / (0.5 * box.r_max))));
  const double bin = box.width / nbins;
  std::vector<double> skyline(nbins, 0.0);
  const double eps = 1e-12;

  while (true) {
    const double r = radius(rng);
    double x = r + (box.width - 2.0 * r) * rng.uniform();
    double y = std::numeric_limits<double>::infinity();
    Placer placer{box, discs, grid, r + box.r_max};
    int support = placer.fall(x, r, y);
    for (int event = 0; event < 10000 && support >= 0; ++event) {
      // Roll over `support` (centre c, centre distance R) downhill until the next contact.
      const auto& s = discs[support];
      const double R = r + s.r;
      const double theta0 = std::atan2(y - s.y, x - s.x);
      const int dir = x > s.x ? +1 : (x < s.x ? -1 : (rng.uniform() < 0.5 ? -1 : +1));
      const double phi_end = dir > 0 ? theta0 : kPi - theta0;  // to the support's equator
      if (phi_end <= eps) {                                    // already beside the support: fall
        support = placer.fall(x, r, y);
        continue;
      }
      double phi_best = phi_end;
      Rest rest = Rest::moving;
      int next = -1;
      // The base.
      const double sb = (r - s.y) / R;
      if (sb >= 0.0 && sb <= 1.0) {
        const double th = dir > 0 ? std::asin(sb) : kPi - std::asin(sb);
        const double phi = travelled(theta0, th, dir);
        if (phi <= phi_best) phi_best = phi, rest = Rest::base;
      }
      // The side wall in the rolling direction.
      const double xw = dir > 0 ? box.width - r : r;
      const double cw = (xw - s.x) / R;
      if (cw >= -1.0 && cw <= 1.0) {
        const double phi = travelled(theta0, std::acos(cw), dir);
        if (phi > eps && phi <= phi_best) phi_best = phi, rest = Rest::wall;
      }
      // Other discs: intersections of the rolling circle with their contact circles.
      grid.visit(s.x, R + box.r_max + r, s.y - R - r - box.r_max, s.y + R + r + box.r_max, [&](int k) {
        if (k == support) return;
        const auto& d = discs[k];
        const double Rk = r + d.r, dx = d.x - s.x, dy = d.y - s.y;
        const double dist = std::hypot(dx, dy);
        if (dist >= R + Rk || dist <= std::abs(R - Rk) || dist == 0.0) return;
        const double a = (R * R - Rk * Rk + dist * dist) / (2.0 * dist);
        const double half = std::acos(std::clamp(a / R, -1.0, 1.0));
        const double beta = std::atan2(dy, dx);
        for (double th : {beta - half, beta + half}) {
          const double phi = travelled(theta0, th, dir);
          if (phi > eps && phi < phi_best) phi_best = phi, rest = Rest::two_discs, next = k;
        }
      });
      const double th = dir > 0 ? theta0 - phi_best : theta0 + phi_best;
      x = s.x + R * std::cos(th);
      y = s.y + R * std::sin(th);
      if (rest == Rest::base || rest == Rest::wall) break;
      if (rest == Rest::moving) {  // reached the equator: free fall past the support
        support = placer.fall(x, r, y);
        continue;
      }
      const auto& n = discs[next];
      if ((n.x - x) * (s.x - x) < 0.0) break;  // supports on either side: stable
      support = next;
    }
    x = std::clamp(x, r, box.width - r);
    y = std::max(y, r);
    const int id = static_cast<int>(discs.size());
    discs.push_back({x, y, r});
    grid.insert(id, x, y);
    const int b0 = std::max(0, static_cast<int>((x - r) / bin));
    const int b1 = std::min(nbins - 1, static_cast<int>((x + r) / bin));
    for (int b = b0; b <= b1; ++b) {
      const double xb = (b + 0.5) * bin, dx = xb - x;
      if (std::abs(dx) < r) skyline[b] = std::max(skyline[b], y + std::sqrt(r * r - dx * dx));
    }
    if ((discs.size() & 63u) == 0 && *std::min_element(skyline.begin(), skyline.end()) >= target) break;
  }
  result.deposited = discs.size();
  for (const auto& d : discs)
    if (d.y + d.r <= box.height) result.discs.push_back(d);
  return result;
}

}  // namespace runout
