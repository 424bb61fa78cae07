#include "lbmcore/psm.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>

#include "lbmcore/disc_coverage.hpp"
#include "lbmcore/errors.hpp"

namespace runout::lbm {

std::string to_string(PsmWeighting w) {
  return w == PsmWeighting::kNobleTorczynski ? "noble-torczynski" : "linear";
}

PsmField::PsmField(int nx, int ny, bool periodic_x, bool periodic_y, PsmWeighting weighting)
    : nx_(nx),
      ny_(ny),
      periodic_x_(periodic_x),
      periodic_y_(periodic_y),
      weighting_(weighting),
      incidence_start_(static_cast<std::size_t>(ny) + 1, 0),
      row_(static_cast<std::size_t>(nx)),
      row_start_(static_cast<std::size_t>(ny) + 1, 0) {}

void PsmField::clear() {
  num_discs_ = 0;
  cells_.clear();
  std::fill(row_start_.begin(), row_start_.end(), 0u);
  std::fill(loads_.begin(), loads_.end(), ParticleLoad{});
  finalized_ = true;
}

void PsmField::add_disc(int particle, double cx, double cy, double r, double vx, double vy, double omega) {
  if (particle < 0)
    throw ParameterError("PsmField::add_disc: particle index " + std::to_string(particle) + " < 0");
  const auto p = static_cast<std::size_t>(particle);
  if (state_.size() < p + 1) {
    state_.resize(p + 1);
    loads_.resize(p + 1);
  }
  state_[p] = {cx, cy, vx, vy, omega};
  if (discs_.size() < num_discs_ + 1) discs_.resize(num_discs_ + 1);
  Disc& d = discs_[num_discs_++];
  d.particle = particle;
  d.raster.reset(cx, cy, r);
  finalized_ = false;
}

namespace {

// Appends one covered cell. The records (~40 MB per step on the paper's grid) are written once and read
// by the stream-collide pass after it has streamed the populations, so they would not survive in cache:
// with AVX-512 the whole 64-byte line is assembled in a register and streamed (no read-for-ownership,
// half the memory traffic of ordinary stores).
inline void emit_cell(PsmField::CellVector& cells, int i, int j, double eps, double usx, double usy,
                      std::int32_t p0, std::int32_t p1, double share0) {
#if defined(__AVX512F__)
  static_assert(sizeof(PsmField::Cell) == 64 && alignof(PsmField::Cell) == 64, "one cache line per cell");
  static_assert(offsetof(PsmField::Cell, eps) == 8 && offsetof(PsmField::Cell, particle) == 32 &&
                    offsetof(PsmField::Cell, fy) == 56,
                "the lane layout below");
  const auto pack = [](std::int32_t lo, std::int32_t hi) {
    return static_cast<long long>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(hi)) << 32) |
                                  static_cast<std::uint32_t>(lo));
  };
  const auto bits = [](double d) {
    long long b;
    std::memcpy(&b, &d, sizeof b);
    return b;
  };
  // Lanes 0..7: (i, j), eps, usx, usy, (p0, p1), share0, fx = 0, fy = 0.
  const __m512i line =
      _mm512_set_epi64(0, 0, bits(share0), pack(p0, p1), bits(usy), bits(usx), bits(eps), pack(i, j));
  PsmField::Cell& slot = cells.emplace_back();  // no write (CellVector default-initialises)
  _mm512_stream_si512(reinterpret_cast<__m512i*>(&slot), line);
#else
  PsmField::Cell& c = cells.emplace_back();
  c.i = i;
  c.j = j;
  c.eps = eps;
  c.usx = usx;
  c.usy = usy;
  c.particle[0] = p0;
  c.particle[1] = p1;
  c.share0 = share0;
  c.fx = c.fy = 0.0;
#endif
}

}  // namespace

