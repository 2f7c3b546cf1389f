// Parsing of the continuum block: defaults resolved, and each bad input rejected with one message
// naming the JSON pointer (and the value where there is one).
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/terms.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <string>

namespace granseg::continuum {
namespace {

using nlohmann::json;

TEST(CaseParsing, AnchorResolvesWithDefaults) {
  CaseDocument doc = CaseDocument::from_json(testing::anchor_document(), "test");
  const ContinuumCase spec = parse_continuum_case(doc.block("continuum"));
  EXPECT_EQ(spec.grid.cells, 200);
  EXPECT_EQ(spec.segregation.size(), 1u);
  EXPECT_DOUBLE_EQ(spec.segregation[0].parameters[0], 0.1);
  ASSERT_TRUE(spec.d_mean.has_value());
  EXPECT_DOUBLE_EQ(*spec.d_mean, 1.25);
  EXPECT_EQ(spec.time.outputs.size(), 20u);
  EXPECT_DOUBLE_EQ(spec.time.outputs.back(), 1e8);
  const json& resolved = doc.resolved()["continuum"];
  EXPECT_DOUBLE_EQ(resolved["d_S"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(resolved["solver"]["max_steps"].get<double>(), 200000);
  EXPECT_EQ(resolved["mode"], "transient");
}

TEST(CaseParsing, TermDefaultsComeFromTheMixture) {
  json document = testing::anchor_document();
  document["continuum"]["R"] = 2.0;
  document["continuum"]["segregation"] = json::parse(R"([{"term": "shear_rate"}, {"term": "kinematic"}])");
  document["continuum"]["kinematics"]["pressure"] = json::parse(R"({"kind": "hydrostatic", "load": 2})");
  document["continuum"]["kinematics"]["solid_fraction"] = json::parse(R"({"kind": "constant"})");
  CaseDocument doc = CaseDocument::from_json(document, "test");
  const ContinuumCase spec = parse_continuum_case(doc.block("continuum"));
  EXPECT_NEAR(spec.segregation[0].parameters[0], 0.26 * std::log(2.0), 1e-15);
  EXPECT_NEAR(spec.segregation[1].parameters[1], jing_f_k(2.0) / jing_f_g(2.0), 1e-15);
  EXPECT_NEAR(doc.resolved()["continuum"]["segregation"][1]["kappa"].get<double>(), jing_f_k(2.0) / jing_f_g(2.0),
              1e-15);
}

TEST(CaseParsing, UnusedFieldsAreNotRequired) {
  json document = testing::anchor_document();
  EXPECT_NO_THROW(testing::parse_document(document));  // no T, p, phi given, none needed
  document["continuum"]["segregation"][0] = json::parse(R"({"term": "temperature", "S_T": 0.1})");
  try {
    testing::parse_document(document);
    FAIL() << "temperature is needed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/continuum/kinematics/temperature"), std::string::npos) << e.what();
  }
}

struct BadInput {
  const char* name;
  const char* patch;  // JSON patch applied to the anchor document
  const char* pointer;
  // Text the message must contain besides the pointer: the value as the message quotes it
  // ("got ..."), or the words of the complaint; never a piece the fixed wording of every such
  // message ("expected a number > 0") could supply.
  const char* value;
};

using granseg::continuum::testing::contains_piece;

class BadContinuumInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadContinuumInput, NamesThePointerAndTheValue) {
  const BadInput& bad = GetParam();
  const json document = testing::anchor_document().patch(json::parse(bad.patch));
  try {
    testing::parse_document(document);
    FAIL() << "accepted: " << bad.patch;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(bad.pointer), std::string::npos) << message;
    EXPECT_TRUE(contains_piece(message, bad.value)) << "lacks '" << bad.value << "': " << message;
  }
}

