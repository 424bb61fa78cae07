#include "collapse/lammps_session.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "atom.h"
#include "common/math_constants.hpp"
#include "domain.h"
#include "input.h"
#include "lammps-fix/register_styles.hpp"
#include "lammps.h"
#include "library.h"
#include "update.h"

namespace runout {

std::vector<measure::Disc> GrainState::discs() const {
  std::vector<measure::Disc> out(size());
  for (std::size_t i = 0; i < size(); ++i) out[i] = {x[i], y[i], r[i]};
  return out;
}

bool is_ascii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; });
}

AsciiPathAliases::~AsciiPathAliases() {
  if (root_.empty()) return;
  std::error_code ec;
  for (const auto& kv : links_) std::filesystem::remove(kv.second, ec);  // the links, never their targets
  std::filesystem::remove(root_, ec);
}

std::string AsciiPathAliases::ascii(const std::filesystem::path& path) {
  if (is_ascii(path.string())) return path.string();
  const std::filesystem::path abs = std::filesystem::absolute(path);
  const std::filesystem::path parent = abs.parent_path();
  if (!is_ascii(abs.filename().string()))
    throw std::runtime_error("the file name " + abs.filename().string() +
                             " is not ASCII, which LAMMPS cannot take in a command");
  auto it = links_.find(parent.string());
  if (it == links_.end()) {
    if (root_.empty()) {
      std::error_code ec;
      std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
      if (ec || !is_ascii(tmp.string())) tmp = "/tmp";
      std::string pattern = (tmp / "runout-paths-XXXXXX").string();
      if (!mkdtemp(pattern.data()))
        throw std::runtime_error("cannot make a directory for ASCII path aliases in " + tmp.string());
      root_ = pattern;
    }
    const std::filesystem::path link = root_ / ("d" + std::to_string(links_.size()));
    std::error_code ec;
    std::filesystem::create_directory_symlink(parent, link, ec);
    if (ec)
      throw std::runtime_error("cannot link " + link.string() + " to " + parent.string() + ": " +
                               ec.message());
    it = links_.emplace(parent.string(), link).first;
  }
  return (it->second / abs.filename()).string();
}

void LammpsSession::Deleter::operator()(LAMMPS_NS::LAMMPS* lmp) const { delete lmp; }

LammpsSession::LammpsSession(MPI_Comm comm, const std::string& log_path) : comm_(comm) {
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &ranks_);
  std::vector<std::string> args = {
      "runout",  "-screen", "none",
      "-nocite", "-log",    log_path.empty() ? std::string("none") : aliases_.ascii(log_path)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  lmp_.reset(new LAMMPS_NS::LAMMPS(static_cast<int>(argv.size()), argv.data(), comm));
  register_styles(lmp_.get());
}

LammpsSession::~LammpsSession() = default;

void LammpsSession::command(const std::string& line) { lmp_->input->one(line); }

std::string LammpsSession::quoted_path(const std::filesystem::path& path) {
  return "\"" + aliases_.ascii(path) + "\"";
}

void LammpsSession::commands(const std::vector<std::string>& lines) {
  for (const auto& l : lines) command(l);
}

void LammpsSession::create_discs(const std::vector<measure::Disc>& discs, double density) {
  const int n = static_cast<int>(discs.size());
  std::vector<int> id(n), type(n, 1);
  std::vector<double> x(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    id[i] = i + 1;
    x[3 * i] = discs[i].x;
    x[3 * i + 1] = discs[i].y;
    x[3 * i + 2] = 0.0;
  }
  lammps_create_atoms(lmp_.get(), n, id.data(), type.data(), x.data(), nullptr, nullptr, 0);
  // Radii and per-metre masses set directly, by tag (create_atoms leaves the default diameter).
  auto* atom = lmp_->atom;
  for (int i = 0; i < atom->nlocal; ++i) {
    const auto& d = discs[atom->tag[i] - 1];
    atom->radius[i] = d.r;
    atom->rmass[i] = density * kPi * d.r * d.r;
  }
}

GrainState LammpsSession::gather() const {
  constexpr int kFields = 9;  // tag x y vx vy omega_z r m type
  auto* atom = lmp_->atom;
  const int nlocal = atom->nlocal;
  std::vector<double> local(static_cast<std::size_t>(nlocal) * kFields);
  for (int i = 0; i < nlocal; ++i) {
    double* row = &local[static_cast<std::size_t>(i) * kFields];
    row[0] = static_cast<double>(atom->tag[i]);
    row[1] = atom->x[i][0];
    row[2] = atom->x[i][1];
    row[3] = atom->v[i][0];
    row[4] = atom->v[i][1];
    row[5] = atom->omega[i][2];
    row[6] = atom->radius[i];
    row[7] = atom->rmass[i];
    row[8] = static_cast<double>(atom->type[i]);
  }
  const int count = nlocal * kFields;
  std::vector<int> counts(ranks_), displs(ranks_);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  std::vector<double> all;
  if (rank_ == 0) {
    std::partial_sum(counts.begin(), counts.end() - 1, displs.begin() + 1);
    all.resize(static_cast<std::size_t>(displs.back() + counts.back()));
  }
  MPI_Gatherv(local.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0,
              comm_);
  GrainState s;
  if (rank_ != 0) return s;
  const std::size_t n = all.size() / kFields;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return all[a * kFields] < all[b * kFields]; });
  for (auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.omega, &s.r, &s.m}) v->resize(n);
  s.tag.resize(n);
  s.type.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double* row = &all[order[k] * kFields];
    s.tag[k] = static_cast<int>(row[0]);
    s.x[k] = row[1];
    s.y[k] = row[2];
    s.vx[k] = row[3];
    s.vy[k] = row[4];
    s.omega[k] = row[5];
    s.r[k] = row[6];
    s.m[k] = row[7];
    s.type[k] = static_cast<int>(row[8]);
  }
  return s;
}

long long LammpsSession::step() const { return static_cast<long long>(lmp_->update->ntimestep); }

std::string LammpsSession::dump_box_bounds() const {
  const auto* domain = lmp_->domain;
  static constexpr char kStyle[] = {'p', 'f', 's', 'm'};  // Domain::boundary codes 0..3
  std::string out = "ITEM: BOX BOUNDS";
  for (int d = 0; d < 3; ++d) {
    out += ' ';
    out += kStyle[domain->boundary[d][0]];
    out += kStyle[domain->boundary[d][1]];
  }
  out += '\n';
  char line[80];
  for (int d = 0; d < 3; ++d) {
    std::snprintf(line, sizeof line, "%.10g %.10g\n", domain->boxlo[d], domain->boxhi[d]);
    out += line;
  }
  return out;
}

std::string LammpsSession::version() const { return lmp_->version; }

}  // namespace runout
