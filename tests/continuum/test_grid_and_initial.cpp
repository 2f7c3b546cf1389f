// The finite-volume grid (uniform and stretched) and the initial conditions of continuum/case.hpp
// on it: step, normal and per-cell starts, each with its cell averages and its mass.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg::continuum {
namespace {

double mass(const Grid& grid, const std::vector<double>& c) {
  double m = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) m += grid.widths[i] * c[i];
  return m;
}

// Each cell `ratio` times the one below, ending exactly on [0, H]; the widths come from
// differences of rescaled running sums, so their ratios hold to round-off of the faces
// (about 1e-15 H over widths of 0.1-1.5, i.e. < 1e-13 relative).
TEST(Grid, StretchedCellsGrowGeometricallyAndFillTheHeight) {
  for (const double ratio : {1.05, 0.95}) {
    const Grid grid = make_grid({GridSpec::Kind::stretched, 60, ratio}, 25.0);
    ASSERT_EQ(grid.size(), 60u);
    EXPECT_EQ(grid.faces.front(), 0.0);
    EXPECT_EQ(grid.faces.back(), 25.0);
    double sum = 0.0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      EXPECT_GT(grid.widths[i], 0.0);
      EXPECT_NEAR(grid.centres[i], 0.5 * (grid.faces[i] + grid.faces[i + 1]), 1e-15 * 25.0);
      if (i > 0) {
        EXPECT_NEAR(grid.widths[i] / grid.widths[i - 1], ratio, 1e-13) << "cell " << i;
      }
      sum += grid.widths[i];
    }
    EXPECT_NEAR(sum, 25.0, 1e-13);
    // h0 (r^N - 1) / (r - 1) = H
    EXPECT_NEAR(grid.widths[0], 25.0 * (ratio - 1.0) / (std::pow(ratio, 60.0) - 1.0), 1e-14);
  }
  const Grid uniform = make_grid({GridSpec::Kind::stretched, 10, 1.0}, 5.0);
  for (double h : uniform.widths) EXPECT_NEAR(h, 0.5, 1e-15);
}

// A transient run on a stretched grid conserves the mass to round-off and ends on the discrete
// logistic of that grid: logit(c) linear in the cell centres with slope q/D = 1/ell (the zero
// flux of the fitted scheme across every face). At t = 1e8 the run sits on that state, so what
// is left is round-off of the logits of c >= 1e-4 over centre spacings of about 0.2
// (eps / 1e-4 / 0.2 = 1e-11; 2.2e-12 measured).
TEST(Grid, ATransientOnAStretchedGridEndsOnItsDiscreteLogistic) {
  ContinuumCase spec = testing::anchor_case(80);
  spec.grid.kind = GridSpec::Kind::stretched;
  spec.grid.ratio = 0.98;  // refines the top, where the large particles gather
  spec.c_mean = 0.3;
  const ContinuumResult r = solve(spec);
  testing::expect_mass_and_bounds(r, 1e-13, 1e-14, "stretched");
  const double ell = 0.042 * 1.25 * 1.25 / 0.1;
  const std::vector<double> c = r.final_profile();
  double worst = 0.0;
  std::size_t compared = 0;
  for (std::size_t i = 1; i < r.cells(); ++i) {
    if (std::min({c[i], 1 - c[i], c[i - 1], 1 - c[i - 1]}) < 1e-4) continue;
    const double slope = (std::log(c[i] / (1 - c[i])) - std::log(c[i - 1] / (1 - c[i - 1]))) / (r.z[i] - r.z[i - 1]);
    worst = std::max(worst, std::fabs(slope * ell - 1.0));
    ++compared;
  }
  EXPECT_GT(compared, 10u);
  EXPECT_LT(worst, 2e-11);
}

// The step start: `below` under the interface, the rest from the mass; the cut cell takes the
// shares of both. The mass is c_mean H to round-off on any grid.
TEST(InitialCondition, AStepKeepsTheMassAndSplitsTheCutCell) {
  ContinuumCase spec = testing::anchor_case(10);  // h = 2.5
  spec.c_mean = 0.4;
  spec.initial.kind = InitialSpec::Kind::step;
  spec.initial.step_z = 6.0;  // 2.4 cells
  spec.initial.step_below = 0.9;
  const double above = (0.4 * 25.0 - 0.9 * 6.0) / 19.0;
  const DiscreteModel model(spec);
  const std::vector<double> c = model.initial_state();
  ASSERT_EQ(c.size(), 10u);
  EXPECT_EQ(c[0], 0.9);
  EXPECT_EQ(c[1], 0.9);
  EXPECT_NEAR(c[2], 0.9 * 0.4 + above * 0.6, 1e-15);
  for (std::size_t i = 3; i < 10; ++i) EXPECT_NEAR(c[i], above, 1e-16) << "cell " << i;
  EXPECT_NEAR(mass(model.grid(), c), 0.4 * 25.0, 1e-14);

  spec.grid = {GridSpec::Kind::stretched, 37, 1.04};
  EXPECT_NEAR(mass(make_grid(spec.grid, spec.H), DiscreteModel(spec).initial_state()), 0.4 * 25.0, 1e-13);
}