const BadInput bad_inputs[] = {
    {"NegativeS", R"([{"op":"replace","path":"/continuum/segregation/0/S","value":-0.1}])",
     "/continuum/segregation/0/S", "got -0.1"},
    {"SizeRatioBelowOne", R"([{"op":"replace","path":"/continuum/R","value":0.9}])", "/continuum/R", "got 0.9"},
    {"ZeroHeight", R"([{"op":"replace","path":"/continuum/H","value":0}])", "/continuum/H", "got 0"},
    {"MeanAboveOne", R"([{"op":"replace","path":"/continuum/c_mean","value":1.2}])", "/continuum/c_mean", "got 1.2"},
    {"MeanZero", R"([{"op":"replace","path":"/continuum/c_mean","value":0}])", "/continuum/c_mean", "got 0"},
    {"UnknownTopKey", R"([{"op":"add","path":"/continuum/c_maen","value":3}])", "/continuum/c_maen",
     "did you mean 'c_mean'"},
    {"UnknownDeepKey", R"([{"op":"add","path":"/continuum/kinematics/shear_rate/gama0","value":3}])",
     "/continuum/kinematics/shear_rate/gama0", "did you mean 'gamma0'"},
    {"UnknownTermKey", R"([{"op":"add","path":"/continuum/segregation/0/s","value":3}])", "/continuum/segregation/0/s",
     "unknown key 's' (did you mean 'S'?)"},
    {"UnknownTerm", R"([{"op":"replace","path":"/continuum/segregation/0/term","value":"sheer_rate"}])",
     "/continuum/segregation/0/term", "did you mean 'shear_rate'"},
    {"UnknownDiffusion", R"([{"op":"replace","path":"/continuum/diffusion/term","value":"temperatur"}])",
     "/continuum/diffusion/term", "did you mean 'temperature'"},
    {"WrongType", R"([{"op":"replace","path":"/continuum/H","value":"25"}])", "/continuum/H", "got \"25\""},
    {"SegregationNotArray", R"([{"op":"replace","path":"/continuum/segregation","value":{"term":"shear_rate"}}])",
     "/continuum/segregation", "got {\"term\":\"shear_rate\"}"},
    {"EmptySegregation", R"([{"op":"replace","path":"/continuum/segregation","value":[]}])", "/continuum/segregation",
     "got []"},
    {"NonIncreasingTable",
     R"([{"op":"replace","path":"/continuum/kinematics/shear_rate","value":{"kind":"table","z":[0,10,10,25],"value":[1,1,1,1]}}])",
     "/continuum/kinematics/shear_rate/z/2", "got 10 after 10"},
    {"TableNotCovering",
     R"([{"op":"replace","path":"/continuum/kinematics/shear_rate","value":{"kind":"table","z":[0,10,20],"value":[1,1,1]}}])",
     "/continuum/kinematics/shear_rate/z", "got [0, 20]"},
    {"TableLengths",
     R"([{"op":"replace","path":"/continuum/kinematics/shear_rate","value":{"kind":"table","z":[0,10,25],"value":[1,1]}}])",
     "/continuum/kinematics/shear_rate/value", "got 2"},
    {"NegativeTableValue",
     R"([{"op":"replace","path":"/continuum/kinematics/shear_rate","value":{"kind":"table","z":[0,10,25],"value":[1,-1,1]}}])",
     "/continuum/kinematics/shear_rate/value/1", "got -1"},
    {"MissingDiffusion", R"([{"op":"remove","path":"/continuum/diffusion"}])", "/continuum/diffusion",
     "required key is missing"},
    {"MissingShearRate", R"([{"op":"remove","path":"/continuum/kinematics/shear_rate"}])",
     "/continuum/kinematics/shear_rate", "required key is missing"},
    {"BadMode", R"([{"op":"add","path":"/continuum/mode","value":"stedy"}])", "/continuum/mode",
     "did you mean 'steady'"},
    {"FewCells", R"([{"op":"replace","path":"/continuum/grid/cells","value":2}])", "/continuum/grid/cells", "got 2"},
    {"FractionalCells", R"([{"op":"replace","path":"/continuum/grid/cells","value":20.5}])", "/continuum/grid/cells",
     "got 20.5"},
    {"RatioOnUniform", R"([{"op":"add","path":"/continuum/grid/ratio","value":1.1}])", "/continuum/grid/ratio",
     "unknown key"},
    {"StepAboveImpossible",
     R"([{"op":"replace","path":"/continuum/initial","value":{"kind":"step","z":20,"below":1}}])",
     "/continuum/initial/below", "would be -1.5, outside [0, 1]"},
    {"OutputsBeyondEnd", R"([{"op":"replace","path":"/continuum/time/outputs","value":[1,2e8]}])",
     "/continuum/time/outputs", "got [1, 200000000]"},
    {"ZeroRtol", R"([{"op":"add","path":"/continuum/solver/rtol","value":0}])", "/continuum/solver/rtol", "got 0"},
    {"MaxOrderSix", R"([{"op":"add","path":"/continuum/solver/max_order","value":6}])", "/continuum/solver/max_order",
     "got 6"},
    {"ZeroSetupFrequency", R"([{"op":"add","path":"/continuum/solver/setup_frequency","value":0}])",
     "/continuum/solver/setup_frequency", "got 0"},
    {"FractionalJacobianFrequency", R"([{"op":"add","path":"/continuum/solver/jacobian_frequency","value":1.5}])",
     "/continuum/solver/jacobian_frequency", "got 1.5"},
    {"AlphaAboveOne", R"([{"op":"add","path":"/continuum/factors","value":{"asymmetry":{"alpha":1.5}}}])",
     "/continuum/factors/asymmetry/alpha", "got 1.5"},
    {"PressureWithoutReference", R"([{"op":"add","path":"/continuum/factors","value":{"pressure_weakening":{}}}])",
     "/continuum/factors/pressure_weakening/p_ref", "required key is missing"},
    {"CmeanWithTable",
     R"([{"op":"replace","path":"/continuum/initial","value":{"kind":"table","z":[0,25],"value":[1,0]}}])",
     "/continuum/c_mean", "must not be given with a table initial condition"},
    {"NegativeDmean", R"([{"op":"replace","path":"/continuum/diffusion/d_mean","value":-1}])",
     "/continuum/diffusion/d_mean", "got -1"},
};

