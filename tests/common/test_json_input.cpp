#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/json_input.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg {
namespace {

using testing::input_error_of;

TEST(JsonReader, ReadsValuesAndRecordsDefaults) {
  const Json source = Json::parse(R"({"A": 0.5, "n": 3, "name": "x", "flag": true})");
  Json resolved;
  JsonReader r(source, "/block", resolved);
  EXPECT_DOUBLE_EQ(r.number("A", Range::positive()), 0.5);
  EXPECT_EQ(r.integer("n", 1, 10), 3);
  EXPECT_EQ(r.string("name"), "x");
  EXPECT_TRUE(r.boolean("flag", false));
  EXPECT_DOUBLE_EQ(r.number("B", 2.5, Range::positive()), 2.5);
  r.finish();
  EXPECT_DOUBLE_EQ(resolved["B"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(resolved["A"].get<double>(), 0.5);
}

TEST(JsonReader, OutOfRangeNamesPointerAndValue) {
  const Json source = Json::parse(R"({"diffusion": {"A": -1}})");
  Json resolved;
  JsonReader r(source, "/continuum", resolved);
  const std::string msg = input_error_of([&] { r.object("diffusion").number("A", Range::positive()); });
  EXPECT_EQ(msg, "/continuum/diffusion/A: expected a number > 0, got -1");
}

TEST(JsonReader, WrongTypeAndMissingKey) {
  const Json source = Json::parse(R"({"H": "tall"})");
  Json resolved;
  JsonReader r(source, "/c", resolved);
  EXPECT_NE(input_error_of([&] { r.number("H", Range::positive()); }).find("/c/H: expected a number > 0, got \"tall\""),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { r.number("W", Range::positive()); }).find("/c/W: required key is missing"),
            std::string::npos);
}

TEST(JsonReader, UnknownKeySuggestsClosestName) {
  const Json source = Json::parse(R"({"gamma0": 1, "lenght": 3})");
  Json resolved;
  JsonReader r(source, "/k", resolved);
  r.number("gamma0");
  r.number("length", 3.0);
  const std::string msg = input_error_of([&] { r.finish(); });
  EXPECT_EQ(msg, "/k/lenght: unknown key 'lenght' (did you mean 'length'?)");
}

TEST(JsonReader, ChoiceListsAlternatives) {
  const Json source = Json::parse(R"({"term": "shear_rat"})");
  Json resolved;
  JsonReader r(source, "/s/0", resolved);
  const std::string msg = input_error_of([&] { r.choice("term", {"shear_rate", "temperature"}); });
  EXPECT_NE(msg.find("did you mean 'shear_rate'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/s/0/term"), std::string::npos) << msg;
}

TEST(JsonReader, IncreasingTableRejectsRepeat) {
  const Json source = Json::parse(R"({"z": [0, 1, 1, 2]})");
  Json resolved;
  JsonReader r(source, "/t", resolved);
  EXPECT_NE(input_error_of([&] { r.increasing("z"); }).find("/t/z/2: values must strictly increase"),
            std::string::npos);
}

TEST(JsonReader, IntegerRejectsFraction) {
  const Json source = Json::parse(R"({"cells": 10.5})");
  Json resolved;
  JsonReader r(source, "/g", resolved);
  EXPECT_NE(input_error_of([&] { r.integer("cells", 2, 100000); }).find("/g/cells: expected an integer"),
            std::string::npos);
}

TEST(Range, RejectsNonFinite) {
  EXPECT_FALSE(Range::any().contains(std::nan("")));
  EXPECT_FALSE(Range::any().contains(INFINITY));
  EXPECT_TRUE(Range::open(0, 1).contains(0.5));
  EXPECT_FALSE(Range::open(0, 1).contains(1.0));
  EXPECT_EQ(Range::open(0, 1).describe(), "a number in (0, 1)");
}

TEST(CaseDocument, ChecksSchemaAndTopLevelKeys) {
  EXPECT_NE(input_error_of([] { CaseDocument::from_json(Json::parse(R"({"schema": 2})"), "x.json"); }).find("/schema"),
            std::string::npos);
  EXPECT_NE(input_error_of([] {
              CaseDocument::from_json(Json::parse(R"({"schema": 1, "contnuum": {}})"), "x.json");
            }).find("/contnuum: unknown key 'contnuum' (did you mean 'continuum'?)"),
            std::string::npos);
  EXPECT_NE(input_error_of([] {
              CaseDocument::from_json(Json::parse(R"({"schema": 1, "dem": 3})"), "x.json");
            }).find("/dem: expected an object"),
            std::string::npos);
  auto doc = CaseDocument::from_json(Json::parse(R"({"schema": 1, "seed": 7, "continuum": {"H": 2}})"), "a/b.json");
  EXPECT_EQ(doc.name(), "b");
  EXPECT_EQ(doc.seed(), 7u);
  auto block = doc.block("continuum");
  EXPECT_DOUBLE_EQ(block.number("H"), 2.0);
  EXPECT_DOUBLE_EQ(doc.resolved()["continuum"]["H"].get<double>(), 2.0);
  EXPECT_NE(input_error_of([&] { doc.block("dem"); }).find("/dem: required block is missing"), std::string::npos);
}

}  // namespace
}  // namespace granseg
