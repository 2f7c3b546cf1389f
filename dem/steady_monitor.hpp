#pragma once
// The run's own judgement of its steady state, kept while it shears: every scalar SI sample and
// every profile record, so that `run/until_steady` can stop the run once it is steady and the
// output carries the steady window and the steady-averaged profiles (/steady, below).
//
// The judgement is common/steady_state.hpp's: MSER-5 window on SI(dx) (the particle SI of the
// scalars, sampled more often than the profiles), the trend of the window's batch means, and the
// agreement of the window's halves' C_L profiles. The steady profiles are the window's records'
// means per bin with batch-mean standard errors, for every profile field the run writes.
//
//   /steady/{steady, window_start, window_end, SI, SI_error, trend, trend_error, profile_chi2,
//            dx95, dx95_error (when found), checked_at}                      (x in shear displacement)
//   /steady/profiles/z, /steady/profiles/<field>/{mean, standard_error}    (when the window holds enough records)
// calibrate and compare start their own window where /steady/window_start says (dem_profiles).
#include "common/steady_state.hpp"
#include "dem/coarse_grain.hpp"

#include <string>
#include <vector>

namespace granseg::dem {

class DemOutputWriter;

class SteadyMonitor {
 public:
  explicit SteadyMonitor(double wall_velocity, SteadySettings settings = {});

  void add_si(double time, double si);
  void add_profile(double time, const CgProfile& profile);
  // The SI and profile records a resumed run's writer restored (the run so far), before the run
  // adds its own.
  void restore(const DemOutputWriter& writer);

  SteadyAssessment assess() const;
  // The assessment and the steady profiles under /steady of the writer's file.
  void write(DemOutputWriter& writer) const;

 private:
  double U_;
  SteadySettings settings_;
  std::vector<double> si_x_, si_;
  std::vector<double> profile_x_;
  std::vector<double> z_;
  CgFieldSet fields_;
  std::vector<std::vector<double>> values_;  // per field [records][bins]; c first
};

}  // namespace granseg::dem
