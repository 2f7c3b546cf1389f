// Sweeps (grid and list, deterministic for any thread count, bad values named by pointer) and
// the HDF5 outputs of runs and sweeps (layout, no NaN, nothing left behind on failure).
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "continuum/output.hpp"
#include "continuum/sweep.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace granseg::continuum {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_continuum_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

SweepSpec steady_sweep() {
  SweepSpec spec;
  spec.base_case = testing::anchor_document(100);
  spec.base_case["continuum"]["mode"] = "steady";
  spec.parameters = {{"/continuum/segregation/0/S", {0.05, 0.1, 0.2}}, {"/continuum/c_mean", {0.3, 0.5}}};
  return spec;
}

TEST(Sweep, GridIsTheCartesianProductWithTheFirstParameterSlowest) {
  const auto points = sweep_points(steady_sweep());
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0], (std::vector<double>{0.05, 0.3}));
  EXPECT_EQ(points[1], (std::vector<double>{0.05, 0.5}));
  EXPECT_EQ(points[5], (std::vector<double>{0.2, 0.5}));
  SweepSpec list = steady_sweep();
  list.combine = SweepSpec::Combine::list;
  EXPECT_THROW(sweep_points(list), InputError);
  list.parameters[1].values.push_back(0.7);
  EXPECT_EQ(sweep_points(list).size(), 3u);
}

TEST(Sweep, SteadyPointsMatchSingleRunsAndAreThreadCountIndependent) {
  SweepSpec spec = steady_sweep();
  spec.keep_profiles = true;
  spec.threads = 1;
  const SweepResult one = run_sweep(spec);
  spec.threads = 2;
  const SweepResult two = run_sweep(spec);
  EXPECT_EQ(one.final_SI, two.final_SI);
  EXPECT_EQ(one.profiles, two.profiles);
  EXPECT_TRUE(one.steady);
  ContinuumCase single = testing::anchor_case(100);
  single.mode = ContinuumCase::Mode::steady;
  single.segregation[0].parameters = {0.2};
  single.c_mean = 0.3;
  EXPECT_EQ(one.final_SI[4], solve(single).SI.back());
  // Stronger segregation, larger SI.
  EXPECT_LT(one.final_SI[0], one.final_SI[4]);
}

TEST(Sweep, TransientPointsGiveTheTimeTo95Percent) {
  SweepSpec spec;
  spec.base_case = testing::anchor_document(50);
  spec.base_case["continuum"]["time"]["t_end"] = 1e6;
  spec.base_case["continuum"]["time"]["first"] = 1e-1;
  spec.base_case["continuum"]["solver"]["rtol"] = 1e-6;
  spec.parameters = {{"/continuum/segregation/0/S", {0.1, 0.3}}};
  const SweepResult r = run_sweep(spec);
  ASSERT_EQ(r.points(), 2u);
  EXPECT_FALSE(r.steady);
  EXPECT_GT(r.t95[0], 0.0);
  EXPECT_LT(r.t95[1], r.t95[0]);  // faster segregation reaches 95 % sooner
  EXPECT_GT(r.steps[0], 0);
}

TEST(Sweep, BadValueNamesThePointAndThePointer) {
  SweepSpec spec = steady_sweep();
  spec.parameters[0].values = {0.1, -0.5};
  try {
    run_sweep(spec);
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("sweep point 2"), std::string::npos) << message;
    EXPECT_NE(message.find("/continuum/segregation/0/S"), std::string::npos) << message;
    EXPECT_NE(message.find("-0.5"), std::string::npos) << message;
  }
  spec = steady_sweep();
  spec.parameters[0].pointer = "/continuum/segregation/0/term";
  EXPECT_THROW(run_sweep(spec), InputError);
  spec.parameters[0].pointer = "/continuum/nothing";
  EXPECT_THROW(run_sweep(spec), InputError);
}

TEST(Sweep, TimeTo95PercentInterpolatesBetweenRecords) {
  EXPECT_DOUBLE_EQ(time_to_95_percent({0, 1, 2}, {0, 0.5, 1.0}), 1.9);
  EXPECT_DOUBLE_EQ(time_to_95_percent({0, 1, 2}, {-1, -1, -1}), 0.0);
  EXPECT_DOUBLE_EQ(time_to_95_percent({0, 10}, {1.0, 0.0}), 9.5);
}

TEST(Output, RunFileHasTheLayoutAndTheResolvedCase) {
  CaseDocument doc = CaseDocument::from_json(testing::anchor_document(60), "test");
  ContinuumCase spec = parse_continuum_case(doc.block("continuum"));
  spec.time.t_end = 1e4;
  spec.time.outputs = output_times(1e4, 5, true, 1.0);
  const ContinuumResult r = solve(spec);
  const fs::path path = scratch("run.h5");
  write_continuum_output(path.string(), r, doc.resolved(), doc.seed());
  H5File file = H5File::open_read(path.string());
  EXPECT_EQ(file.dims("/observables/profiles/c/value"), (std::vector<std::size_t>{6, 60}));
  EXPECT_EQ(file.read_doubles("/observables/profiles/z"), r.z);
  EXPECT_EQ(file.read_doubles("/observables/scalars/SI/value"), r.SI);
  EXPECT_EQ(file.read_doubles("/observables/scalars/COM_L/time"), r.times);
  EXPECT_TRUE(file.exists("/observables/scalars/COM_S/value"));
  EXPECT_TRUE(file.exists("/provenance/json"));
  EXPECT_TRUE(file.exists("/h5md"));
  const auto stored = nlohmann::json::parse(file.read_string("/parameters/case"));
  EXPECT_EQ(stored["continuum"]["segregation"][0]["S"], 0.1);
  EXPECT_EQ(stored["continuum"]["solver"]["max_steps"], 200000);
}

TEST(Output, NonFiniteResultIsRefusedAndLeavesNoFile) {
  ContinuumResult r = solve([] {
    ContinuumCase spec = testing::anchor_case(20);
    spec.mode = ContinuumCase::Mode::steady;
    return spec;
  }());
  r.profiles[3] = std::nan("");
  const fs::path path = scratch("nan.h5");
  EXPECT_THROW(write_continuum_output(path.string(), r, nlohmann::json::object(), 1), RunError);
  EXPECT_FALSE(fs::exists(path));
  for (const auto& entry : fs::directory_iterator(path.parent_path())) {
    EXPECT_EQ(entry.path().filename().string().find(".nan.h5"), std::string::npos) << entry.path();
  }
}

TEST(Output, SweepFileHoldsOneTable) {
  SweepSpec spec = steady_sweep();
  spec.keep_profiles = true;
  const SweepResult r = run_sweep(spec);
  const fs::path path = scratch("sweep.h5");
  write_sweep_output(path.string(), r, 1);
  H5File file = H5File::open_read(path.string());
  EXPECT_EQ(file.dims("/sweep/parameters/values"), (std::vector<std::size_t>{6, 2}));
  EXPECT_EQ(file.read_doubles("/sweep/final_SI"), r.final_SI);
  EXPECT_EQ(file.dims("/sweep/profiles/value"), (std::vector<std::size_t>{6, 100}));
  EXPECT_EQ(file.read_string("/sweep/parameters/names"), "/continuum/segregation/0/S\n/continuum/c_mean");
}

}  // namespace
}  // namespace granseg::continuum
