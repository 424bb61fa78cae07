// Writing the report: files appear whole or not at all, and the figures come from report/figures.py run as a
// child process (Python's matplotlib reads the database itself).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace runout::report {

/// Writes `text` to `path` through a temporary file in the same directory and a rename: a reader never sees
/// half a file. Throws std::runtime_error naming the path.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

struct FigureOutcome {
  enum class State { written, unavailable, failed } state = State::failed;
  std::string message;  // why no figures (unavailable, failed) or which interpreter wrote them
};

/// The first of $RUNOUT_PYTHON, python3 on PATH and /usr/bin/python3 (Debian's, where python3-matplotlib
/// installs) that imports matplotlib and sqlite3; "" when none does. `why` lists what was tried.
std::string find_python_with_matplotlib(std::string& why);

/// Runs `python script --db DB --study NAME --out DIR [--model MODEL]` (no shell) and waits for it; a
/// non-empty `model` draws only that model's runs.
FigureOutcome make_figures(const std::filesystem::path& script, const std::filesystem::path& database,
                           const std::string& study, const std::filesystem::path& out_dir,
                           const std::string& model = "");

}  // namespace runout::report
