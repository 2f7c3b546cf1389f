// libFuzzer driver of one parser of outside input (tests/fuzz/parser_targets.hpp); CMake builds it
// once per parser with GRANSEG_FUZZ_<parser> defined (bench/fuzz/CMakeLists.txt). An input the
// parser rejects with an InputError is fine; any other exception escapes LLVMFuzzerTestOneInput,
// ends in std::terminate, and libFuzzer keeps the input as a crash, as it does a sanitizer report.
#include "tests/fuzz/parser_targets.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

namespace fs = std::filesystem;

// One scratch file per process: parsers of files read the input from disk, as the commands do.
[[maybe_unused]] fs::path scratch(const char* name) {
  const fs::path folder = fs::temp_directory_path() / ("granseg_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(folder);
  return folder / name;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
#if defined(GRANSEG_FUZZ_case)
  static const fs::path file = scratch("case.json");
  granseg::fuzz::case_file(input, file);
#elif defined(GRANSEG_FUZZ_closure)
  static const fs::path file = scratch("closure.json");
  granseg::fuzz::closure_file(input, file);
#elif defined(GRANSEG_FUZZ_dump)
  static const fs::path file = scratch("dump.txt");
  granseg::fuzz::lammps_dump(input, file);
#elif defined(GRANSEG_FUZZ_dem_h5)
  static const fs::path file = scratch("dem.h5");
  granseg::fuzz::dem_file(input, file);
#elif defined(GRANSEG_FUZZ_sweep_set)
  // The base case of the suite's sweep fuzz test.
  static const auto base = [] {
    granseg::CaseDocument doc =
        granseg::CaseDocument::load(std::string(GRANSEG_SOURCE_DIR) + "/cases/continuum/quick.json");
    granseg::continuum::parse_continuum_case(doc.block("continuum"));
    return std::make_pair(doc.source(), doc.resolved());
  }();
  granseg::fuzz::sweep_set(input, base.first, base.second);
#else
#error "define GRANSEG_FUZZ_<parser>"
#endif
  return 0;
}
