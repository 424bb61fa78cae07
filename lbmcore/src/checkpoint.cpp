// Binary checkpoint of the full solver state. Native byte order and IEEE doubles, versioned: restart on the
// same kind of machine continues bit-identically (tested in test_io.cpp).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"

namespace runout::lbm {
namespace {

constexpr char kMagic[8] = {'L', 'B', 'M', 'C', 'O', 'R', 'E', '1'};
// Version 2 added the population storage precision (version 1 files are double precision and still read).
// Version 3 added the streaming pattern, the in-place layout and the in-place step's pending obstacle force;
// versions 1 and 2 hold two-grid populations (post-collision, each direction in its own array) and are read
// into the layout of the loading solver's streaming.
constexpr std::uint32_t kVersion = 3;

class Writer {
 public:
  explicit Writer(const std::string& path) : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
    if (!out_) throw IoError("checkpoint: cannot open '" + path + "' for writing");
  }
  template <class T>
  void pod(const T& v) {
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>
  void vec(const V& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()),
               static_cast<std::streamsize>(v.size() * sizeof(typename V::value_type)));
  }
  void finish() {
    out_.write(kMagic, sizeof kMagic);
    out_.flush();
    if (!out_) throw IoError("checkpoint: write to '" + path_ + "' failed (disk full?)");
  }

 private:
  std::string path_;
  std::ofstream out_;
};

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw IoError("checkpoint: cannot open '" + path + "' for reading");
  }
  template <class T>
  T pod() {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
    return v;
  }
  template <class T>
  std::vector<T> vec(std::uint64_t max_size) {
    const auto n = pod<std::uint64_t>();
    if (n > max_size)
      throw IoError("checkpoint '" + path_ + "': array of " + std::to_string(n) + " elements is corrupt");
    std::vector<T> v(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    check();
    return v;
  }
  void magic() {
    char m[8];
    in_.read(m, sizeof m);
    check();
    if (std::memcmp(m, kMagic, sizeof m) != 0)
      throw IoError("checkpoint '" + path_ + "': not an lbmcore checkpoint");
  }

 private:
  void check() {
    if (!in_) throw IoError("checkpoint '" + path_ + "': truncated or unreadable");
  }
  std::string path_;
  std::ifstream in_;
};

}  // namespace

void Solver::save_checkpoint(const std::string& path) const {
  Writer w(path);
  w.pod(kMagic);
  w.pod(kVersion);
  const SolverConfig& c = cfg_;
  w.pod(c.nx);
  w.pod(c.ny);
  w.pod(static_cast<std::int32_t>(c.collision.op));
  w.pod(c.collision.tau);
  w.pod(c.collision.trt_magic);
  w.pod(c.collision.mrt.s_e);
  w.pod(c.collision.mrt.s_eps);
  w.pod(c.collision.mrt.s_q);
  w.pod(static_cast<std::int32_t>(c.collision.les));
  w.pod(c.collision.smagorinsky);
  for (const SideBoundary& b : c.boundary) {
    w.pod(static_cast<std::int32_t>(b.type));
    w.pod(b.ux);
    w.pod(b.uy);
    w.pod(b.rho);
    w.vec(b.profile_ux);
    w.vec(b.profile_uy);
  }
  w.pod(c.force_x);
  w.pod(c.force_y);
  w.pod(static_cast<std::int32_t>(c.per_cell_force));
  w.pod(c.check_interval);
  w.pod(c.max_lattice_velocity);
  w.pod(c.min_tau_minus_half);
  w.pod(static_cast<std::int32_t>(c.precision));
  w.pod(static_cast<std::int32_t>(in_place_ ? Streaming::kInPlace : Streaming::kTwoGrid));
  w.pod(static_cast<std::int32_t>(phase_));
  w.pod(step_);
  w.pod(num_obstacles_);
  w.pod(static_cast<std::uint64_t>(stride_));  // distance between the 9 population arrays below
  if (single_) {
    w.vec(g_[cur_]);  // the stored floats (f - w), so that a restart continues bit-identically
  } else {
    w.vec(f_[cur_]);
  }
  w.vec(solid_);
  w.vec(cell_fx_);
  w.vec(cell_fy_);
  w.vec(obstacle_force_next_);
  // Interpolated bounce-back links, sorted so that the file does not depend on hash order.
  std::vector<std::pair<std::uint64_t, double>> links(link_q_.begin(), link_q_.end());
  std::sort(links.begin(), links.end());
  std::vector<std::uint64_t> keys;
  std::vector<double> values;
  for (const auto& [k, v] : links) keys.push_back(k), values.push_back(v);
  w.vec(keys);
  w.vec(values);
  w.finish();
}

