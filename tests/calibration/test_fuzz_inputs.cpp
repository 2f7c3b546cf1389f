// Deterministic mutation fuzzing of every parser of outside input (tests/fuzz/parser_targets.hpp):
// the JSON case reader, the closure file reader, the LAMMPS dump reader, the granseg HDF5 DEM
// reader (truncated and bit-flipped files) and `--set` sweep specifications. The corpus is real
// input: the case files of cases/ and bench/, and the closure, DEM file and a LAMMPS dump of the
// suite's tiny `granseg run`. A fixed seed and a bounded count per parser keep the inputs the same
// on every run (bench/fuzz/ runs the same targets for >= 1e5 inputs with libFuzzer). Every input
// must be accepted or rejected with one InputError carrying a message; anything else (another
// exception, a crash, a sanitizer report under scripts/sanitize.sh) fails the test, and the input
// is written to fuzz_findings/ beside the test program. Inputs that once failed are kept in
// tests/fuzz/regressions/<parser>/ and replayed first.
#include "tests/common/temp_folder_test.hpp"
#include "tests/fuzz/mutator.hpp"
#include "tests/fuzz/parser_targets.hpp"
#include "tiny_run_cache.hpp"

#include "dem/lammps_dump.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <iostream>
#include <sstream>

namespace granseg::fuzz {
namespace {

namespace fs = std::filesystem;
using calibration::testing::read_text;

const fs::path source_dir = GRANSEG_SOURCE_DIR;

// Inputs per parser in the suite: a few thousand, about a second each without sanitizers.
constexpr std::size_t text_inputs = 2000;
constexpr std::size_t dem_file_inputs = 1000;  // each one a whole HDF5 file written and opened

std::vector<std::string> regression_inputs(const std::string& parser) {
  std::vector<fs::path> files;
  const fs::path folder = source_dir / "tests" / "fuzz" / "regressions" / parser;
  if (fs::is_directory(folder))
    for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<std::string> inputs;
  for (const auto& f : files) inputs.push_back(read_text(f));
  return inputs;
}

class FuzzInputs : public granseg::testing::TempFolderTest {
 protected:
  // Feeds the kept regressions, the corpus itself and `count` mutants to `target`. Returns how many
  // inputs were rejected (with a message); a finding fails the test and stops it.
  std::size_t run(const std::string& parser, const std::vector<std::string>& corpus,
                  std::vector<std::string> dictionary, std::size_t count,
                  const std::function<std::string(const std::string&)>& target) {
    EXPECT_FALSE(corpus.empty()) << parser << ": no corpus";
    if (corpus.empty()) return 0;
    std::vector<std::string> inputs = regression_inputs(parser);
    inputs.insert(inputs.end(), corpus.begin(), corpus.end());
    Mutator mutator(corpus, std::move(dictionary), 20261218);
    std::size_t rejected = 0;
    for (std::size_t i = 0; i < inputs.size() + count; ++i) {
      const std::string input = i < inputs.size() ? inputs[i] : mutator.next();
      try {
        if (!target(input).empty()) ++rejected;
      } catch (const std::exception& e) {
        const fs::path findings = fs::path(GRANSEG_BINARY).parent_path() / "fuzz_findings";
        fs::create_directories(findings);
        const fs::path kept = findings / (parser + "_" + std::to_string(i));
        write_bytes(kept, input);
        ADD_FAILURE() << parser << " input " << i << " (kept as " << kept << ") escaped as a "
                      << "non-InputError exception: " << e.what();
        return rejected;
      }
    }
    std::cout << "[ fuzz     ] " << parser << ": " << inputs.size() + count << " inputs (" << inputs.size()
              << " kept and corpus), " << rejected << " rejected with an InputError\n";
    return rejected;
  }
};

std::vector<std::string> case_corpus() {
  std::vector<std::string> corpus;
  for (const auto& entry : fs::recursive_directory_iterator(source_dir / "cases"))
    if (entry.path().extension() == ".json") corpus.push_back(read_text(entry.path()));
  corpus.push_back(read_text(source_dir / "bench" / "dem" / "paper_cell_k1e4.json"));
  corpus.push_back(calibration::testing::tiny_case().dump(2));
  return corpus;
}

TEST_F(FuzzInputs, CaseReaderRejectsEveryBadCaseWithOneInputError) {
  const fs::path scratch = dir / "case.json";
  const std::vector<std::string> corpus = case_corpus();
  ASSERT_GE(corpus.size(), 12u);
  // The accepted corpus must be accepted: a reader that rejects everything would pass the rest.
  for (const auto& c : corpus) EXPECT_EQ(case_file(c, scratch), "") << c.substr(0, 200);
  const std::size_t rejected =
      run("case", corpus,
          {"\"schema\"", "\"dem\"", "\"continuum\"", "\"report\"", "{}", "[]", "null", "true", "\"x\"",
           "\"mode\": \"steady\"", "\"cells\": 1e9", ",", ":", "{", "}", "[", "]", "\"\\u0000\""},
          text_inputs, [&](const std::string& in) { return case_file(in, scratch); });
  EXPECT_GT(rejected, text_inputs / 4) << "the mutants are barely ever invalid: the mutator is not mutating";
}

TEST_F(FuzzInputs, ClosureReaderRejectsEveryBadClosureWithOneInputError) {
  const auto tiny = calibration::testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  const fs::path scratch = dir / "closure.json";
  const std::vector<std::string> corpus = {read_text(tiny.report / "closure.json")};
  ASSERT_EQ(closure_file(corpus.front(), scratch), "");
  const std::size_t rejected = run("closure", corpus,
                                   {"\"value\"", "\"standard_error\"", "\"law\"", "\"z\"", "[]", "{}", "null",
                                    "\"identifiable\"", "false", "[0]", "[1, 0]", "\"shear_rate\"", "\"temperature\""},
                                   text_inputs, [&](const std::string& in) { return closure_file(in, scratch); });
  EXPECT_GT(rejected, text_inputs / 4);
}

// A real dump: the tiny run's particle snapshots (walls included) as granseg's LAMMPS export
// writes them, one file of two timesteps.
std::string tiny_run_dump(const fs::path& dem_h5) {
  const std::vector<dem::Frame> frames = dem::read_snapshots(dem_h5.string(), true);
  std::ostringstream out;
  for (std::size_t k = 0; k < std::min<std::size_t>(frames.size(), 2); ++k)
    dem::write_lammps_dump_step(out, frames[k], dem::LammpsDumpOptions{});
  return out.str();
}

TEST_F(FuzzInputs, LammpsDumpReaderRejectsEveryBadDumpWithOneInputError) {
  const auto tiny = calibration::testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  const fs::path scratch = dir / "dump.txt";
  const std::vector<std::string> corpus = {tiny_run_dump(tiny.report / "dem.h5")};
  ASSERT_EQ(lammps_dump(corpus.front(), scratch), "");
  const std::size_t rejected =
      run("dump", corpus,
          {"ITEM: TIMESTEP\n", "ITEM: NUMBER OF ATOMS\n", "ITEM: BOX BOUNDS xy xz yz pp ff ff\n",
           "ITEM: ATOMS id type x y z\n", "ITEM: TIME\n", "ITEM: ATOMS ", " xs", " xu", " diameter", " mass", " omegax",
           "pp", "ff", "\t", "\r\n", "1 2 3", "-2147483649", "1e5000"},
          text_inputs, [&](const std::string& in) { return lammps_dump(in, scratch); });
  EXPECT_GT(rejected, text_inputs / 4);
}

TEST_F(FuzzInputs, DemFileReaderRejectsEveryTruncatedOrBitFlippedFileWithOneInputError) {
  const auto tiny = calibration::testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  const fs::path scratch = dir / "dem.h5";
  const std::vector<std::string> corpus = {read_text(tiny.report / "dem.h5")};
  ASSERT_EQ(dem_file(corpus.front(), scratch), "");
  const std::size_t rejected =
      run("dem_h5", corpus, {"\x89HDF\r\n\x1a\n", std::string(8, '\xff'), std::string(8, '\0')}, dem_file_inputs,
          [&](const std::string& in) { return dem_file(in, scratch); });
  // Most flips land in raw data, which is read as other numbers (or caught as non-finite): the
  // truncations (1 in 16) and the metadata hits are the rejections.
  EXPECT_GT(rejected, dem_file_inputs / 20);
}

TEST_F(FuzzInputs, SweepSetRejectsEveryBadSpecificationWithOneInputError) {
  CaseDocument doc = CaseDocument::load((source_dir / "cases" / "continuum" / "quick.json").string());
  continuum::parse_continuum_case(doc.block("continuum"));
  const Json source = doc.source();
  const Json resolved = doc.resolved();
  const std::vector<std::string> corpus = {"/continuum/segregation/0/S=0.05:0.2:16",
                                           "/continuum/diffusion/A=log:1e-3:1e-1:9",
                                           "/continuum/R=1.5,2",
                                           "/continuum/R=2",
                                           "/continuum/grid/cells=20:80:4",
                                           "/continuum/segregation/0/S=-0.1,0,0.1"};
  for (const auto& c : corpus) EXPECT_EQ(sweep_set(c, source, resolved), "") << c;
  const std::size_t rejected = run("sweep_set", corpus,
                                   {"/", "~0", "~1", "~", "log:", ":", ",", "=", "-", "/continuum/", "/segregation/",
                                    "/0", "/-", "/00", "/99999999999999999999", "1e6", "1000001", "0:0:1"},
                                   text_inputs, [&](const std::string& in) { return sweep_set(in, source, resolved); });
  EXPECT_GT(rejected, text_inputs / 4);
}

}  // namespace
}  // namespace granseg::fuzz
