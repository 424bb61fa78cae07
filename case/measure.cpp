// Geometric measurements on a 2D disc packing (see measure.hpp).
//
// The front and height follow Wang, Hosseini & Kumar, "Effect of initial volume on the run-out behavior of
// submerged granular columns": the front is the furthest grain that has at least three contacts to the main
// mass, so that runaway grains, or grains bouncing loosely over the surface, do not count. Everything here is
// a pure function of positions and radii, so each construction can be checked on hand-built packings.
#include "case/measure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/math_constants.hpp"

namespace runout::measure {
namespace {

// The single contact predicate, shared by every code path so that results do not depend on which path
// found a pair. Squared distances avoid a sqrt; the comparison is strict because touching discs carry no
// force in a linear spring law (measure.hpp).
bool overlaps(const Disc& a, const Disc& b) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  const double rs = a.r + b.r;
  return dx * dx + dy * dy < rs * rs;
}

void check_mask_size(std::size_t mask_size, std::size_t n, const char* who) {
  if (mask_size != n) {
    throw std::invalid_argument(std::string(who) + ": mask size " + std::to_string(mask_size) +
                                " does not match " + std::to_string(n) + " discs");
  }
}

// A disc's integer cell coordinates. int64 so that a domain of many cells in each direction cannot overflow.
struct CellCoord {
  std::int64_t cx;
  std::int64_t cy;
};

// Pairs (i, j), i < j, of overlapping discs. Only the "forward" half of the 3x3 stencil is visited from each
// cell, so every pair of neighbouring cells is examined once.
constexpr int kHalfStencil[4][2] = {{1, -1}, {1, 0}, {1, 1}, {0, 1}};

// Dense grid with a counting sort of discs by cell: O(n + cells). Used when the bounding box holds a number
// of cells comparable with n, which is the normal case for a collapsing column.
void pairs_dense(const std::vector<Disc>& discs, const std::vector<CellCoord>& cell, std::int64_t nx,
                 std::int64_t ny, std::vector<std::pair<int, int>>& pairs) {
  const std::size_t n = discs.size();
  const std::size_t ncells = static_cast<std::size_t>(nx * ny);
  auto id = [nx](std::int64_t cx, std::int64_t cy) { return static_cast<std::size_t>(cy * nx + cx); };
  std::vector<std::size_t> start(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[id(cell[i].cx, cell[i].cy) + 1];
  for (std::size_t c = 0; c < ncells; ++c) start[c + 1] += start[c];
  std::vector<int> order(n);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    // Ascending i within each cell keeps the enumeration deterministic.
    for (std::size_t i = 0; i < n; ++i) order[fill[id(cell[i].cx, cell[i].cy)]++] = static_cast<int>(i);
  }
  for (std::int64_t cy = 0; cy < ny; ++cy) {
    for (std::int64_t cx = 0; cx < nx; ++cx) {
      const std::size_t c = id(cx, cy);
      for (std::size_t a = start[c]; a < start[c + 1]; ++a) {
        const int i = order[a];
        for (std::size_t b = a + 1; b < start[c + 1]; ++b) {
          const int j = order[b];
          if (overlaps(discs[i], discs[j])) pairs.emplace_back(i, j);
        }
        for (const auto& s : kHalfStencil) {
          const std::int64_t ox = cx + s[0];
          const std::int64_t oy = cy + s[1];
          if (ox < 0 || ox >= nx || oy < 0 || oy >= ny) continue;
          const std::size_t o = id(ox, oy);
          for (std::size_t b = start[o]; b < start[o + 1]; ++b) {
            const int j = order[b];
            if (overlaps(discs[i], discs[j])) pairs.emplace_back(i, j);
          }
        }
      }
    }
  }
}

// Sparse fallback for a bounding box far larger than the packing (e.g. one grain thrown metres away): sort
// the occupied cells and look neighbours up by binary search, O(n log n) but with memory O(n) whatever the
// spread. It finds exactly the same pairs as the dense grid.
void pairs_sparse(const std::vector<Disc>& discs, const std::vector<CellCoord>& cell,
                  std::vector<std::pair<int, int>>& pairs) {
  const std::size_t n = discs.size();
  auto key_less = [](const CellCoord& a, const CellCoord& b) {
    return a.cx != b.cx ? a.cx < b.cx : a.cy < b.cy;
  };
  std::vector<int> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key_less(cell[a], cell[b]); });

  struct Run {
    CellCoord c;
    std::size_t begin;
    std::size_t end;
  };
  std::vector<Run> runs;
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a + 1;
    while (b < n && !key_less(cell[order[a]], cell[order[b]])) ++b;
    runs.push_back({cell[order[a]], a, b});
    a = b;
  }
  auto find = [&](std::int64_t cx, std::int64_t cy) -> const Run* {
    const CellCoord k{cx, cy};
    auto it = std::lower_bound(runs.begin(), runs.end(), k,
                               [&](const Run& r, const CellCoord& v) { return key_less(r.c, v); });
    if (it == runs.end() || key_less(k, it->c)) return nullptr;
    return &*it;
  };
  for (const Run& run : runs) {
    for (std::size_t a = run.begin; a < run.end; ++a) {
      const int i = order[a];
      for (std::size_t b = a + 1; b < run.end; ++b) {
        const int j = order[b];
        if (overlaps(discs[i], discs[j])) pairs.emplace_back(i, j);
      }
      for (const auto& s : kHalfStencil) {
        const Run* o = find(run.c.cx + s[0], run.c.cy + s[1]);
        if (o == nullptr) continue;
        for (std::size_t b = o->begin; b < o->end; ++b) {
          const int j = order[b];
          if (overlaps(discs[i], discs[j])) pairs.emplace_back(i, j);
        }
      }
    }
  }
}

}  // namespace

