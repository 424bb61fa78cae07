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

// Appends one covered cell. The records (~18 MB per step on the paper's grid) are written once and read
// by the stream-collide pass after it has streamed the populations, so they would not survive in cache:
// with AVX the whole 32-byte record is assembled in a register and streamed (no read-for-ownership, half
// the memory traffic of ordinary stores).
inline void emit_cell(PsmField::CellVector& cells, int i, int j, double eps, std::int32_t p0, std::int32_t p1,
                      double share0) {
#if defined(__AVX__)
  static_assert(sizeof(PsmField::Cell) == 32 && alignof(PsmField::Cell) == 32, "one streamed record");
  static_assert(offsetof(PsmField::Cell, particle) == 8 && offsetof(PsmField::Cell, eps) == 16 &&
                    offsetof(PsmField::Cell, share0) == 24,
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
  // Lanes 0..3: (i, j), (p0, p1), eps, share0.
  const __m256i record = _mm256_set_epi64x(bits(share0), bits(eps), pack(p0, p1), pack(i, j));
  PsmField::Cell& slot = cells.emplace_back();  // no write (CellVector default-initialises)
  _mm256_stream_si256(reinterpret_cast<__m256i*>(&slot), record);
#else
  PsmField::Cell& c = cells.emplace_back();
  c.i = i;
  c.j = j;
  c.particle[0] = p0;
  c.particle[1] = p1;
  c.eps = eps;
  c.share0 = share0;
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
      const auto add = [&](RowAccumulator& a, double fraction) {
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
      };
      const int ia = d.raster.i_begin(), ib = d.raster.i_end();
      if (ia >= 0 && ib < nx_) {
        // Wholly inside the grid's columns (nearly every disc): no wrap or clip per cell.
        d.raster.row(incidence_[k].j, 1e-14,
                     [&](int i, double fraction) { add(row_[static_cast<std::size_t>(i)], fraction); });
        imin = std::min(imin, ia);
        imax = std::max(imax, ib);
        continue;
      }
      d.raster.row(incidence_[k].j, 1e-14, [&](int i, double fraction) {
        if (periodic_x_) {
          i = ((i % nx_) + nx_) % nx_;
        } else if (i < 0 || i >= nx_) {
          return;
        }
        add(row_[static_cast<std::size_t>(i)], fraction);
        imin = std::min(imin, i);
        imax = std::max(imax, i);
      });
    }
    for (int i = imin; i <= imax; ++i) {
      RowAccumulator& a = row_[static_cast<std::size_t>(i)];
      if (a.particle[0] < 0) continue;
      double eps, share0 = 1.0;
      if (a.particle[1] < 0) {
        eps = std::min(1.0, a.eps[0]);
      } else {
        const double sum = a.eps[0] + a.eps[1];
        eps = std::min(1.0, sum);
        share0 = a.eps[0] / sum;
      }
      emit_cell(cells_, i, jj, eps, a.particle[0], a.particle[1], share0);
      a.particle[0] = a.particle[1] = -1;  // the fractions are written with the owner
    }
  }
#if defined(__AVX__)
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

void PsmField::begin_loads(int threads) {
  partial_threads_ = std::max(1, threads);
  partial_loads_.assign(static_cast<std::size_t>(partial_threads_) * state_.size(), ParticleLoad{});
}

void PsmField::end_loads() {
  const std::size_t n = state_.size();
  loads_.assign(n, ParticleLoad{});
  for (int t = 0; t < partial_threads_; ++t) {
    const ParticleLoad* part = partial_loads_.data() + static_cast<std::size_t>(t) * n;
    for (std::size_t p = 0; p < n; ++p) {
      loads_[p].fx += part[p].fx;
      loads_[p].fy += part[p].fy;
      loads_[p].torque += part[p].torque;
    }
  }
}

}  // namespace runout::lbm
