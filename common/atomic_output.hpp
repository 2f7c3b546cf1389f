#pragma once
// Crash-safe output: everything is written under a temporary name next to the target and renamed
// into place only by commit(). If a run fails (exception, bad input found late), the destructor
// removes the temporary, so no half-written file or folder is ever left under the target name.
#include <filesystem>
#include <string>

namespace granseg {

class AtomicOutput {
 public:
  // `is_directory`: the temporary is a folder (for report folders) instead of a file.
  explicit AtomicOutput(std::filesystem::path target, bool is_directory = false);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Where to write now.
  const std::filesystem::path& temporary() const { return temporary_; }
  const std::filesystem::path& target() const { return target_; }
  // Renames the temporary onto the target (replacing an older one).
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool is_directory_;
  bool committed_ = false;
};

}  // namespace granseg
