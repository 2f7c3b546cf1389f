// The initial condition kinds of the continuum case, cell by cell: inverse, normal and step are
// the exact cell averages of their step profiles (interfaces inside a cell, on uniform and
// stretched grids), mixed is c_mean everywhere, cells (C++ only) is used as given and checked;
// every kind holds the mass c_mean H.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace granseg::continuum {
namespace {

using nlohmann::json;

ContinuumCase case_with(const char* initial, double c_mean, bool stretched) {
  json document = testing::anchor_document(40);
  document["continuum"]["c_mean"] = c_mean;
  document["continuum"]["initial"] = json::parse(initial);
  if (stretched) document["continuum"]["grid"] = json::parse(R"({"kind": "stretched", "cells": 40, "ratio": 1.05})");
  return testing::parse_document(document);
}

// The exact average over cell i of a profile that is `below` for z < z_s and `above` above it.
double step_average(const Grid& grid, std::size_t i, double z_s, double below, double above) {
  const double lo = grid.faces[i], hi = grid.faces[i + 1];
  const double under = std::clamp(z_s, lo, hi) - lo;  // the length of the cell below z_s
  return (below * under + above * (hi - lo - under)) / (hi - lo);
}

void expect_profile(const ContinuumCase& spec, double z_s, double below, double above, const std::string& label) {
  const DiscreteModel model(spec);
  const Grid& grid = model.grid();
  const std::vector<double> c = model.initial_state();
  ASSERT_EQ(c.size(), grid.size());
  std::size_t partial = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c[i], step_average(grid, i, z_s, below, above), 1e-14) << label << " cell " << i;
    partial += c[i] != below && c[i] != above;
  }
  EXPECT_EQ(partial, 1u) << label << ": the interface lies inside one cell";
  EXPECT_NEAR(model.mass(c.data()), spec.c_mean * spec.H, 1e-12) << label;
}

TEST(InitialConditions, InverseNormalAndStepAreTheCellAveragesOfTheirSteps) {
  const double H = 25.0, c_mean = 0.33;
  for (bool stretched : {false, true}) {
    const std::string grid = stretched ? " (stretched)" : " (uniform)";
    // Inverse: large grains (c = 1) below c_mean H; normal: above (1 - c_mean) H.
    expect_profile(case_with(R"({"kind": "inverse"})", c_mean, stretched), c_mean * H, 1.0, 0.0, "inverse" + grid);
    expect_profile(case_with(R"({"kind": "normal"})", c_mean, stretched), (1 - c_mean) * H, 0.0, 1.0, "normal" + grid);
    // Step: `below` under z, and above z what the mass leaves, (c_mean H - below z) / (H - z).
    const double z = 10.3, below = 0.6;
    expect_profile(case_with(R"({"kind": "step", "z": 10.3, "below": 0.6})", c_mean, stretched), z, below,
                   (c_mean * H - below * z) / (H - z), "step" + grid);
  }
}

TEST(InitialConditions, MixedIsTheMeanEverywhere) {
  const ContinuumCase spec = case_with(R"({"kind": "mixed"})", 0.37, true);
  const DiscreteModel model(spec);
  for (double c : model.initial_state()) EXPECT_EQ(c, 0.37);
}

TEST(InitialConditions, CellsAreUsedAsGivenAndChecked) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.initial.kind = InitialSpec::Kind::cells;
  for (int i = 0; i < 20; ++i) spec.initial.cells.push_back(0.05 * i + 0.01 * (i % 3));
  double mass = 0.0;
  for (double c : spec.initial.cells) mass += c * spec.H / 20.0;
  spec.c_mean = mass / spec.H;
  ASSERT_NO_THROW(check_continuum_case(spec));
  const DiscreteModel model(spec);
  EXPECT_EQ(model.initial_state(), spec.initial.cells);
  EXPECT_NEAR(DiscreteModel::initial_mean(spec), spec.c_mean, 1e-15);

  auto expect_refused = [&](ContinuumCase bad, const std::string& pointer, const std::string& value) {
    try {
      check_continuum_case(bad);
      ADD_FAILURE() << "accepted " << pointer;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(pointer), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  };
  ContinuumCase short_list = spec;
  short_list.initial.cells.pop_back();
  expect_refused(short_list, "/continuum/initial/cells", "got 19");
  ContinuumCase out_of_range = spec;
  out_of_range.initial.cells[7] = 1.25;
  expect_refused(out_of_range, "/continuum/initial/cells/7", "1.25");
}

}  // namespace
}  // namespace granseg::continuum