void PsmField::finalize() {
  if (finalized_) return;
  // Which discs span which rows: counting sort of (disc, row) by the wrapped row.
  const auto wrap_row = [&](int j) { return periodic_y_ ? ((j % ny_) + ny_) % ny_ : j; };
  std::fill(incidence_start_.begin(), incidence_start_.end(), 0u);
  std::size_t total = 0;
  for (std::size_t d = 0; d < num_discs_; ++d) {
    const DiscRaster& r = discs_[d].raster;
    for (int j = r.j_begin(); j <= r.j_end(); ++j) {
      const int jj = wrap_row(j);
      if (jj < 0 || jj >= ny_) continue;
      ++incidence_start_[static_cast<std::size_t>(jj) + 1];
      ++total;
    }
  }
  for (int j = 0; j < ny_; ++j) incidence_start_[j + 1] += incidence_start_[j];
  incidence_.resize(total);
  {
    std::vector<std::uint32_t> fill(incidence_start_.begin(), incidence_start_.end() - 1);
    for (std::size_t d = 0; d < num_discs_; ++d) {
      const DiscRaster& r = discs_[d].raster;
      for (int j = r.j_begin(); j <= r.j_end(); ++j) {
        const int jj = wrap_row(j);
        if (jj < 0 || jj >= ny_) continue;
        incidence_[fill[static_cast<std::size_t>(jj)]++] = {static_cast<std::int32_t>(d), j};
      }
    }
  }
  // Sweep the rows: accumulate each disc's fractions in the row buffer, then emit its covered cells in
  // column order and empty the buffer over the columns used.
  cells_.clear();  // keeps its capacity: after the first steps the records are written without growing
  for (int jj = 0; jj < ny_; ++jj) {
    row_start_[static_cast<std::size_t>(jj)] = static_cast<std::uint32_t>(cells_.size());
    const std::uint32_t b = incidence_start_[jj], e = incidence_start_[jj + 1];
    if (b == e) continue;
    int imin = nx_, imax = -1;
    for (std::uint32_t k = b; k < e; ++k) {
      const Disc& d = discs_[static_cast<std::size_t>(incidence_[k].disc)];
      d.raster.row(incidence_[k].j, 1e-14, [&](int i, double fraction) {
        if (periodic_x_) {
          i = ((i % nx_) + nx_) % nx_;
        } else if (i < 0 || i >= nx_) {
          return;
        }
        RowAccumulator& a = row_[static_cast<std::size_t>(i)];
        if (a.particle[0] < 0) {
          a.particle[0] = d.particle;
          a.eps[0] = fraction;
        } else if (a.particle[1] < 0) {
          a.particle[1] = d.particle;
          a.eps[1] = fraction;
        } else if (fraction > std::min(a.eps[0], a.eps[1])) {
          // A third disc in one cell (deep overlaps only): keep the two largest shares.
          const int weaker = a.eps[0] < a.eps[1] ? 0 : 1;
          a.particle[weaker] = d.particle;
          a.eps[weaker] = fraction;
        }
        imin = std::min(imin, i);
        imax = std::max(imax, i);
      });
    }
    for (int i = imin; i <= imax; ++i) {
      RowAccumulator& a = row_[static_cast<std::size_t>(i)];
      if (a.particle[0] < 0) continue;
      double ux, uy, eps, usx, usy, share0 = 1.0;
      solid_velocity(a.particle[0], i, jj, ux, uy);
      if (a.particle[1] < 0) {
        eps = std::min(1.0, a.eps[0]);
        usx = ux;
        usy = uy;
      } else {
        double ux1, uy1;
        solid_velocity(a.particle[1], i, jj, ux1, uy1);
        const double sum = a.eps[0] + a.eps[1];
        eps = std::min(1.0, sum);
        share0 = a.eps[0] / sum;
        usx = share0 * ux + (1.0 - share0) * ux1;
        usy = share0 * uy + (1.0 - share0) * uy1;
      }
      emit_cell(cells_, i, jj, eps, usx, usy, a.particle[0], a.particle[1], share0);
      a.particle[0] = a.particle[1] = -1;  // the fractions are written with the owner
    }
  }
#if defined(__AVX512F__)
  _mm_sfence();  // the streaming stores of emit_cell, visible before the kernel reads the cells
#endif
  row_start_[static_cast<std::size_t>(ny_)] = static_cast<std::uint32_t>(cells_.size());
  finalized_ = true;
}

void PsmField::require_finalized(const char* what) const {
  if (!finalized_)
    throw std::logic_error(
        std::string("PsmField::") + what +
        ": discs were added since the last finalize() (call finalize() or Solver::step())");
}

const PsmField::CellVector& PsmField::cells() const {
  require_finalized("cells");
  return cells_;
}

const std::vector<std::uint32_t>& PsmField::row_start() const {
  require_finalized("row_start");
  return row_start_;
}

int PsmField::cell_entry(int i, int j) const {
  require_finalized("cell_entry");
  if (i < 0 || i >= nx_ || j < 0 || j >= ny_) return -1;
  const auto first = cells_.begin() + row_start_[static_cast<std::size_t>(j)];
  const auto last = cells_.begin() + row_start_[static_cast<std::size_t>(j) + 1];
  const auto it = std::lower_bound(first, last, i, [](const Cell& c, int col) { return c.i < col; });
  return it != last && it->i == i ? static_cast<int>(it - cells_.begin()) : -1;
}

std::vector<double> PsmField::solid_fraction() const {
  require_finalized("solid_fraction");
  std::vector<double> eps(static_cast<std::size_t>(nx_) * ny_, 0.0);
  for (const Cell& c : cells_) eps[static_cast<std::size_t>(c.j) * nx_ + c.i] = c.eps;
  return eps;
}

void PsmField::accumulate_loads() {
  std::fill(loads_.begin(), loads_.end(), ParticleLoad{});
  for (const Cell& c : cells_) {
    for (int k = 0; k < 2; ++k) {
      const std::int32_t p = c.particle[k];
      if (p < 0) continue;
      const double share = k == 0 ? c.share0 : 1.0 - c.share0;
      const Particle& s = state_[static_cast<std::size_t>(p)];
      double rx = c.i + 0.5 - s.cx, ry = c.j + 0.5 - s.cy;
      if (periodic_x_) rx -= nx_ * std::round(rx / nx_);
      if (periodic_y_) ry -= ny_ * std::round(ry / ny_);
      const double fx = share * c.fx, fy = share * c.fy;
      ParticleLoad& l = loads_[static_cast<std::size_t>(p)];
      l.fx += fx;
      l.fy += fy;
      l.torque += rx * fy - ry * fx;
    }
  }
}

}  // namespace runout::lbm