ContactGraph build_contacts(const std::vector<Disc>& discs) {
  const std::size_t n = discs.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("build_contacts: too many discs for int neighbour indices");
  }
  ContactGraph g;
  g.offsets.assign(n + 1, 0);
  if (n < 2) return g;  // no pair to test; offsets alone describe n = 0 and n = 1

  double rmax = 0.0;
  double xmin = std::numeric_limits<double>::infinity();
  double ymin = xmin;
  double xmax = -xmin;
  double ymax = -xmin;
  for (const Disc& d : discs) {
    if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.r) || d.r < 0.0) {
      throw std::invalid_argument("build_contacts: disc with non-finite position or invalid radius");
    }
    rmax = std::max(rmax, d.r);
    xmin = std::min(xmin, d.x);
    ymin = std::min(ymin, d.y);
    xmax = std::max(xmax, d.x);
    ymax = std::max(ymax, d.y);
  }
  if (rmax == 0.0) return g;  // point discs never overlap (distance < 0 is impossible)

  // Cell size 2 r_max: any overlapping pair is closer than r_i + r_j <= 2 r_max, so it lies in the same or an
  // adjacent cell, and the 3x3 stencil is complete.
  const double cell_size = 2.0 * rmax;
  const double span_x = (xmax - xmin) / cell_size;
  const double span_y = (ymax - ymin) / cell_size;
  constexpr double kMaxSpan = 4.0e18;  // keeps cell coordinates and cy * nx + cx inside int64
  if (!(span_x < kMaxSpan) || !(span_y < kMaxSpan)) {
    throw std::invalid_argument("build_contacts: packing spread too large relative to the disc size");
  }
  std::vector<CellCoord> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i].cx = static_cast<std::int64_t>(std::floor((discs[i].x - xmin) / cell_size));
    cell[i].cy = static_cast<std::int64_t>(std::floor((discs[i].y - ymin) / cell_size));
  }
  const std::int64_t nx = static_cast<std::int64_t>(std::floor(span_x)) + 1;
  const std::int64_t ny = static_cast<std::int64_t>(std::floor(span_y)) + 1;

  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(3 * n);  // a dense 2D packing has about 2 contacts per disc (mean coordination ~4)
  // Compare in floating point: nx * ny can overflow int64 when the spread is huge.
  if (static_cast<double>(nx) * static_cast<double>(ny) <= 4.0 * static_cast<double>(n) + 64.0) {
    pairs_dense(discs, cell, nx, ny, pairs);
  } else {
    pairs_sparse(discs, cell, pairs);
  }

  // Compressed rows by counting sort, then each (short) row sorted ascending so that the graph, and so every
  // traversal of it, is independent of the cell enumeration order.
  for (const auto& p : pairs) {
    ++g.offsets[static_cast<std::size_t>(p.first) + 1];
    ++g.offsets[static_cast<std::size_t>(p.second) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) g.offsets[i + 1] += g.offsets[i];
  g.neighbours.resize(g.offsets[n]);
  std::vector<std::size_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (const auto& p : pairs) {
    g.neighbours[fill[static_cast<std::size_t>(p.first)]++] = p.second;
    g.neighbours[fill[static_cast<std::size_t>(p.second)]++] = p.first;
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(g.neighbours.begin() + static_cast<std::ptrdiff_t>(g.offsets[i]),
              g.neighbours.begin() + static_cast<std::ptrdiff_t>(g.offsets[i + 1]));
  }
  return g;
}

