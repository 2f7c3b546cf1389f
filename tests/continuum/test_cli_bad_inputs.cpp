// Bad input of every kind, through the real executable: each must end with a non-zero exit, one
// message that names the offending key (JSON pointer, file:line or option) and value, and no
// output file left behind, neither under the target name nor as a temporary.
#include "tests/continuum/case_helpers.hpp"
#include "tests/continuum/test_cli_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace granseg::test {
namespace {

using nlohmann::json;

constexpr int exit_input_error = 2;  // app/commands.hpp

struct BadInput {
  std::string name;
  // Text of case.json, made from the quick example case.
  std::function<std::string(json)> case_text;
  // Arguments after `granseg`; the case is always case.json in the scratch folder.
  std::vector<std::string> args;
  // Pieces the one error message must contain (pointer, value, hint), each specific enough that
  // the message's fixed wording ("expected a number > 0") cannot supply it.
  std::vector<std::string> needles;
};

std::string edited(json doc, const std::string& pointer, const json& value) {
  doc[json::json_pointer(pointer)] = value;
  return doc.dump(2);
}

std::string removed(json doc, const std::string& pointer) {
  const json::json_pointer where(pointer);
  doc[where.parent_pointer()].erase(where.back());
  return doc.dump(2);
}

// Replaces the first `from` in the dumped case: for texts that are not valid JSON at all.
std::string spelled(const json& doc, const std::string& from, const std::string& to) {
  std::string text = doc.dump(2);
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("test setup: '" + from + "' not in the case text");
  return text.replace(at, from.size(), to);
}

const std::vector<std::string> solve = {"solve", "case.json", "-o", "out.h5"};

std::vector<std::string> sweep(std::vector<std::string> sets) {
  std::vector<std::string> args = {"sweep", "case.json", "-o", "out.h5", "--threads", "1"};
  for (const auto& set : sets) {
    args.push_back("--set");
    args.push_back(set);
  }
  return args;
}

// Bad case files and bad solve arguments.
std::vector<BadInput> bad_case_inputs() {
  return {
      {"MalformedJson",
       [](json) { return std::string("{\n  \"schema\": 1\n  \"name\": \"x\"\n}\n"); },
       solve,
       {"case.json:3:", "invalid JSON"}},
      {"TruncatedFile", [](json d) { return d.dump(2).substr(0, 120); }, solve, {"case.json:", "invalid JSON"}},
      {"WrongSchema", [](json d) { return edited(d, "/schema", 2); }, solve, {"/schema", "got 2"}},
      {"UnknownTopLevelBlock",
       [](json d) { return edited(d, "/continum", json::object()); },
       solve,
       {"/continum", "did you mean", "continuum"}},
      {"MissingContinuumBlock", [](json d) { return removed(d, "/continuum"); }, solve, {"/continuum", "missing"}},
      {"UnknownKeyInBlock",
       [](json d) { return edited(d, "/continuum/c_meen", 0.5); },
       solve,
       {"/continuum/c_meen", "did you mean", "c_mean"}},
      {"UnknownKeyThreeDeep",
       [](json d) { return edited(d, "/continuum/kinematics/shear_rate/gama0", 0.5); },
       solve,
       {"/continuum/kinematics/shear_rate/gama0", "did you mean", "gamma0"}},
      {"UnknownKeyInArrayItem",
       [](json d) { return edited(d, "/continuum/segregation/0/SS", 0.1); },
       solve,
       {"/continuum/segregation/0/SS", "did you mean"}},
      {"WrongTypeStringForNumber",
       [](json d) { return edited(d, "/continuum/H", "25"); },
       solve,
       {"/continuum/H", "got \"25\""}},
      {"WrongTypeObjectForArray",
       [](json d) {
         return edited(d, "/continuum/segregation", json{{"term", "shear_rate"}});
       },
       solve,
       {"/continuum/segregation", "shear_rate"}},
      {"NegativeSegregation",
       [](json d) { return edited(d, "/continuum/segregation/0/S", -0.1); },
       solve,
       {"/continuum/segregation/0/S", ">= 0", "got -0.1"}},
      {"SizeRatioBelowOne",
       [](json d) { return edited(d, "/continuum/R", 0.8); },
       solve,
       {"/continuum/R", ">= 1", "got 0.8"}},
      {"ZeroHeight", [](json d) { return edited(d, "/continuum/H", 0); }, solve, {"/continuum/H", "> 0", "got 0"}},
      {"NegativeHeight", [](json d) { return edited(d, "/continuum/H", -5); }, solve, {"/continuum/H", "got -5"}},
      {"MeanConcentrationOne",
       [](json d) { return edited(d, "/continuum/c_mean", 1.0); },
       solve,
       {"/continuum/c_mean", "(0, 1)", "got 1.0"}},
      {"MeanConcentrationAboveOne",
       [](json d) { return edited(d, "/continuum/c_mean", 1.5); },
       solve,
       {"/continuum/c_mean", "got 1.5"}},
      {"NonIncreasingTableZ",
       [](json d) {
         return edited(d, "/continuum/kinematics/shear_rate",
                       json{{"kind", "table"}, {"z", {0, 10, 10, 25}}, {"value", {0.5, 0.1, 0.05, 0.01}}});
       },
       solve,
       {"/continuum/kinematics/shear_rate/z/2", "got 10 after 10"}},
      {"TableLengthMismatch",
       [](json d) {
         return edited(d, "/continuum/kinematics/shear_rate",
                       json{{"kind", "table"}, {"z", {0, 10, 25}}, {"value", {0.5, 0.1}}});
       },
       solve,
       {"/continuum/kinematics/shear_rate/value", "expected 3 values", "got 2"}},
      {"NaNSpelledInJson",
       [](json d) { return spelled(d, "\"S\": 0.1", "\"S\": NaN"); },
       solve,
       {"case.json:27:", "invalid JSON", "last read: '\"S\": N'"}},
      {"InfinitySpelledInJson",
       [](json d) { return spelled(d, "\"H\": 25", "\"H\": Infinity"); },
       solve,
       {"case.json:3:", "invalid JSON", "last read: '\"H\": I'"}},
      {"NumberBeyondDoubleRange",
       [](json d) { return spelled(d, "\"H\": 25", "\"H\": 1e999"); },
       solve,
       {"case.json", "overflow", "'1e999'"}},
      {"UnknownSegregationTerm",
       [](json d) { return edited(d, "/continuum/segregation/0/term", "shear_rat"); },
       solve,
       {"/continuum/segregation/0/term", "shear_rat", "did you mean 'shear_rate'"}},
      {"UnknownDiffusionTerm",
       [](json d) { return edited(d, "/continuum/diffusion/term", "granular"); },
       solve,
       {"/continuum/diffusion/term", "granular", "temperature"}},
      {"UnknownMode",
       [](json d) { return edited(d, "/continuum/mode", "stedy"); },
       solve,
       {"/continuum/mode", "stedy", "steady"}},
      {"MissingRequiredKey", [](json d) { return removed(d, "/continuum/H"); }, solve, {"/continuum/H", "missing"}},
      {"MissingFieldOfActiveTerm",
       [](json d) { return edited(d, "/continuum/segregation/0/term", "kinematic"); },
       solve,
       {"/continuum/kinematics/pressure", "missing"}},
      {"TooFewCells",
       [](json d) { return edited(d, "/continuum/grid/cells", 2); },
       solve,
       {"/continuum/grid/cells", "got 2"}},
      {"FractionalCells",
       [](json d) { return edited(d, "/continuum/grid/cells", 50.5); },
       solve,
       {"/continuum/grid/cells", "got 50.5"}},
      {"OutputTimeBeyondEnd",
       [](json d) {
         return edited(d, "/continuum/time/outputs", {10, 1e7});
       },
       solve,
       {"/continuum/time/outputs", "got [10, 10000000]"}},
      {"OutputFolderMissing",
       [](json d) { return d.dump(2); },
       {"solve", "case.json", "-o", "no_such_folder/out.h5"},
       {"-o no_such_folder/out.h5", "'no_such_folder' does not exist"}},
      {"CaseFileMissing",
       [](json d) { return d.dump(2); },
       {"solve", "nowhere.json", "-o", "out.h5"},
       {"nowhere.json: cannot open"}},
  };
}

// Bad --set arguments of sweep.
std::vector<BadInput> bad_sweep_inputs() {
  return {
      {"SweepSetWithoutEquals",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/S"}),
       {"--set", "/continuum/segregation/0/S", "POINTER=VALUES"}},
      {"SweepSetTwoFieldRange",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/S=0.05:0.2"}),
       {"--set", "cannot read '0.05:0.2'"}},
      {"SweepSetNotANumber",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/S=0.1,abc"}),
       {"--set", "'abc' is not a number"}},
      {"SweepSetBadCount",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/S=0.1:0.2:0"}),
       {"--set", "COUNT", "got '0'"}},
      {"SweepLogSpacingOfZero",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/diffusion/A=log:0:0.1:5"}),
       {"--set", "log spacing", "START > 0"}},
      {"SweepValueOutOfRange",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/S=0.1,-0.05"}),
       {"sweep point 1", "/continuum/segregation/0/S", "got -0.05"}},
      {"SweepUnknownPointer",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/s=0.1,0.2"}),
       {"/continuum/segregation/0/s", "did you mean /continuum/segregation/0/S"}},
      {"SweepPointerOutsideContinuum",
       [](json d) { return d.dump(2); },
       sweep({"/seed=1,2"}),
       {"'/seed'", "/continuum/"}},
      {"SweepNonNumericKey",
       [](json d) { return d.dump(2); },
       sweep({"/continuum/segregation/0/term=1,2"}),
       {"/continuum/segregation/0/term", "\"shear_rate\"", "not a number"}},
      {"SweepListOfUnequalLengths",
       [](json d) { return d.dump(2); },
       [] {
         auto args = sweep({"/continuum/segregation/0/S=0.1,0.2", "/continuum/diffusion/A=0.04,0.05,0.06"});
         args.push_back("--list");
         return args;
       }(),
       {"--list", "/continuum/segregation/0/S has 2", "/continuum/diffusion/A has 3"}},
      {"SweepBaseCaseInvalid",
       [](json d) { return edited(d, "/continuum/R", 0.5); },
       sweep({"/continuum/segregation/0/S=0.1,0.2"}),
       {"/continuum/R", "got 0.5"}},
  };
}

const std::vector<BadInput>& bad_inputs() {
  static const std::vector<BadInput> cases = [] {
    std::vector<BadInput> all = bad_case_inputs();
    for (auto& bad : bad_sweep_inputs()) all.push_back(std::move(bad));
    return all;
  }();
  return cases;
}

using granseg::continuum::testing::contains_piece;

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, FailsWithOneClearMessageAndLeavesNoOutput) {
  const BadInput& bad = GetParam();
  ScratchDir dir("bad_" + bad.name);
  dir.write_text("case.json", bad.case_text(example_case("quick")));
  const CliRun run = run_granseg(bad.args, dir.path());

  EXPECT_EQ(run.exit_status, exit_input_error) << run.err;
  for (const auto& needle : bad.needles) {
    EXPECT_TRUE(contains_piece(run.err, needle)) << "message lacks '" << needle << "':\n" << run.err;
  }
  // One message: a single line on stderr, starting with the program's error prefix.
  EXPECT_EQ(run.err.rfind("granseg: error: ", 0), 0u) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"case.json"}) << "output or temporary left behind";
}

INSTANTIATE_TEST_SUITE_P(Cli, BadInputTest, ::testing::ValuesIn(bad_inputs()),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

// A run that fails after the input was accepted (the step limit) must not leave a file either.
TEST(CliRunFailure, StepLimitIsRunErrorWithNoOutput) {
  ScratchDir dir("run_failure");
  json doc = example_case("quick");
  doc["continuum"]["solver"]["max_steps"] = 3;
  dir.write_json("case.json", doc);
  const CliRun run = run_granseg(solve, dir.path());
  EXPECT_EQ(run.exit_status, 3) << run.err;
  EXPECT_NE(run.err.find("granseg: run failed: "), std::string::npos) << run.err;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"case.json"});
}

}  // namespace
}  // namespace granseg::test
