#pragma once
// Self-diffusion from particle trajectories. D(z) comes from the vertical mean-square
// displacement over several lag windows, binned by the particle's height at the start of the
// window. The segregation drift is removed by taking the variance of the displacements per bin,
// lag and species (the mean displacement is the drift), then fitting var = 2 D tau + b over the
// lags (b absorbs the short-time ballistic offset). The laws D = A gdot dbar^2 and
// D = B dbar sqrt(T), each also with the composition factor (1 - beta c), are then fitted to
// D(z), each with its standard error and R^2.
#include "calibration/least_squares.hpp"
#include "dem/frame.hpp"

#include <span>
#include <string>
#include <vector>

namespace granseg::calibration {

struct DiffusionSettings {
  double z_lo = 0.0;
  double z_hi = 1.0;
  std::size_t bins = 10;
  std::vector<std::size_t> lags{1, 2, 3, 4};  // in frames; at least 3 with the intercept
  bool intercept = true;
  std::size_t min_samples = 30;  // per bin and lag, else the bin is not identifiable
  std::size_t max_origins = 0;   // window starts used per lag (0 = all)
  // true: each species' displacements about their own mean (the drift); false: the raw mean
  // square, which exceeds 2 D tau by (v tau)^2 where the species drift (for tests and checks).
  bool remove_drift = true;
};

struct DiffusionProfile {
  std::vector<double> z;        // bin centres
  std::vector<FitResult> fits;  // per bin: D (and b)
  std::vector<double> D;        // per bin (0 where not identifiable)
  std::vector<double> D_error;
  std::vector<double> drift_L;  // mean vertical velocity of large / small over the windows
  std::vector<double> drift_S;
  std::vector<bool> identifiable;
  std::vector<std::size_t> samples;  // displacements used per bin (all lags)
};

// InputError "<what>: frame k (t = ...) holds other particles than frame 0" or "<what>: frame
// times must increase (frame k)": every reader of a frame series needs the same particles in the
// same order at increasing times.
void check_frame_series(std::span<const dem::Frame> frames, const std::string& what);

// Frames must hold the same particles in the same order (as the readers deliver them).
// InputError for fewer than 2 frames, mismatched frames, or bad settings.
DiffusionProfile measure_diffusion(const std::vector<dem::Frame>& frames, const DiffusionSettings& settings);

// One fit per diffusion term of the continuum's table, named as the term is, with its
// parameters in the term's order (so a closure file can carry any of them).
struct DiffusionLawFits {
  FitResult shear_rate;               // D = A gdot dbar^2
  FitResult temperature;              // D = B dbar sqrt(T)
  FitResult shear_rate_composition;   // D = A gdot dbar^2 (1 - beta c)
  FitResult temperature_composition;  // D = B dbar sqrt(T) (1 - beta c)
  std::string preferred;              // the term with the smallest corrected AIC; empty when none is identifiable

  // The fits with their term names, in the table's order.
  std::vector<std::pair<std::string, const FitResult*>> all() const;
  // RunError for a name that is not a diffusion term.
  const FitResult& of(const std::string& law) const;
  // {"diffusion_<name>": fit} for every law, as a closure file's "fits" block holds them.
  nlohmann::json to_json() const;
};

// AIC + 2k(k+1)/(n-k-1), the small-sample AIC (infinite when n <= k + 1).
double corrected_aic(const FitResult& fit);

// gdot, T, dbar and the large-grain fraction c at the profile's bin centres (T may be empty: no
// temperature law). Every law is fitted; the composition laws compete for `preferred` only with
// `with_composition`.
DiffusionLawFits fit_diffusion_laws(const DiffusionProfile& profile, const std::vector<double>& gdot,
                                    const std::vector<double>& T, const std::vector<double>& dbar,
                                    const std::vector<double>& c, bool with_composition = true);

}  // namespace granseg::calibration