std::vector<bool> main_cluster(const ContactGraph& graph) {
  const std::size_t n = graph.size();
  // Iterative BFS with an explicit queue: a recursive search would overflow the stack on a 50,000-disc
  // packing that is one long connected chain of contacts.
  constexpr int kUnvisited = -1;
  std::vector<int> label(n, kUnvisited);
  std::vector<int> queue;
  queue.reserve(n);
  int best_label = -1;
  std::size_t best_size = 0;
  int next_label = 0;
  // Seeds are taken in ascending index, so component k holds a lower minimum index than component k + 1;
  // keeping the first strictly largest one therefore implements the "lowest disc index" tie rule.
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (label[seed] != kUnvisited) continue;
    const int lab = next_label++;
    queue.clear();
    queue.push_back(static_cast<int>(seed));
    label[seed] = lab;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::size_t i = static_cast<std::size_t>(queue[head]);
      for (std::size_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(graph.neighbours[k]);
        if (label[j] == kUnvisited) {
          label[j] = lab;
          queue.push_back(static_cast<int>(j));
        }
      }
    }
    if (queue.size() > best_size) {
      best_size = queue.size();
      best_label = lab;
    }
  }
  std::vector<bool> mask(n, false);
  for (std::size_t i = 0; i < n; ++i) mask[i] = (label[i] == best_label);
  return mask;
}

std::vector<bool> qualifying_discs(const ContactGraph& graph, const std::vector<bool>& main_mask,
                                   int min_contacts) {
  const std::size_t n = graph.size();
  check_mask_size(main_mask.size(), n, "qualifying_discs");
  std::vector<bool> out(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (!main_mask[i]) continue;
    // Only contacts to the main mass count (the paper's "three contacts to the main mass"); with the main
    // cluster as mask every neighbour is a member anyway, but a caller may pass a narrower mask.
    long count = 0;
    for (std::size_t k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
      if (main_mask[static_cast<std::size_t>(graph.neighbours[k])]) ++count;
    }
    out[i] = count >= min_contacts;
  }
  return out;
}

Extent extent(const std::vector<Disc>& discs, const std::vector<bool>& mask) {
  check_mask_size(mask.size(), discs.size(), "extent");
  Extent e;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    if (!mask[i]) continue;
    const Disc& d = discs[i];
    const double front = d.x + d.r;
    const double top = d.y + d.r;
    // Strict comparisons: among discs reaching the same front the lowest index defines it (deterministic).
    if (e.count == 0 || front > e.front_x) {
      e.front_x = front;
      e.front_index = static_cast<int>(i);
    }
    if (e.count == 0 || top > e.height) e.height = top;
    ++e.count;
  }
  return e;
}