INSTANTIATE_TEST_SUITE_P(Unit, BadContinuumInput, ::testing::ValuesIn(bad_inputs),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.name); });

// The table gives c at the cell centres and c_mean is their cell-weighted mean. A straight-line
// table (two points: linear interpolation; three collinear points: the Steffen spline, which
// keeps a straight line straight) makes the midpoint sum exact: c_mean = (c(0) + c(H)) / 2.
TEST(CaseParsing, TableInitialConditionSetsTheMass) {
  struct Table {
    const char* json;
    double exact_mean;
  };
  for (const Table& t : {Table{R"({"kind": "table", "z": [0, 25], "value": [0.9, 0.2]})", 0.55},
                         Table{R"({"kind": "table", "z": [0, 10, 25], "value": [0.9, 0.66, 0.3]})", 0.6}}) {
    for (long cells : {100L, 37L}) {
      json document = testing::anchor_document(cells);
      document["continuum"].erase("c_mean");
      document["continuum"]["initial"] = json::parse(t.json);
      const ContinuumCase spec = testing::parse_document(document);
      EXPECT_NEAR(spec.c_mean, t.exact_mean, 1e-14) << t.json << " on " << cells << " cells";
    }
  }
}

TEST(CaseParsing, CheckOfCppBuiltCaseUsesTheSameMessages) {
  ContinuumCase spec = testing::anchor_case();
  spec.segregation[0].parameters[0] = -1.0;
  try {
    check_continuum_case(spec);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/continuum/segregation/0/S: expected a number >= 0, got -1"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace granseg::continuum
