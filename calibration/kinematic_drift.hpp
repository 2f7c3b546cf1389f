#pragma once
// How far the DEM's kinematics move between the fit window and the held-out records: per field,
// the RMS over the bed bins of (held-out mean - fit-window mean), over the RMS of the fit-window
// mean (records 1 .. fit_records - 1 against fit_records .. end; record 0 is the start of
// shearing). The closures' kinematic inputs are fit-window means, so no forecast follows such a
// drift: in the confined cell the bed compacts and its creep slows while it is sheared.
#include "calibration/dem_profiles.hpp"

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace granseg::calibration {

// The drift of each field; NaN for a field the data do not hold.
struct KinematicDrift {
  double shear_rate = std::numeric_limits<double>::quiet_NaN();
  double velocity = std::numeric_limits<double>::quiet_NaN();
  double temperature = std::numeric_limits<double>::quiet_NaN();
  double solid_fraction = std::numeric_limits<double>::quiet_NaN();
};
KinematicDrift kinematic_drift(const BedData& bed, std::size_t fit_records);
// The drifts by the names they carry in comparison.h5 and summary.json.
std::vector<std::pair<const char*, double>> drift_entries(const KinematicDrift& drift);
// The known drifts as one line for people, "shear_rate 0.122, velocity 0.0628, ..." (3 digits);
// empty when none is known.
std::string describe_drift(const KinematicDrift& drift);

}  // namespace granseg::calibration