std::vector<double> surface_profile(const std::vector<Disc>& discs, const std::vector<bool>& mask, double x0,
                                    double dx, std::size_t n) {
  check_mask_size(mask.size(), discs.size(), "surface_profile");
  if (n == 0) return {};
  if (!(dx > 0.0) || !std::isfinite(dx) || !std::isfinite(x0)) {
    throw std::invalid_argument("surface_profile: need finite x0 and dx > 0");
  }
  // -inf marks "not covered yet", so that a covered sample takes the envelope of its covering discs even if
  // that were below the base; uncovered samples become the bare base, 0, at the end.
  constexpr double kUncovered = -std::numeric_limits<double>::infinity();
  std::vector<double> h(n, kUncovered);
  const double last = static_cast<double>(n - 1);
  for (std::size_t i = 0; i < discs.size(); ++i) {
    if (!mask[i]) continue;
    const Disc& d = discs[i];
    // Only the samples the disc covers: x_k in [x - r, x + r] <=> k in [(x - r - x0)/dx - 0.5, (x + r -
    // x0)/dx - 0.5]. The range is widened by one sample each way against rounding and every candidate
    // re-tested exactly, so the cost per disc is O(r / dx) and the result exact.
    const double klo = std::ceil((d.x - d.r - x0) / dx - 0.5) - 1.0;
    const double khi = std::floor((d.x + d.r - x0) / dx - 0.5) + 1.0;
    if (!(khi >= 0.0) || !(klo <= last)) continue;  // also skips NaN
    const std::size_t k0 = static_cast<std::size_t>(std::max(klo, 0.0));
    const std::size_t k1 = static_cast<std::size_t>(std::min(khi, last));
    for (std::size_t k = k0; k <= k1; ++k) {
      const double xk = x0 + (static_cast<double>(k) + 0.5) * dx;
      const double u = xk - d.x;
      const double q = d.r * d.r - u * u;
      if (q < 0.0) continue;  // not covered
      h[k] = std::max(h[k], d.y + std::sqrt(q));
    }
  }
  for (double& v : h) {
    if (v == kUncovered) v = 0.0;
  }
  return h;
}

AngleOfAttack angle_of_attack(const std::vector<double>& profile_x, const std::vector<double>& profile_h,
                              double front_x, double skip, double window) {
  // Our construction (the paper's Table 1 gives values but no definition): the chord from the front tip on
  // the base, (front_x, 0), to the surface at a distance s behind it. The first `skip` metres are ignored
  // because the tip is a few loose grains whose chord angle is noise; `window` limits the measurement to the
  // nose.
  constexpr double kRadToDeg = 180.0 / kPi;
  AngleOfAttack a;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  const std::size_t n = std::min(profile_x.size(), profile_h.size());
  for (std::size_t k = 0; k < n; ++k) {
    const double s = front_x - profile_x[k];
    // s > 0 as well: with skip = 0 the sample at the tip itself has no chord (h / 0).
    if (!(s >= skip) || !(s <= window) || !(s > 0.0) || !std::isfinite(profile_h[k])) continue;
    const double theta = std::atan(profile_h[k] / s) * kRadToDeg;
    lo = std::min(lo, theta);
    hi = std::max(hi, theta);
    ++a.samples;
  }
  if (a.samples == 0) {
    a.min_deg = std::numeric_limits<double>::quiet_NaN();
    a.max_deg = std::numeric_limits<double>::quiet_NaN();
  } else {
    a.min_deg = lo;
    a.max_deg = hi;
  }
  return a;
}