// The step through the case file, as documented in CASE.md: {"kind": "step", "z", "below"}.
TEST(InitialCondition, AStepFromTheCaseFile) {
  auto document = testing::anchor_document(50);
  document["continuum"]["initial"] = {{"kind", "step"}, {"z", 5.0}, {"below", 0.0}};
  document["continuum"]["c_mean"] = 0.6;
  const ContinuumCase spec = testing::parse_document(document);
  ASSERT_EQ(spec.initial.kind, InitialSpec::Kind::step);
  const std::vector<double> c = DiscreteModel(spec).initial_state();
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(c[i], 0.0) << "cell " << i;
  for (std::size_t i = 10; i < 50; ++i) EXPECT_NEAR(c[i], 0.75, 1e-15) << "cell " << i;  // 0.6 * 25 / 20
}

// The normal start: small below (1 - c_mean) H, large above: SI = +1 when the interface lies on
// a face, the mirror of the inverse start.
TEST(InitialCondition, NormalIsPureLargeOnTop) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.c_mean = 0.25;
  spec.initial.kind = InitialSpec::Kind::normal;
  const DiscreteModel model(spec);
  const std::vector<double> c = model.initial_state();
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ(c[i], i < 15 ? 0.0 : 1.0) << "cell " << i;
  const Segregation s = segregation_index(model.grid(), c.data());
  EXPECT_NEAR(s.COM_L, 25.0 * (1.0 - 0.125), 1e-14);
  EXPECT_NEAR(s.SI, 1.0, 1e-15);
  spec.initial.kind = InitialSpec::Kind::inverse;
  const std::vector<double> inverse = DiscreteModel(spec).initial_state();
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ(inverse[i], c[19 - i]) << "cell " << i;
}

// Equal bins may pass unit widths: the centres of mass are then exactly the plain-sum ones
// (sum z c / sum c), which is what a DEM bed's binned profile needs; on a uniform grid the
// cell-width weights give the same SI up to rounding. An absent species sits at H / 2.
TEST(SegregationIndex, UnitWidthsGiveThePlainCentresOfMassBitForBit) {
  const std::vector<double> z{0.5, 1.5, 2.5, 3.5, 4.5}, c{0.1, 0.35, 0.2, 0.7, 0.9};
  double mL = 0, zL = 0, mS = 0, zS = 0;
  for (std::size_t b = 0; b < z.size(); ++b) {
    mL += c[b];
    zL += z[b] * c[b];
    mS += 1.0 - c[b];
    zS += z[b] * (1.0 - c[b]);
  }
  const Segregation unit = segregation_index(z, std::vector<double>(z.size(), 1.0), 5.0, c.data());
  EXPECT_EQ(unit.COM_L, zL / mL);
  EXPECT_EQ(unit.COM_S, zS / mS);
  EXPECT_EQ(unit.SI, 2.0 * (zL / mL - zS / mS) / 5.0);
  GridSpec spec;
  spec.cells = 5;
  EXPECT_NEAR(segregation_index(make_grid(spec, 5.0), c.data()).SI, unit.SI, 1e-15);
  const std::vector<double> none(z.size(), 0.0);
  EXPECT_EQ(segregation_index(z, std::vector<double>(z.size(), 1.0), 5.0, none.data()).COM_L, 2.5);
}

// Per-cell values (C++ callers, e.g. a fit starting from a DEM profile) are used as given, and
// the first record of a run is exactly them; a wrong count or value is named.
TEST(InitialCondition, CellsAreUsedAsGivenAndCheckedOneByOne) {
  ContinuumCase spec = testing::anchor_case(5);
  spec.initial.kind = InitialSpec::Kind::cells;
  spec.initial.cells = {0.9, 0.7, 0.5, 0.3, 0.1};
  spec.c_mean = 0.5;
  spec.time.t_end = 1.0;
  spec.time.outputs = {1.0};
  check_continuum_case(spec);
  EXPECT_EQ(DiscreteModel(spec).initial_state(), spec.initial.cells);
  const ContinuumResult r = solve(spec);
  EXPECT_EQ(std::vector<double>(r.profile(0), r.profile(0) + 5), spec.initial.cells);

  const auto expect_refused = [&](const ContinuumCase& bad, const std::string& piece) {
    try {
      check_continuum_case(bad);
      FAIL() << "accepted: " << piece;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(piece), std::string::npos) << e.what();
    }
  };
  ContinuumCase bad = spec;
  bad.initial.cells.pop_back();
  expect_refused(bad, "/continuum/initial/cells: expected one value per cell (5), got 4");
  bad = spec;
  bad.initial.cells[3] = 1.2;
  expect_refused(bad, "/continuum/initial/cells/3");
}

}  // namespace
}  // namespace granseg::continuum
