#include "app/cli_paths.hpp"

#include "common/errors.hpp"
#include "common/interrupt.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>

namespace granseg::app {

namespace fs = std::filesystem;

fs::path checked_output_file(const std::string& requested, const std::string& default_name) {
  const fs::path target = requested.empty() ? fs::path(default_name) : fs::path(requested);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder))
    throw InputError("-o " + target.string() + ": output folder '" + folder.string() + "' does not exist");
  if (fs::is_directory(target))
    throw InputError("-o " + target.string() + ": is a folder; give a file name such as " +
                     (target / fs::path(default_name).filename()).string());
  return target;
}

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char ch : text) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return quoted + "'";
}

fs::path source_tree_of_build() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  std::ifstream cache(exe.parent_path() / "CMakeCache.txt");
  const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
  for (std::string line; std::getline(cache, line);)
    if (line.rfind(key, 0) == 0) return fs::path(line.substr(key.size()));
  return {};
}

fs::path source_tree_file(const fs::path& relative) {
  const fs::path root = source_tree_of_build();
  if (!root.empty()) return root / relative;
    // The tree the build was configured from, as an absolute path (__FILE__ can be relative to the
    // build folder, which is wrong for a copied binary run elsewhere).
#ifdef GRANSEG_SOURCE_DIR
  return fs::path(GRANSEG_SOURCE_DIR) / relative;
#else
  return fs::path(__FILE__).parent_path().parent_path() / relative;
#endif
}

}  // namespace granseg::app

namespace granseg::app {

void run_plot_script(const std::string& python, const std::filesystem::path& script,
                     const std::filesystem::path& folder) {
  const std::filesystem::path log = folder / "plots.log";
  const std::string command = shell_quote(python) + " " + shell_quote(script.string()) + " " +
                              shell_quote(folder.string()) + " > " + shell_quote(log.string()) + " 2>&1";
  if (std::system(command.c_str()) != 0) {
    throw_if_interrupted("while plotting; no report folder was written");  // Ctrl-C reaches the script too
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    throw RunError("plot script failed: " + script.string() + "\n" + text);
  }
  std::filesystem::remove(log);
}

}  // namespace granseg::app
