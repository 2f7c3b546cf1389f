#include "common/atomic_output.hpp"

#include "common/errors.hpp"

#include <unistd.h>

#include <atomic>
#include <system_error>

namespace granseg {

namespace fs = std::filesystem;

AtomicOutput::AtomicOutput(fs::path target, bool is_directory)
    : target_(std::move(target)), is_directory_(is_directory) {
  static std::atomic<int> counter{0};
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) {
    throw InputError(target_.string() + ": output folder '" + parent.string() + "' does not exist");
  }
  temporary_ = parent / ("." + target_.filename().string() + ".partial-" + std::to_string(::getpid()) + "-" +
                         std::to_string(counter++));
  if (is_directory_) {
    std::error_code ec;
    fs::remove_all(temporary_, ec);
    if (!fs::create_directory(temporary_, ec) || ec) {
      throw RunError(temporary_.string() + ": cannot create folder (" + ec.message() + ")");
    }
  }
}

AtomicOutput::~AtomicOutput() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);  // best effort: never throw from a destructor
}

void AtomicOutput::commit() {
  std::error_code ec;
  if (is_directory_ && fs::exists(target_)) fs::remove_all(target_, ec);
  fs::rename(temporary_, target_, ec);
  if (ec) throw RunError(target_.string() + ": cannot move output into place (" + ec.message() + ")");
  committed_ = true;
}

}  // namespace granseg
