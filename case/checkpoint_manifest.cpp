#include "case/checkpoint_manifest.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "common/errors.hpp"

namespace runout {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kOldDir =
    run_layout::kCheckpointOldDir;  // the previous checkpoint during a replacement
constexpr const char* kNewPrefix = run_layout::kCheckpointNewPrefix;  // a checkpoint being written

/// Why `dir` is not a complete checkpoint (empty when it is).
std::string incomplete(const fs::path& dir, json* manifest) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / kCheckpointManifest, ec)) return "no " + std::string(kCheckpointManifest);
  json m;
  try {
    m = read_checkpoint_json(dir / kCheckpointManifest);
    if (m.at("format").get<std::string>() != kCheckpointFormat)
      return "format " + m.at("format").dump() + ", this build reads \"" + kCheckpointFormat + "\"";
    for (const auto& [name, size] : m.at("files").items()) {
      const auto have = fs::file_size(dir / name, ec);
      if (ec) return name + " is missing";
      if (have != size.get<std::uintmax_t>())
        return name + " has " + std::to_string(have) + " bytes, the manifest says " + size.dump();
    }
    (void)m.at("t_tau_c").get<double>();
  } catch (const std::exception& e) {
    return e.what();
  }
  if (manifest) *manifest = std::move(m);
  return "";
}

/// Checkpoints being written when a process was killed.
void remove_partial(const fs::path& out_dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out_dir, ec))
    if (e.path().filename().string().rfind(kNewPrefix, 0) == 0) fs::remove_all(e.path(), ec);
}

}  // namespace

json read_checkpoint_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error("malformed " + path.string() + ": " + e.what());
  }
}

int omp_threads_here() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

std::optional<CheckpointInfo> find_checkpoint(const fs::path& out_dir, std::string* why) {
  const fs::path ckpt = out_dir / kCheckpointDir, old = out_dir / kOldDir;
  std::error_code ec;
  if (!fs::exists(ckpt, ec) && fs::exists(old, ec) && incomplete(old, nullptr).empty())
    fs::rename(old, ckpt, ec);
  if (!fs::exists(ckpt, ec)) {
    if (why) *why = "no " + ckpt.string();
    return std::nullopt;
  }
  CheckpointInfo info;
  info.dir = ckpt;
  const std::string wrong = incomplete(ckpt, &info.manifest);
  if (!wrong.empty()) {
    if (why) *why = ckpt.string() + " is incomplete: " + wrong;
    return std::nullopt;
  }
  info.t_tau_c = info.manifest.at("t_tau_c").get<double>();
  return info;
}

std::string checkpoint_mismatch(const CheckpointInfo& ckpt, const CheckpointIdentity& id,
                                bool other_decomposition) {
  const json& m = ckpt.manifest;
  const std::string where = " (" + (ckpt.dir / kCheckpointManifest).string() + ")";
  try {
    if (m.at("case_id") != id.case_id)
      return "the checkpoint is of another case: case id " + m.at("case_id").get<std::string>() +
             ", this case's is " + id.case_id + where;
    if (m.at("code_version") != id.code_version)
      return "the checkpoint was written by code " + m.at("code_version").get<std::string>() + ", this is " +
             id.code_version + where;
    if (other_decomposition) return "";
    if (m.at("mpi_ranks") != id.mpi_ranks)
      return "the checkpoint was written on " + m.at("mpi_ranks").dump() + " MPI rank(s), this run has " +
             std::to_string(id.mpi_ranks) + " (--other-ranks continues it, not bit for bit)" + where;
    if (m.at("fluid") == "water" && m.at("omp_threads") != id.omp_threads)
      return "the checkpoint was written with " + m.at("omp_threads").dump() +
             " OpenMP thread(s), this run has " + std::to_string(id.omp_threads) +
             " (the fluid's force sums depend on it: set OMP_NUM_THREADS=" + m.at("omp_threads").dump() +
             ")" + where;
  } catch (const json::exception& e) {
    return std::string("malformed manifest: ") + e.what() + where;
  }
  return "";
}

void remove_checkpoint(const fs::path& out_dir) {
  std::error_code ec;
  fs::remove_all(out_dir / kCheckpointDir, ec);
  fs::remove_all(out_dir / kOldDir, ec);
  remove_partial(out_dir);
}

fs::path new_checkpoint_dir(const fs::path& out_dir) {
  remove_partial(out_dir);
  std::string tmpl = (out_dir / (std::string(kNewPrefix) + "XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr)
    throw SimulationError("cannot create a checkpoint directory " + tmpl + ": " + std::strerror(errno));
  return fs::path(tmpl);
}

/// rename(2) is atomic but does not replace a non-empty directory, so the old one is first moved aside to
/// OUT/.checkpoint-old: at every instant either OUT/checkpoint is complete, or it is absent and
/// OUT/.checkpoint-old is complete (find_checkpoint moves that back).
void publish_checkpoint(const fs::path& fresh, const fs::path& out_dir) {
  const fs::path ckpt = out_dir / kCheckpointDir, old = out_dir / kOldDir;
  std::error_code ec;
  if (fs::exists(ckpt, ec)) {
    fs::remove_all(old, ec);  // stale: OUT/checkpoint is complete
    fs::rename(ckpt, old, ec);
    if (ec) throw SimulationError("cannot move " + ckpt.string() + " aside: " + ec.message());
  }
  fs::rename(fresh, ckpt, ec);
  if (ec)
    throw SimulationError("cannot rename " + fresh.string() + " to " + ckpt.string() + ": " + ec.message());
  fs::remove_all(old, ec);
}

}  // namespace runout
