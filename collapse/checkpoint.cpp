#include "collapse/checkpoint.hpp"

#include <mpi.h>

#include <chrono>
#include <fstream>

#include "collapse/column.hpp"
#include "collapse/lammps_session.hpp"
#include "collapse/submerged.hpp"
#include "comm.h"
#include "common/errors.hpp"
#include "fix.h"
#include "lammps-fix/fix_lbm_psm.h"
#include "lammps-fix/fix_psm_cuts.h"
#include "lammps.h"
#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"
#include "modify.h"

namespace runout {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Writes `text` and checks that it all arrived (a full disk must not leave a short file that looks whole).
void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.flush();
  if (!out) throw SimulationError("cannot write " + path.string() + " (disk full?)");
}

json coupling_json(const FixLbmPsm::State& s) {
  json loads = json::array(), mapped = json::array();
  for (const auto& l : s.by_tag) loads.push_back({exact(l.fx), exact(l.fy), exact(l.torque)});
  for (const auto& d : s.mapped)
    mapped.push_back({d.tag, exact(d.cx), exact(d.cy), exact(d.r), exact(d.vx), exact(d.vy), exact(d.omega)});
  return {{"format", 1},
          {"by_tag", loads},
          {"remaining_substeps", s.remaining_substeps},
          {"stored_sum", {exact(s.stored_sum[0]), exact(s.stored_sum[1])}},
          {"applied_sum", {exact(s.applied_sum[0]), exact(s.applied_sum[1])}},
          {"timers",
           {{"mapping_s", exact(s.timers.mapping_s)},
            {"fluid_s", exact(s.timers.fluid_s)},
            {"exchange_s", exact(s.timers.exchange_s)},
            {"fluid_steps", s.timers.fluid_steps}}},
          {"max_lattice_velocity", exact(s.max_lattice_velocity)},
          {"mapped", mapped}};
}

FixLbmPsm::State coupling_from(const json& j) {
  try {
    if (j.at("format").get<int>() != 1)
      throw std::runtime_error("coupling state format " + j.at("format").dump());
    FixLbmPsm::State s;
    for (const auto& l : j.at("by_tag"))
      s.by_tag.push_back({from_exact(l.at(0)), from_exact(l.at(1)), from_exact(l.at(2))});
    s.remaining_substeps = j.at("remaining_substeps").get<long>();
    for (int d = 0; d < 2; ++d) {
      s.stored_sum[d] = from_exact(j.at("stored_sum").at(d));
      s.applied_sum[d] = from_exact(j.at("applied_sum").at(d));
    }
    const json& t = j.at("timers");
    s.timers.mapping_s = from_exact(t.at("mapping_s"));
    s.timers.fluid_s = from_exact(t.at("fluid_s"));
    s.timers.exchange_s = from_exact(t.at("exchange_s"));
    s.timers.fluid_steps = t.at("fluid_steps").get<long>();
    s.max_lattice_velocity = from_exact(j.at("max_lattice_velocity"));
    for (const auto& d : j.at("mapped"))
      s.mapped.push_back({d.at(0).get<long>(), from_exact(d.at(1)), from_exact(d.at(2)), from_exact(d.at(3)),
                          from_exact(d.at(4)), from_exact(d.at(5)), from_exact(d.at(6))});
    return s;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("malformed coupling state: ") + e.what());
  }
}

const FixPsmCuts* find_psm_cuts(LammpsSession& lmp) {
  auto* modify = lmp.lammps()->modify;
  const int i = modify->find_fix(kPsmCutsFix);
  return i >= 0 ? dynamic_cast<const FixPsmCuts*>(modify->fix[i]) : nullptr;
}
}  // namespace

std::vector<std::string> fix_list(LammpsSession& lmp) {
  std::vector<std::string> out;
  const auto* modify = lmp.lammps()->modify;
  for (int i = 0; i < modify->nfix; ++i) {
    std::string id = modify->fix[i]->id, style = modify->fix[i]->style;
    // The granular pair's placeholder (made with the pair style) becomes its history fix, in its place, at
    // the first init: the same entry, whether the instance has run yet or not.
    const std::string dummy = "_DUMMY";
    if (style == "DUMMY" && id.size() > dummy.size() &&
        id.compare(id.size() - dummy.size(), dummy.size(), dummy) == 0) {
      id.resize(id.size() - dummy.size());
      style = "NEIGH_HISTORY";
    }
    out.push_back(id + " " + style);
  }
  return out;
}

