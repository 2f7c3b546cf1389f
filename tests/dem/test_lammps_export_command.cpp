// `granseg dem export-lammps` through the real executable: each option reaches the files, the
// exported scene is the case's own (the fill for --unsettled, the state granseg settles
// otherwise, bit for bit), the default folder is lammps_<name>, and bad input
// ends in one message, exit 2 and no folder.
#include "common/case_document.hpp"
#include "dem/lammps_export.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace granseg::dem {
namespace {

namespace fs = std::filesystem;

// A small soft cell, settled for half a time unit (not to rest: the export takes whatever state
// settling ends in); the run is 3 time units of shear.
Json small_case() {
  return Json::parse(R"({"schema": 1, "name": "exp", "seed": 5,
    "dem": {"box": {"length_x": 8, "width": 6},
            "mixture": {"size_ratio": 1.5, "total_mass": 200, "start": "mixed"},
            "contact": {"stiffness": 1000, "dt_fraction": 0.02},
            "settle": {"min_time": 0.25, "max_time": 0.5},
            "run": {"time": 3}}})");
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct CliRun {
  int status = -1;
  std::string out, err;
};

class ExportCommand : public granseg::testing::TempFolderTest {
 protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    std::ofstream(dir / "case.json") << small_case().dump(2);
  }

  CliRun granseg(const std::string& arguments) const {
    const std::string command =
        "cd '" + dir.string() + "' && '" + GRANSEG_BINARY + "' " + arguments + " > stdout.txt 2> stderr.txt";
    const int raw = std::system(command.c_str());
    CliRun run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    run.out = read_text(dir / "stdout.txt");
    run.err = read_text(dir / "stderr.txt");
    fs::remove(dir / "stdout.txt");
    fs::remove(dir / "stderr.txt");
    return run;
  }

  // The case's scene as the library builds it: the fill, or settled at `threads` threads.
  static LammpsScene library_scene(bool settle, int threads) {
    CaseDocument doc = CaseDocument::from_json(small_case(), "case.json");
    SceneConfig config = parse_scene_config(doc.block("dem"));
    if (threads > 0) config.threads = threads;
    Simulation sim(config, doc.seed());
    if (settle) sim.settle();
    LammpsScene scene = lammps_scene_of(sim);
    scene.case_name = doc.name();
    return scene;
  }

  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

bool has_line(const std::string& text, const std::string& line) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l == line) return true;
  return false;
}

TEST_F(ExportCommand, UnsettledExportIsTheFillWithTheGivenRunThermoAndDump) {
  const CliRun run =
      granseg("dem export-lammps case.json -o deck --unsettled --steps 123 --thermo-every 7 --dump-every 11");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("unsettled fill"), std::string::npos) << run.out;
  EXPECT_EQ(run.err.find("settled in"), std::string::npos) << "no settling run with --unsettled:\n" << run.err;
  const LammpsScene fill = library_scene(false, 0);
  EXPECT_EQ(read_text(dir / "deck" / "data.granseg"), lammps_data_file(fill, {}));
  const std::string deck = read_text(dir / "deck" / "in.granseg");
  EXPECT_TRUE(has_line(deck, "variable steps index 123")) << deck;
  EXPECT_TRUE(has_line(deck, "variable thermo_every index 7")) << deck;
  EXPECT_TRUE(
      has_line(deck, "dump grains all custom 11 dump.granseg id type radius x y z vx vy vz omegax omegay omegaz"))
      << deck;
  // Everything after the header (which names the commit and the case hash) is the library's deck.
  LammpsExportOptions options;
  options.run_steps = 123;
  options.thermo_every = 7;
  options.dump_every = 11;
  const std::string expected = lammps_input_deck(fill, options);
  const auto body = [](const std::string& text) { return text.substr(text.find("\nvariable steps")); };
  EXPECT_EQ(body(deck), body(expected));
}

TEST_F(ExportCommand, DefaultsAreTheCasesRunLengthNoDumpAndFolderLammpsName) {
  const CliRun run = granseg("dem export-lammps case.json --unsettled");
  ASSERT_EQ(run.status, 0) << run.err;
  const fs::path folder = dir / "lammps_exp";
  ASSERT_TRUE(fs::is_regular_file(folder / "in.granseg")) << run.out;
  ASSERT_TRUE(fs::is_regular_file(folder / "data.granseg"));
  const std::string deck = read_text(folder / "in.granseg");
  const LammpsScene fill = library_scene(false, 0);
  const auto steps = static_cast<long>(std::ceil(3.0 / fill.constants.dt - 1e-9));  // run/time = 3
  EXPECT_TRUE(has_line(deck, "variable steps index " + std::to_string(steps))) << deck;
  EXPECT_TRUE(has_line(deck, "variable thermo_every index 1000")) << deck;
  EXPECT_EQ(deck.find("dump "), std::string::npos) << deck;
  EXPECT_NE(deck.find("for case 'exp'"), std::string::npos);
}

// Settled by granseg first: the exported state is the one Simulation::settle() gives at the same
// seed and thread count, to the last bit (the data file writes round-trip numbers). One thread
// only: on this small scene 2 threads give the same bits, and their spinning barriers take
// seconds on a loaded machine.
TEST_F(ExportCommand, SettledExportIsTheStateGransegSettles) {
  const CliRun run = granseg("dem export-lammps case.json -o settled --threads 1");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("granseg: settled in t = "), std::string::npos) << run.err;
  EXPECT_NE(run.out.find(", settled)"), std::string::npos) << run.out;
  const std::string data = read_text(dir / "settled" / "data.granseg");
  EXPECT_EQ(data, lammps_data_file(library_scene(true, 1), {}));
  EXPECT_NE(data, lammps_data_file(library_scene(false, 1), {})) << "the settled export is the fill";
}

TEST_F(ExportCommand, BadInputEndsInOneMessageExitTwoAndNoFolder) {
  std::ofstream(dir / "taken") << "a file, not a folder\n";
  Json typo = small_case();
  typo["dem"]["contact"]["stifness"] = 1000;
  std::ofstream(dir / "typo.json") << typo.dump(2);
  const struct {
    std::string arguments;
    std::vector<std::string> needles;
  } cases[] = {
      {"dem export-lammps case.json -o taken --unsettled", {"-o taken", "not a folder"}},
      {"dem export-lammps typo.json -o out --unsettled", {"/dem/contact/stifness", "did you mean 'stiffness'"}},
      {"dem export-lammps case.json -o out --unsettled --thermo-every 0", {"--thermo-every: Value 0 not in range"}},
      {"dem export-lammps case.json -o out --unsettled --steps -5", {"--steps: Value -5 not in range"}},
      {"dem export-lammps missing.json -o out --unsettled", {"missing.json: cannot open file"}},
  };
  for (const auto& c : cases) {
    const CliRun run = granseg(c.arguments);
    EXPECT_EQ(run.status, 2) << c.arguments << "\n" << run.err;
    for (const auto& needle : c.needles)
      EXPECT_NE(run.err.find(needle), std::string::npos) << needle << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << c.arguments << "\n" << run.err;
    EXPECT_EQ(entries(), (std::vector<std::string>{"case.json", "taken", "typo.json"})) << c.arguments;
  }
}

}  // namespace
}  // namespace granseg::dem