ContactGraph build_contacts(const std::vector<Disc>& discs, double gap_tolerance) {
  if (!(gap_tolerance >= 0.0)) throw std::invalid_argument("build_contacts: negative gap tolerance");
  if (gap_tolerance == 0.0) return build_contacts(discs);
  // Inflating every radius by the same factor turns the strict overlap test into
  // |c_i - c_j| < (r_i + r_j)(1 + gap_tolerance).
  std::vector<Disc> inflated(discs);
  for (auto& d : inflated) d.r *= 1.0 + gap_tolerance;
  return build_contacts(inflated);
}

double flow_front(const std::vector<Disc>& discs, const std::vector<bool>& main, double front_x, double gap) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < discs.size(); ++i)
    if (!main[i] || discs[i].x + discs[i].r > front_x) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return discs[a].x - discs[a].r < discs[b].x - discs[b].r; });
  double front = front_x;
  for (std::size_t i : order) {
    if (discs[i].x - discs[i].r > front + gap) break;  // sorted by left edge: no later disc connects either
    front = std::max(front, discs[i].x + discs[i].r);
  }
  return front;
}

std::vector<bool> flow_grains(const std::vector<Disc>& discs, const std::vector<bool>& main, double front) {
  std::vector<bool> in_flow(discs.size());
  for (std::size_t i = 0; i < discs.size(); ++i) in_flow[i] = main[i] || discs[i].x - discs[i].r <= front;
  return in_flow;
}

FroudeSample front_froude(const std::vector<Disc>& discs, const std::vector<double>& vx,
                          const std::vector<bool>& in_flow, double front, double window, double profile_dx,
                          const FroudeConstruction& c, double rho_s, double rho_w, double g) {
  FroudeSample f;
  const double x0 = front - window;
  double vx_sum = 0.0, vx_max = -std::numeric_limits<double>::infinity(), mv_sum = 0.0, m_sum = 0.0;
  double grain_area = 0.0, edge = -std::numeric_limits<double>::infinity(), vx_front = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    if (!in_flow[i] || d.x + d.r < x0) continue;
    vx_sum += vx[i];
    grain_area += kPi * d.r * d.r;
    vx_max = std::max(vx_max, vx[i]);
    mv_sum += d.r * d.r * vx[i];
    m_sum += d.r * d.r;
    if (d.x + d.r > edge) {
      edge = d.x + d.r;
      vx_front = vx[i];
    }
    ++n;
  }
  f.grains = n;
  if (n == 0) return f;
  switch (c.velocity) {
    case FroudeVelocity::mean:
      f.velocity = vx_sum / static_cast<double>(n);
      break;
    case FroudeVelocity::front_grain:
      f.velocity = vx_front;
      break;
    case FroudeVelocity::max:
      f.velocity = vx_max;
      break;
    case FroudeVelocity::mass_weighted:
      f.velocity = mv_sum / m_sum;
      break;
  }
  const auto cells = static_cast<std::size_t>(std::ceil(window / profile_dx));
  const auto h = surface_profile(discs, in_flow, x0, profile_dx, cells);
  double hsum = 0.0, hmax = 0.0;
  for (double v : h) {
    hsum += v;
    hmax = std::max(hmax, v);
  }
  const double h_mean = hsum / static_cast<double>(h.size());
  switch (c.height) {
    case FroudeHeight::mean:
      f.thickness = h_mean;
      break;
    case FroudeHeight::max:
      f.thickness = hmax;
      break;
    case FroudeHeight::rear:
      f.thickness = h.front();
      break;
  }
  const double phi = h_mean > 0.0 ? std::min(1.0, grain_area / (window * h_mean)) : 0.0;
  f.mixture_density = phi * rho_s + (1.0 - phi) * rho_w;
  const double ratio = c.reduced_density ? f.mixture_density / rho_w - 1.0 : f.mixture_density / rho_w;
  if (f.thickness > 0.0 && ratio > 0.0) f.froude = f.velocity / std::sqrt(ratio * g * f.thickness);
  return f;
}

}  // namespace runout::measure
