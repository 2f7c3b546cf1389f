#pragma once
// The joint fit across mixtures: ONE segregation law fitted to the C_L(z, t) of several mixtures
// at once (each as its own inverse fit sees it: the continuum from the mixture's first DEM profile
// with its own kinematics and diffusion, joint_mixture.hpp), with the law's velocity scale (its
// first parameter, S or S_T) a function of R and of the composition, and its other parameters
// (kappa, alpha, ...) shared by every mixture. The models:
//   s_ln_R    S = s ln R                      (one s for every mixture; Schlick et al. 2015)
//   S_per_R   S = S_R, one value per R        (no form assumed in R; the composition does not enter)
//   s_ln_R_M  S = s ln R M^b                  (s ln R, with a power of the mass ratio M = M_L/M_S)
// Each model is one least-squares fit of every mixture's fit-window residuals together
// (Levenberg-Marquardt with central differences of whole runs; the parameters in ln or logit as
// in inverse_fit.hpp, errors by the delta method), so the AICs of the models are comparable (same
// residuals, different parameter counts). The held-out score leaves one mixture out, refits the
// model on the rest (from the full fit's values) and predicts the mixture left out over its fit
// window from its own first profile; a model that cannot predict it (S_per_R with no other mixture
// at its R) says so instead of scoring it. Transfer (transfer_joint) is the same with a group held
// out: fitted on some mixtures (the three at R = 1.5), it predicts the others (the three at R = 2).
#include "calibration/joint_mixture.hpp"
#include "calibration/least_squares.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

enum class JointModel { s_ln_R, S_per_R, s_ln_R_M };
const std::vector<JointModel>& joint_models();
const char* joint_model_name(JointModel model);
const char* joint_model_formula(JointModel model);

struct JointFitSettings {
  NonlinearOptions solver;  // Levenberg-Marquardt settings (max_iterations, tolerances)
  bool held_out = true;     // the leave-one-mixture-out scores
};

struct HeldOutMixture {
  std::string mixture;
  bool predicted = false;
  std::string reason;          // why it was not predicted (predicted false)
  std::vector<double> values;  // the law's values it was predicted with (from the other mixtures)
  double rms = 0.0;            // C_L RMS over its fit window (records 1..)
};

struct JointFit {
  JointModel model = JointModel::s_ln_R;
  std::string law;
  FitResult fit;  // the model's parameters, natural variables
  std::vector<std::string> mixtures;
  std::vector<std::vector<double>> mixture_values;  // the law's values per mixture at the fit
  std::vector<double> mixture_rms;                  // C_L RMS over each mixture's fit window
  double rms = 0.0;                                 // over every residual of the fit (NaN: no fit)
  double delta_aic = 0.0;                           // AIC minus the best identifiable model's
  std::vector<HeldOutMixture> held_out;             // empty when not asked for
  std::size_t held_out_count = 0;                   // mixtures predicted
  double held_out_rms = 0.0;                        // sqrt(mean rms^2) over those (0 when none)
  // {"model", "formula", "law", "fit" (FitResult::to_json), "rms", "delta_aic", "mixtures": [...],
  //  "held_out": {...}} (docs/study.md); no NaN.
  Json to_json() const;
};

// Transfer: the model fitted on the `train` mixtures alone predicts each `test` mixture over its
// fit window (the R = 1.5 -> R = 2 and back). S_per_R cannot predict an R it was not
// trained on and says so per mixture.
struct JointTransfer {
  JointModel model = JointModel::s_ln_R;
  std::string law;
  FitResult fit;  // on the training mixtures (empty when no test mixture can be predicted)
  std::vector<std::string> train;
  std::vector<HeldOutMixture> predictions;  // one per test mixture, in order
  std::size_t count = 0;                    // mixtures predicted
  double rms = 0.0;                         // sqrt(mean rms^2) over those (0 when none)
  // {"model", "formula", "law", "train", "count", "rms", "mixtures" [, "fit"]}; no NaN.
  Json to_json() const;
};

// Whether a joint fit's values can be scored (held out, transferred, compared by AIC): identifiable,
// or stopped short of the optimum with finite values and errors (joint_fit.cpp says why).
bool joint_fit_usable(const FitResult& fit);

// One model; check_poolable first (InputError naming the mixture).
JointFit fit_joint(const std::vector<JointMixture>& mixtures, JointModel model, const JointFitSettings& settings = {});
// Every model of joint_models(), with delta AIC.
std::vector<JointFit> fit_joint_models(const std::vector<JointMixture>& mixtures,
                                       const JointFitSettings& settings = {});
// check_poolable on train and test together; InputError when either is empty.
JointTransfer transfer_joint(const std::vector<JointMixture>& train, const std::vector<JointMixture>& test,
                             JointModel model, const JointFitSettings& settings = {});

}  // namespace granseg::calibration
