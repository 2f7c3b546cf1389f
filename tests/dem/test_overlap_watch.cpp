// Long runs must not die on one marginal overlap (issue 15, section 5): a slow squeeze past the
// old 5 % limit goes on and is recorded by the overlap watch; an unstable dt still ends the run
// with a reason; the census at an output step agrees with the force pass's own watch.
#include "engine_test_scenes.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace granseg::dem {
namespace {

using testing::config_from;

// A small grain A against the side wall y = 0, and a heavy grain B (125 times its mass) moving
// slowly onto it along -y: A is squeezed between wall and B. B's deceleration takes about
// pi sqrt(m_B / k_series) = 0.15 time units, some 15 collision times, so A is loaded
// quasi-statically (a slow squeeze, not an impact). Undamped, the largest compression of the two
// springs in series is X = v sqrt(m_B / k_series) with k_series = kappa m_A / 2 (nearly: the
// A-B spring has m_eff = 125/126 m_A), shared about equally between the A-wall and A-B contacts.
SceneConfig squeeze_config(double dt_fraction) {
  // size_ratio 5: the neighbour grid must hold a sphere of diameter 5.
  SceneConfig config =
      config_from(Json{{"mixture", {{"size_ratio", 5.0}}}, {"contact", {{"stiffness", 1e3}, {"dt_fraction", 0.02}}}});
  config.contact.dt_fraction = dt_fraction;  // past the parser's limit for the unstable case
  config.gravity = false;
  config.threads = 1;
  return config;
}

std::vector<Grain> squeeze_grains(double speed) {
  const double gap = 0.01;
  return {{Species::small, 0.5, {10.0, 0.5, 5.0}, {}, {}},
          {Species::large, 2.5, {10.0, 1.0 + 2.5 + gap, 5.0}, {0.0, -speed, 0.0}, {}}};
}

// The A-B overlap ratio the undamped series-spring estimate gives for approach speed v.
double expected_squeeze_ratio(const SceneConfig& config, double speed) {
  const ContactConstants k = derive_contact_constants(config);
  const double m_a = 1.0, m_b = 125.0;
  const double k_wall = k.kappa * m_a, k_pair = k.kappa * m_a * m_b / (m_a + m_b);
  const double k_series = k_wall * k_pair / (k_wall + k_pair);
  const double compression = speed * std::sqrt(m_b / k_series);
  return compression * k_wall / (k_wall + k_pair) / 1.0;  // the A-B share, over A's diameter 1
}

TEST(OverlapWatch, SlowSqueezePastFivePercentGoesOnAndIsRecorded) {
  const SceneConfig config = squeeze_config(0.02);
  const double speed = 2.8;
  const double expected = expected_squeeze_ratio(config, speed);
  ASSERT_GT(expected, 0.06);  // the scene really goes past the old hard limit of 5 %
  Simulation sim = Simulation::from_grains(config, squeeze_grains(speed));
  // B comes back after about 0.15 time units; 0.4 covers approach, squeeze and release.
  ASSERT_NO_THROW(sim.advance_to_time(0.4));
  const OverlapWatch& w = sim.run_watch();
  // Damping takes a little off the undamped estimate (damping ratio of the slow mode ~0.01);
  // 5 % covers it and the step resolution of the peak (~800 steps across the squeeze).
  EXPECT_NEAR(w.largest, expected, 0.05 * expected);
  EXPECT_GT(w.largest, 0.06);
  EXPECT_EQ(std::min(w.id_i, w.id_j), 0);  // the A-B pair, whose spring is the softer
  EXPECT_EQ(std::max(w.id_i, w.id_j), 1);
  EXPECT_GT(w.steps_above_warning, 0);  // above the default warning level of 5 %
  EXPECT_EQ(w.steps, sim.step_count());
  // B has turned back: the squeeze is over and nothing was unstable.
  const auto& s = sim.state();
  const std::size_t b = s.id[0] == 1 ? 0 : 1;
  EXPECT_GT(s.velocity[b].y, 0.0);
  EXPECT_LT(sim.max_overlap_ratio(), 1e-12);
}

TEST(OverlapWatch, DtFarTooLargeAbortsWithTheReason) {
  // dt = t_c: omega dt ~ pi for the pair, past velocity Verlet's limit of 2; the overlaps grow
  // by a large factor per step until they pass overlap_abort.
  const SceneConfig config = squeeze_config(1.0);
  Simulation sim = Simulation::from_grains(config, squeeze_grains(0.5));
  try {
    sim.advance_to_time(2.0);
    FAIL() << "an unstable dt ran to the end; largest overlap " << sim.run_watch().largest;
  } catch (const RunError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("DEM unstable at step"), std::string::npos) << message;
    EXPECT_TRUE(message.find("overlap_abort") != std::string::npos || message.find("non-finite") != std::string::npos)
        << message;
    EXPECT_NE(message.find("dt_fraction (now 1)"), std::string::npos) << message;
  }
}

TEST(OverlapWatch, CensusAtAStepAgreesWithTheForcePassWatch) {
  // Right after a step, the census (a serial pass at the current positions) sees the contacts
  // the force pass of that step saw, so its largest ratio is the step's watched maximum.
  const SceneConfig config = squeeze_config(0.02);
  Simulation sim = Simulation::from_grains(config, squeeze_grains(2.8));
  sim.advance_to_time(0.08);  // mid-squeeze: both contacts loaded
  const OverlapCensus c = sim.overlap_census();
  EXPECT_EQ(c.contacts, 2);  // A-B and A-wall
  EXPECT_DOUBLE_EQ(c.largest, sim.max_overlap_ratio());
  EXPECT_GT(c.largest, 0.02);
  EXPECT_LE(c.mean, c.largest);
  EXPECT_GE(c.above_1pct, c.above_2pct);
  EXPECT_GE(c.above_2pct, c.above_5pct);
  EXPECT_EQ(c.above_1pct, 2);
}

TEST(OverlapWatch, StabilityKeysAreCheckedAndDefaulted) {
  const SceneConfig defaults = config_from(Json::object());
  EXPECT_DOUBLE_EQ(defaults.stability.overlap_warning, 0.05);
  EXPECT_DOUBLE_EQ(defaults.stability.overlap_abort, 0.25);
  try {
    config_from(Json{{"stability", {{"overlap_warning", 0.3}, {"overlap_abort", 0.2}}}});
    FAIL() << "abort level below the warning level accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dem/stability/overlap_abort"), std::string::npos) << e.what();
  }
  EXPECT_THROW(config_from(Json{{"stability", {{"overlap_warnin", 0.1}}}}), InputError);
}

}  // namespace
}  // namespace granseg::dem
