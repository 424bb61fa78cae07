#include "lbmcore/ibb.hpp"

#include <algorithm>
#include <cmath>

#include "lbmcore/d2q9.hpp"
#include "lbmcore/errors.hpp"

namespace runout::lbm {

using namespace d2q9;

IbbField::IbbField(int nx, int ny, bool periodic_x, bool periodic_y)
    : nx_(nx), ny_(ny), periodic_x_(periodic_x), periodic_y_(periodic_y) {}

void IbbField::clear() {
  order_.clear();
  state_.clear();
  finalized_ = false;
}

void IbbField::add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega,
                        long key) {
  if (particle < 0)
    throw ParameterError("IbbField::add_disc: particle index " + std::to_string(particle) + " < 0");
  if (!(r > 0.0)) throw ParameterError("IbbField::add_disc: radius " + std::to_string(r) + " must be > 0");
  const auto p = static_cast<std::size_t>(particle);
  if (state_.size() <= p) state_.resize(p + 1);
  Particle& s = state_[p];
  s.cx = cx;
  s.cy = cy;
  s.vx = vx;
  s.vy = vy;
  s.omega = omega;
  s.r = r;
  s.key = key;
  order_.push_back(particle);
  finalized_ = false;
}

namespace {

// Nodes i whose centre x = i + 0.5 can lie within `radius` of cx on a row at offset dy from the centre,
// widened by `margin` nodes on either side: [ia, ib] (a few nodes about cx where none can).
void chord(double cx, double dy, double radius, int margin, int& ia, int& ib) {
  const double half = std::sqrt(std::max(0.0, radius * radius - dy * dy));
  ia = static_cast<int>(std::floor(cx - 0.5 - half)) - margin;
  ib = static_cast<int>(std::ceil(cx - 0.5 + half)) + margin;
}

}  // namespace

