#include "lbmcore/psm.hpp"

#include <algorithm>
#include <cmath>

#include "lbmcore/disc_coverage.hpp"
#include "lbmcore/errors.hpp"

namespace runout::lbm {

std::string to_string(PsmWeighting w) {
  return w == PsmWeighting::kNobleTorczynski ? "noble-torczynski" : "linear";
}

double psm_weight(PsmWeighting w, double eps, double tau) {
  if (w == PsmWeighting::kLinear) return eps;
  const double t = tau - 0.5;
  return eps * t / ((1.0 - eps) + t);
}

PsmField::PsmField(int nx, int ny, bool periodic_x, bool periodic_y, PsmWeighting weighting)
    : nx_(nx),
      ny_(ny),
      periodic_x_(periodic_x),
      periodic_y_(periodic_y),
      weighting_(weighting),
      entry_(static_cast<std::size_t>(nx) * ny, -1) {}

void PsmField::clear() {
  for (const Cell& c : cells_) entry_[static_cast<std::size_t>(c.j) * nx_ + c.i] = -1;
  cells_.clear();
  std::fill(loads_.begin(), loads_.end(), ParticleLoad{});
}

void PsmField::add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega) {
  if (particle < 0)
    throw ParameterError("PsmField::add_disc: particle index " + std::to_string(particle) + " < 0");
  const auto p = static_cast<std::size_t>(particle);
  if (centres_.size() < 2 * (p + 1)) {
    centres_.resize(2 * (p + 1), 0.0);
    loads_.resize(p + 1);
  }
  centres_[2 * p] = cx;
  centres_[2 * p + 1] = cy;
  for (const CellCoverage& cov : disc_coverage(cx, cy, r, nx_, ny_, periodic_x_, periodic_y_)) {
    // Rigid-body velocity at the cell centre, with the minimum-image offset on periodic axes.
    double rx = cov.i + 0.5 - cx, ry = cov.j + 0.5 - cy;
    if (periodic_x_) rx -= nx_ * std::round(rx / nx_);
    if (periodic_y_) ry -= ny_ * std::round(ry / ny_);
    const Owner o{particle, cov.fraction, vx - omega * ry, vy + omega * rx};
    int& e = entry_[static_cast<std::size_t>(cov.j) * nx_ + cov.i];
    if (e < 0) {
      e = static_cast<int>(cells_.size());
      Cell c;
      c.i = cov.i;
      c.j = cov.j;
      c.eps = std::min(1.0, cov.fraction);
      c.owner[0] = o;
      cells_.push_back(c);
      continue;
    }
    Cell& c = cells_[static_cast<std::size_t>(e)];
    if (c.owner[1].particle < 0) {
      c.owner[1] = o;
    } else if (o.eps > std::min(c.owner[0].eps, c.owner[1].eps)) {
      // A third disc in one cell (deep overlaps only): keep the two largest shares.
      Owner& weaker = c.owner[0].eps < c.owner[1].eps ? c.owner[0] : c.owner[1];
      weaker = o;
    }
    c.eps = std::min(1.0, c.owner[0].eps + (c.owner[1].particle >= 0 ? c.owner[1].eps : 0.0));
  }
}

void PsmField::accumulate_loads() {
  std::fill(loads_.begin(), loads_.end(), ParticleLoad{});
  for (const Cell& c : cells_) {
    const double e0 = c.owner[0].eps, e1 = c.owner[1].particle >= 0 ? c.owner[1].eps : 0.0;
    const double total = e0 + e1;
    if (total <= 0.0) continue;
    for (int k = 0; k < 2; ++k) {
      const Owner& o = c.owner[k];
      if (o.particle < 0) continue;
      const double share = o.eps / total;
      const auto p = static_cast<std::size_t>(o.particle);
      double rx = c.i + 0.5 - centres_[2 * p], ry = c.j + 0.5 - centres_[2 * p + 1];
      if (periodic_x_) rx -= nx_ * std::round(rx / nx_);
      if (periodic_y_) ry -= ny_ * std::round(ry / ny_);
      const double fx = share * c.fx, fy = share * c.fy;
      loads_[p].fx += fx;
      loads_[p].fy += fy;
      loads_[p].torque += rx * fy - ry * fx;
    }
  }
}

}  // namespace runout::lbm
