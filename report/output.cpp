#include "report/output.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

extern char** environ;  // POSIX: the environment a child inherits

namespace runout::report {

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
}

namespace {

/// Runs argv[0] (searched on PATH) with `args`; returns the exit status (128 + signal), or -1 when it could
/// not be started. `quiet` sends the child's stdout and stderr to /dev/null.
int run_child(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

std::string find_python_with_matplotlib(std::string& why) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("RUNOUT_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  why.clear();
  for (const auto& python : candidates) {
    const int rc = run_child({python, "-c", "import matplotlib, sqlite3"}, true);
    if (rc == 0) return python;
    why += (why.empty() ? "" : "; ") + python + (rc < 0 ? ": not found" : ": cannot import matplotlib");
  }
  return "";
}

FigureOutcome make_figures(const std::filesystem::path& script, const std::filesystem::path& database,
                           const std::string& study, const std::filesystem::path& out_dir,
                           const std::string& model) {
  FigureOutcome outcome;
  if (!std::filesystem::is_regular_file(script)) {
    outcome.state = FigureOutcome::State::unavailable;
    outcome.message = "figures not written: the script " + script.string() + " is missing";
    return outcome;
  }
  std::string why;
  const std::string python = find_python_with_matplotlib(why);
  if (python.empty()) {
    outcome.state = FigureOutcome::State::unavailable;
    outcome.message = "figures not written: no Python with matplotlib (" + why +
                      "); install Debian's python3-matplotlib (scripts/install-deps.sh) or set RUNOUT_PYTHON";
    return outcome;
  }
  std::vector<std::string> args = {python,    script.string(), "--db",  database.string(),
                                   "--study", study,           "--out", out_dir.string()};
  if (!model.empty()) {
    args.emplace_back("--model");
    args.push_back(model);
  }
  const int rc = run_child(args, false);
  if (rc == 0) {
    outcome.state = FigureOutcome::State::written;
    outcome.message = "figures written by " + python + " " + script.string();
  } else {
    outcome.state = FigureOutcome::State::failed;
    outcome.message = "figures not written: " + python + " " + script.string() + " exited with status " +
                      std::to_string(rc);
  }
  return outcome;
}

}  // namespace runout::report