double write_checkpoint(LammpsSession& lmp, bool wet, const CollapseState& st, double t_tau_c,
                        const CheckpointIdentity& id, const fs::path& out_dir, int number) {
  const auto t0 = std::chrono::steady_clock::now();
  // Several ranks: rank 0 writes every file (LAMMPS's write_restart too, collectively) and the others learn
  // the directory's name; the lattice and the coupling state are gathered whole (FixLbmPsm::gather_lattice,
  // global_state), so that the checkpoint is the one a single rank writes and resumes on any rank count.
  MPI_Comm comm = lmp.lammps()->world;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  fs::path dir;
  if (rank == 0) dir = new_checkpoint_dir(out_dir);
  if (lmp.ranks() > 1) {
    std::string name = dir.string();
    int length = static_cast<int>(name.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, comm);
    name.resize(static_cast<std::size_t>(length));
    MPI_Bcast(name.data(), length, MPI_CHAR, 0, comm);
    dir = name;
  }
  try {
    const std::vector<std::string> fixes = fix_list(lmp);  // what the resumed instance must rebuild
    // Several ranks, submerged: the x cuts now (fix runout/psm_cuts moves them during the run) and its cost
    // ratio, for a resume on the same rank count (resume_instance).
    const auto* cuts = find_psm_cuts(lmp);
    std::vector<double> x_cuts;
    if (cuts)
      for (int k = 1; k < lmp.lammps()->comm->procgrid[0]; ++k)
        x_cuts.push_back(lmp.lammps()->comm->xsplit[k]);
    lmp.command("write_restart " + lmp.quoted_path(dir / kCheckpointRestart));
    std::vector<std::string> files = {kCheckpointRestart, kCheckpointState};
    if (wet) {
      FixLbmPsm& fix = fluid_fix(lmp);
      const FixLbmPsm::State state = fix.global_state();
      fix.gather_lattice();
      if (rank == 0) {
        try {
          fix.lattice().save_checkpoint((dir / kCheckpointLattice).string());
        } catch (const lbm::IoError& e) {
          throw SimulationError(e.what());
        }
        write_text(dir / kCheckpointCoupling, coupling_json(state).dump() + "\n");
      }
      files.push_back(kCheckpointLattice);
      files.push_back(kCheckpointCoupling);
    }
    if (rank != 0) {
      MPI_Barrier(comm);  // rank 0 publishes the checkpoint
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    write_text(dir / kCheckpointState, collapse_state_to_json(st).dump() + "\n");
    json sizes = json::object();
    for (const auto& f : files) sizes[f] = fs::file_size(dir / f);
    const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json manifest = {{"format", kCheckpointFormat},
                     {"case_id", id.case_id},
                     {"code_version", id.code_version},
                     {"mpi_ranks", id.mpi_ranks},
                     {"omp_threads", id.omp_threads},
                     {"fluid", wet ? "water" : "none"},
                     {"lammps_version", lmp.version()},
                     {"t_tau_c", t_tau_c},
                     {"sample", st.k},
                     {"step", st.step},
                     {"checkpoints_written", number},
                     {"fixes", fixes},
                     {"files", sizes},
                     {"write_wall_s", write_s}};
    if (cuts) {
      manifest["x_cuts"] = x_cuts;
      manifest["cuts_ratio"] = cuts->stats().ratio_in_use;
    }
    write_text(dir / kCheckpointManifest, manifest.dump(2) + "\n");
    publish_checkpoint(dir, out_dir);
    if (lmp.ranks() > 1) MPI_Barrier(comm);
  } catch (...) {
    std::error_code ec;
    if (rank == 0) fs::remove_all(dir, ec);
    throw;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

CollapseState read_checkpoint_state(const CheckpointInfo& ckpt) {
  try {
    return collapse_state_from_json(read_checkpoint_json(ckpt.dir / kCheckpointState));
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " (" + (ckpt.dir / kCheckpointState).string() + ")");
  }
}

void restore_coupling(LammpsSession& lmp, const CheckpointInfo& ckpt) {
  FixLbmPsm::State state;
  try {
    state = coupling_from(read_checkpoint_json(ckpt.dir / kCheckpointCoupling));
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " (" + (ckpt.dir / kCheckpointCoupling).string() + ")");
  }
  try {
    fluid_fix(lmp).restore(lbm::Solver::load_checkpoint((ckpt.dir / kCheckpointLattice).string()),
                           std::move(state));
  } catch (const lbm::IoError& e) {
    throw SimulationError(e.what());
  }
}

}  // namespace runout
