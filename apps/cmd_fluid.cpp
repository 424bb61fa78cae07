// `runout fluid SCENE.json --out DIR`: a fluid-only lattice Boltzmann scene (fluid/scene.hpp for the format,
// docs/FLUID_SCENE.md for the parameters). Bad input -> exit 2 with nothing written; instability -> exit 1
// with the diagnosis in DIR/summary.json.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "apps/cmd_permeability.hpp"
#include "apps/commands.hpp"
#include "common/errors.hpp"
#include "fluid/run_scene.hpp"
#include "fluid/scene.hpp"
#include "lbmcore/errors.hpp"

namespace runout::cli {
namespace {

struct FluidOptions {
  std::string scene_path;
  std::string out_dir;
  bool doc = false;
  bool resolve = false;
  bool quiet = false;
};

int run_fluid(const FluidOptions& o) {
  if (o.doc) {
    std::cout << fluid::scene_parameter_doc();
    return kExitOk;
  }
  if (o.scene_path.empty()) {
    std::cerr
        << "runout: error: fluid: SCENE = (missing): a scene file is required (see `runout fluid --doc`)\n";
    return kExitBadInput;
  }
  fluid::Scene scene;
  std::unique_ptr<lbm::Solver> probe;
  try {
    scene = fluid::load_scene(fluid::read_scene_file(o.scene_path));
    if (o.resolve) {
      std::cout << scene.resolved.dump(2) << "\n";
      return kExitOk;
    }
    if (o.out_dir.empty()) throw InputError("--out", "(missing)", "an output directory is required");
    std::error_code ec;
    const std::filesystem::path out(o.out_dir);
    if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec))
      throw InputError("--out", "\"" + o.out_dir + "\"", "exists and is not a directory");
    probe = fluid::build_solver(scene);  // lbmcore's own refusals, before anything is written
  } catch (const InputError& e) {
    std::cerr << "runout: error: " << o.scene_path << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  probe.reset();
  try {
    fluid::RunOptions options;
    options.out_dir = o.out_dir;
    options.progress = !o.quiet && isatty(STDERR_FILENO);
    const fluid::SceneRun run = fluid::run_scene(scene, options);
    const auto& sm = run.summary;
    if (run.exit_status != 0) {
      std::cerr << "runout: fluid: unstable: " << sm["instability"]["message"].get<std::string>()
                << " (diagnosis in " << (std::filesystem::path(o.out_dir) / "summary.json").string() << ")\n";
      return kExitFailed;
    }
    if (!o.quiet) {
      std::cout << "  steps = " << sm["steps"] << ", time = " << sm["time"]
                << ", steady = " << sm["steady"]["reached"] << "\n";
      for (const auto& ob : sm["obstacles"]) {
        std::cout << "  " << ob["name"].get<std::string>() << ": F = (" << ob["force_x"] << ", "
                  << ob["force_y"] << ")";
        if (ob.contains("drag_coefficient"))
          std::cout << ", C_D = " << ob["drag_coefficient"] << ", C_L = " << ob["lift_coefficient"];
        std::cout << "\n";
      }
      std::cout << "  mass drift = " << sm["mass"]["relative_drift"]
                << ", max lattice velocity = " << sm["max_lattice_velocity"]
                << ", MLUPS = " << sm["performance"]["mlups"] << "\n";
      std::cout << "runout: wrote " << (std::filesystem::path(o.out_dir) / "summary.json").string() << "\n";
    }
    return kExitOk;
  } catch (const InputError& e) {
    std::cerr << "runout: error: " << o.scene_path << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "runout: fluid failed: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace

Command add_fluid(CLI::App& app) {
  auto options = std::make_shared<FluidOptions>();
  Command c;
  c.app = app.add_subcommand(
      "fluid",
      "Run a fluid-only scene (docs/FLUID_SCENE.md); writes fields_<step>.vti, forces.csv, "
      "scene.json (resolved) and summary.json to --out");
  c.app->add_option("scene", options->scene_path, "scene JSON");
  c.app->add_option("--out", options->out_dir, "output directory (created if absent)");
  c.app->add_flag("--doc", options->doc,
                  "print every scene parameter (default, unit, limits, source) as Markdown");
  c.app->add_flag("--resolve", options->resolve,
                  "print the resolved scene (every default filled in) and exit");
  c.app->add_flag("--quiet", options->quiet, "print nothing on success");
  const Command permeability = add_fluid_permeability(*c.app);
  c.needs_mpi = false;
  c.run = [options, permeability] {
    if (*permeability.app) return permeability.run();
    return run_fluid(*options);
  };
  return c;
}

}  // namespace runout::cli