void IbbField::finalize(const std::vector<std::int32_t>& blocked) {
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  if (owner_.empty()) {
    owner_.assign(n, -1);
    previous_owner_.assign(n, -1);
  }
  // The current geometry becomes the previous one; only the listed nodes are touched. Keyed discs: the last
  // step's index becomes this step's index of the same key (kAbsent if it is not added this step).
  index_of_key_.clear();
  for (const std::int32_t p : order_) {
    const long key = state_[static_cast<std::size_t>(p)].key;
    if (key >= 0) index_of_key_.emplace(key, p);
  }
  // This step's index of each of the last step's discs, looked up once per disc rather than per solid node.
  now_index_.resize(keys_.size());
  for (std::size_t before = 0; before < keys_.size(); ++before) {
    const long key = keys_[before];
    const auto it = key < 0 ? index_of_key_.end() : index_of_key_.find(key);
    now_index_[before] =
        key < 0 ? static_cast<std::int32_t>(before) : (it == index_of_key_.end() ? kAbsent : it->second);
  }
  const auto now_index = [&](std::int32_t before) {
    return static_cast<std::size_t>(before) < now_index_.size() ? now_index_[before] : before;
  };
  for (std::uint32_t idx : previous_solid_nodes_) previous_owner_[idx] = -1;
  for (std::uint32_t idx : solid_nodes_) previous_owner_[idx] = now_index(owner_[idx]), owner_[idx] = -1;
  keys_.assign(state_.size(), -1);
  for (const std::int32_t p : order_)
    keys_[static_cast<std::size_t>(p)] = state_[static_cast<std::size_t>(p)].key;
  previous_solid_nodes_.swap(solid_nodes_);
  solid_nodes_.clear();
  links_.clear();
  boundary_nodes_.clear();
  link_start_.clear();
  // Wrapped node coordinate along an axis, or -1 outside a non-periodic side.
  const auto wrap = [](int k, int size, bool periodic) {
    if (k >= 0 && k < size) return k;
    if (!periodic) return -1;
    return ((k % size) + size) % size;
  };
  for (const std::int32_t p : order_) {
    const Particle& s = state_[static_cast<std::size_t>(p)];
    const int i0 = static_cast<int>(std::floor(s.cx - s.r)) - 1,
              i1 = static_cast<int>(std::ceil(s.cx + s.r)) + 1;
    const int j0 = static_cast<int>(std::floor(s.cy - s.r)) - 1,
              j1 = static_cast<int>(std::ceil(s.cy + s.r)) + 1;
    for (int j = j0; j <= j1; ++j) {
      const int wj = wrap(j, ny_, periodic_y_);
      if (wj < 0) continue;
      // Only the row's chord can pass the test below: visit it, widened by a node on either side of the
      // rounding, and keep the exact test so that the nodes and their order are those of the whole row.
      int ia, ib;
      chord(s.cx, j + 0.5 - s.cy, s.r, 1, ia, ib);
      for (int i = std::max(i0, ia); i <= std::min(i1, ib); ++i) {
        const int wi = wrap(i, nx_, periodic_x_);
        if (wi < 0) continue;
        const double dx = i + 0.5 - s.cx, dy = j + 0.5 - s.cy;
        if (dx * dx + dy * dy > s.r * s.r) continue;
        const std::size_t idx = static_cast<std::size_t>(wj) * nx_ + wi;
        if (owner_[idx] >= 0 || blocked[idx] >= 0) continue;
        owner_[idx] = p;
        solid_nodes_.push_back(static_cast<std::uint32_t>(idx));
      }
    }
  }
  // Cut links, grouped by fluid node: every node of a disc's box (which holds the disc's solid nodes and
  // their neighbours) is visited once (stamp_), and a fluid node gets a link for each solid neighbour x_b =
  // x_f + c_p, the wall at x_f + q c_p with q the smaller root in (0, 1] of |x_f + q c_p - X|^2 = r^2 (x_f
  // lies outside every disc, x_b inside its owner's). No sort: the kernel needs the links per node, not in
  // grid order.
  if (stamp_.size() != n) stamp_.assign(n, 0);
  if (++epoch_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    epoch_ = 1;
  }
  for (const std::int32_t disc : order_) {
    const Particle& s = state_[static_cast<std::size_t>(disc)];
    const int i0 = static_cast<int>(std::floor(s.cx - s.r)) - 1,
              i1 = static_cast<int>(std::ceil(s.cx + s.r)) + 1;
    const int j0 = static_cast<int>(std::floor(s.cy - s.r)) - 1,
              j1 = static_cast<int>(std::ceil(s.cy + s.r)) + 1;
    // The test below takes the minimum image of the arm; where no periodic axis is shorter than the disc's
    // reach that image is the unwrapped offset (up to rounding), and only the row's chord of radius
    // r + 1.5 (widened by two nodes) can pass it. Else the whole row.
    const double reach = s.r + 1.5;
    const bool chords =
        (!periodic_x_ || 2.0 * (reach + 3.0) < nx_) && (!periodic_y_ || 2.0 * (reach + 3.0) < ny_);
    for (int j = j0; j <= j1; ++j) {
      const int fj = wrap(j, ny_, periodic_y_);
      if (fj < 0) continue;
      int ia = i0, ib = i1;
      if (chords) chord(s.cx, j + 0.5 - s.cy, reach, 2, ia, ib);
      for (int i = std::max(i0, ia); i <= std::min(i1, ib); ++i) {
        const int fi = wrap(i, nx_, periodic_x_);
        if (fi < 0) continue;
        const std::size_t f = static_cast<std::size_t>(fj) * nx_ + fi;
        if (stamp_[f] == epoch_ || owner_[f] >= 0 || blocked[f] >= 0) continue;
        // A node with a solid neighbour of this disc lies within r + sqrt(2) of its centre; one near another
        // disc only is found from that disc's box.
        double ex, ey;
        arm(disc, fi + 0.5, fj + 0.5, ex, ey);
        if (ex * ex + ey * ey > (s.r + 1.5) * (s.r + 1.5)) continue;
        stamp_[f] = epoch_;
        const std::size_t first = links_.size();
        for (int p = 1; p < kQ; ++p) {
          const int bi = wrap(fi + kCx[p], nx_, periodic_x_), bj = wrap(fj + kCy[p], ny_, periodic_y_);
          if (bi < 0 || bj < 0) continue;
          const std::int32_t owner = owner_[static_cast<std::size_t>(bj) * nx_ + bi];
          if (owner < 0) continue;
          const double r = state_[static_cast<std::size_t>(owner)].r;
          double dx, dy;
          arm(owner, fi + 0.5, fj + 0.5, dx, dy);
          const double a = kCx[p] * kCx[p] + kCy[p] * kCy[p];
          const double bq = 2.0 * (dx * kCx[p] + dy * kCy[p]);
          const double c = dx * dx + dy * dy - r * r;
          const double root = std::max(0.0, bq * bq - 4.0 * a * c);
          const double q = std::clamp((-bq - std::sqrt(root)) / (2.0 * a), 1e-6, 1.0);
          links_.push_back({static_cast<std::uint32_t>(f), owner, static_cast<std::int8_t>(p), q});
        }
        if (links_.size() > first) {
          boundary_nodes_.push_back(static_cast<std::uint32_t>(f));
          link_start_.push_back(static_cast<std::uint32_t>(first));
        }
      }
    }
  }
  link_start_.push_back(static_cast<std::uint32_t>(links_.size()));
  loads_.assign(state_.size(), ParticleLoad{});
  exchange_ = Exchange{};
  finalized_ = true;
}

}  // namespace runout::lbm
