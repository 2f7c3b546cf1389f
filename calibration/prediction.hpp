#pragma once
// A candidate closure run forward against the DEM: the continuum case started from the DEM's
// C_L at one record and recorded at the DEM's later output times, so that forecast and DEM are
// compared record by record on the continuum cells.
#include "calibration/dem_profiles.hpp"
#include "continuum/case.hpp"
#include "continuum/solver.hpp"

#include <limits>
#include <string>

namespace granseg::calibration {

// A candidate closure ready to predict: its runnable continuum case (kinematics, diffusion and its
// segregation law's terms with their values; initial profile and time span are set by predict()).
struct PredictionCandidate {
  std::string name;
  continuum::ContinuumCase spec;
  double aic = std::numeric_limits<double>::quiet_NaN();  // on the fit window (NaN: unknown)
};

// Runs `spec` from the DEM profile at record `from` and records the DEM's later output times up
// to record `to`.
continuum::ContinuumResult predict(const continuum::ContinuumCase& spec, const BedData& bed, std::size_t from,
                                   std::size_t to);

}  // namespace granseg::calibration
