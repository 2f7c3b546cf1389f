#include "app/cli_paths.hpp"

#include "common/errors.hpp"

#include <fstream>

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
  return fs::path(__FILE__).parent_path().parent_path() / relative;
}

}  // namespace granseg::app
