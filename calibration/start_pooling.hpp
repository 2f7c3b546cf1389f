#pragma once
// One segregation law for several starts of one mixture (the same scene run from a mixed and from
// an inverse start, say). Each start's own calibration picks its own law with its own values, and
// on the steady ladder they differ (bench/steady/results): the law a user is given must not depend
// on where the DEM run happened to start. Pooling fits every candidate law to all starts at once
// (the joint fit across mixtures of joint_fit.hpp with every start at the same R: one S, the
// other parameters shared; each start keeps its own kinematics, diffusion and first profile as
// its own inverse fit has them), and picks the law of smallest pooled AIC among the identifiable
// pooled fits (as each start's own selection does).
//
// What it says about the starts, per law:
//  - delta_aic = AIC(one law for all starts) - AIC(one fit per start), both over the same
//    residuals (n ln(RSS/n) + 2p). Below 0: one set of values explains every start as well as one
//    set each; above it, the starts want different values. The errors behind AIC take C_L(z, t)
//    as independent, which it is not (joint_fit.cpp), so small positive values are not decisive;
//  - the parameters' differences between the first two starts in combined standard errors;
//  - the leave-one-start-out RMS: each start's fit window predicted with the values fitted on the
//    others, against its own fit's RMS. A ratio near 1 is a law that transfers between starts.
// The verdict (StartPooling::agree) is that every start's own calibration prefers the pooled law
// and that its delta_aic is not positive; the tool reports it either way.
#include "calibration/joint_fit.hpp"
#include "calibration/study_joint.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

struct PooledLaw {
  std::string law;
  std::string skipped;                    // why this law was not pooled (empty: it was)
  JointFit joint;                         // S_per_R over the starts: one S at their common R
  std::vector<double> own_rms;            // each start's own inverse fit, C_L RMS over its window
  std::vector<double> held_out_rms;       // each start predicted from the others (NaN: not predicted)
  double separate_aic = 0.0;              // one fit per start, over the joint fit's residuals
  double delta_aic = 0.0;                 // joint AIC - separate_aic
  std::vector<double> difference_errors;  // |a - b| / sqrt(e_a^2 + e_b^2), first two starts, per parameter
  bool pooled() const { return skipped.empty(); }
};

struct StartPooling {
  std::vector<std::string> starts;         // names, in order
  std::vector<std::string> own_preferred;  // each start's own preferred law
  std::vector<PooledLaw> laws;             // every candidate law all starts hold
  std::string preferred;                   // the identifiable pooled law of smallest joint AIC
  bool agree = false;                      // see above
  std::string verdict;                     // one sentence for the report and the command line
  const PooledLaw& preferred_law() const;
  // {"starts", "own_preferred", "preferred", "agree", "verdict", "laws": {law: {...}}}; no NaN.
  Json to_json() const;
};

// The starts' stored resolved cases must be one scene: the same case but for the keys
// case_without_realisation_keys drops (bed_ensemble.hpp), /dem/mixture/start, and the run length
// and outputs (/dem/run, /dem/output: each start is calibrated on its own fit window). InputError
// naming both files and the first JSON pointer at which they differ.
void require_starts_of_one_case(const std::vector<std::string>& paths, const std::vector<Json>& resolved);

// Pools every law that each start's calibration holds as a candidate. InputError for fewer than
// two starts or starts of different mixtures (R, M or geometry); RunError when no law can be
// pooled (every pooled fit failed or was not usable), with each law's reason.
StartPooling pool_starts(const std::vector<CalibratedMixture>& starts, const JointFitSettings& settings = {});

// The first start's calibration with the pooled laws in place of its own: every candidate that
// was pooled carries the joint fit (its first parameter renamed from "S(R=...)" to the law's own)
// and runs with the joint values; candidates that were not pooled are left out; the preferred law
// is the pooled one. Its kinematics and diffusion stay the first start's (the steady state is the
// same for every start, and the first is the mixed start a user is told to calibrate on).
Calibration pooled_calibration(const StartPooling& pooling, const Calibration& first);

}  // namespace granseg::calibration