Solver Solver::load_checkpoint(const std::string& path) {
  Reader r(path);
  r.magic();
  const auto version = r.pod<std::uint32_t>();
  if (version < 1 || version > kVersion) {
    throw IoError("checkpoint '" + path + "': version " + std::to_string(version) + ", this build reads " +
                  std::to_string(kVersion));
  }
  SolverConfig c;
  c.nx = r.pod<int>();
  c.ny = r.pod<int>();
  if (c.nx < 2 || c.ny < 2 || static_cast<double>(c.nx) * c.ny > 1e10)
    throw IoError("checkpoint '" + path + "': corrupt grid size");
  const std::uint64_t n = static_cast<std::uint64_t>(c.nx) * c.ny;
  c.collision.op = static_cast<Operator>(r.pod<std::int32_t>());
  c.collision.tau = r.pod<double>();
  c.collision.trt_magic = r.pod<double>();
  c.collision.mrt.s_e = r.pod<double>();
  c.collision.mrt.s_eps = r.pod<double>();
  c.collision.mrt.s_q = r.pod<double>();
  c.collision.les = r.pod<std::int32_t>() != 0;
  c.collision.smagorinsky = r.pod<double>();
  for (SideBoundary& b : c.boundary) {
    b.type = static_cast<BoundaryType>(r.pod<std::int32_t>());
    b.ux = r.pod<double>();
    b.uy = r.pod<double>();
    b.rho = r.pod<double>();
    b.profile_ux = r.vec<double>(n);
    b.profile_uy = r.vec<double>(n);
  }
  c.force_x = r.pod<double>();
  c.force_y = r.pod<double>();
  c.per_cell_force = r.pod<std::int32_t>() != 0;
  c.check_interval = r.pod<int>();
  c.max_lattice_velocity = r.pod<double>();
  c.min_tau_minus_half = r.pod<double>();
  if (version >= 2) {
    const auto p = r.pod<std::int32_t>();
    if (p != static_cast<std::int32_t>(Precision::kFloat64) &&
        p != static_cast<std::int32_t>(Precision::kFloat32))
      throw IoError("checkpoint '" + path + "': corrupt precision " + std::to_string(p));
    c.precision = static_cast<Precision>(p);
  }
  int phase = 0;
  bool natural_layout = true;  // each direction in its own array (two grids, or a version 1-2 file)
  if (version >= 3) {
    const auto st = r.pod<std::int32_t>();
    phase = r.pod<std::int32_t>();
    if ((st != static_cast<std::int32_t>(Streaming::kInPlace) &&
         st != static_cast<std::int32_t>(Streaming::kTwoGrid)) ||
        phase < 0 || phase > 1 || (st == static_cast<std::int32_t>(Streaming::kTwoGrid) && phase != 0))
      throw IoError("checkpoint '" + path + "': corrupt streaming " + std::to_string(st) + " / layout " +
                    std::to_string(phase));
    c.streaming = static_cast<Streaming>(st);
    natural_layout = c.streaming == Streaming::kTwoGrid;
  }
  Solver s(c);
  s.step_ = r.pod<long>();
  s.num_obstacles_ = r.pod<int>();
  // Version 1 padded each array to a multiple of 8 cells; version 2 records its stride (padding changes).
  const std::uint64_t stride = version >= 2 ? r.pod<std::uint64_t>() : (n + 7) / 8 * 8;
  if (stride < n || stride > n + 4096) throw IoError("checkpoint '" + path + "': corrupt population stride");
  std::vector<double> f;
  std::vector<float> g;
  if (s.single_) {
    g = r.vec<float>(9 * stride);
  } else {
    f = r.vec<double>(9 * stride);
  }
  auto solid = r.vec<std::int32_t>(n);
  auto fx = r.vec<double>(n);
  auto fy = r.vec<double>(n);
  auto force_next = version >= 3 ? r.vec<double>(2 * (static_cast<std::uint64_t>(s.num_obstacles_) + 1))
                                 : std::vector<double>();
  const auto keys = r.vec<std::uint64_t>(9 * n);
  const auto values = r.vec<double>(9 * n);
  r.magic();
  if (keys.size() != values.size()) throw IoError("checkpoint '" + path + "': corrupt link table");
  for (std::size_t k = 0; k < keys.size(); ++k) s.link_q_[keys[k]] = values[k];
  if ((s.single_ ? g.size() : f.size()) != 9 * stride || solid.size() != n ||
      fx.size() != s.cell_fx_.size() || fy.size() != s.cell_fy_.size())
    throw IoError("checkpoint '" + path + "': array sizes do not match the " + std::to_string(c.nx) + " x " +
                  std::to_string(c.ny) + " grid");
  // A two-grid file read by an in-place solver goes into layout 0 (directions swapped).
  const bool swap = natural_layout && s.in_place_;
  for (int q = 0; q < 9; ++q) {
    const int to = swap ? d2q9::kOpp[q] : q;
    for (std::uint64_t idx = 0; idx < n; ++idx) {
      if (s.single_) {
        s.g_[s.cur_][s.pop(to, idx)] = g[q * stride + idx];
      } else {
        s.f_[s.cur_][s.pop(to, idx)] = f[q * stride + idx];
      }
    }
  }
  s.phase_ = phase;
  s.solid_ = std::move(solid);
  s.cell_fx_ = std::move(fx);
  s.cell_fy_ = std::move(fy);
  s.dirty_ = true;
  if (!s.link_q_.empty() && s.in_place_) s.use_two_grid();  // an old file with interpolated obstacles
  if (!force_next.empty()) {
    s.classify();  // sizes the obstacle forces; classify() zeroes them
    if (force_next.size() != s.obstacle_force_next_.size())
      throw IoError("checkpoint '" + path + "': corrupt pending obstacle force");
    s.obstacle_force_next_ = std::move(force_next);
  }
  return s;
}

}  // namespace runout::lbm
