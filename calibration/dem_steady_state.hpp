#pragma once
// The DEM's steady state, seen on the bed: where it starts, and the steady-averaged depth
// profiles with standard errors that respect the records' autocorrelation.
//
// The series judged is SI(dx) of the bed's own C_L records (dx = U t, SI = 2 (COM_L - COM_S) / H
// of the binned profile), so a granseg file and LAMMPS dumps of the same scene are judged alike
// and the SI compared with the continuum's is the same quantity. The window, its tests and dx_95
// are common/steady_state.hpp's. Every field's steady profile is the mean over the window's
// records with the batch-mean standard error of each bin.
//
// Realisations (combine_steady_states): each member is judged on its own series; the combined
// profile is the members' mean (on the first member's bins, others interpolated), and its error
// is the scatter over realisations, sd / sqrt(N), for 3 or more members. With 2 the batch-mean
// errors are combined instead, sqrt(sum se^2) / N (an sd of 2 values is no error estimate).
// The combination is steady only when every member is.
#include "calibration/dem_profiles.hpp"
#include "common/steady_state.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

struct SteadyField {
  std::string name;  // c, vx, shear_rate, T, phi, p, I
  std::vector<double> mean, standard_error;
};

struct DemSteadyState {
  SteadyAssessment assessment;  // of SI(dx); x in shear displacement (d)
  std::vector<double> dx, SI;   // the series judged, one value per record
  double H = 0.0;
  std::vector<double> z;  // bed bin centres (continuum coordinates)
  std::vector<SteadyField> fields;
  std::size_t realisations = 1;
  std::string errors = "batch_means";  // or "realisations"
  std::vector<bool> member_steady;     // per realisation (one entry for one file)
  std::string verdict;                 // whose judgement the assessment is

  const SteadyField& field(const std::string& name) const;  // InputError for an unknown name
  double SI_steady() const { return assessment.value; }
};

// SI of one record of the bed (the profile's formula, equal bins).
double bed_segregation_index(const BedData& bed, std::size_t record);

// The steady state of one bed (a single DEM file or its LAMMPS dumps).
DemSteadyState dem_steady_state(const BedData& bed, const SteadySettings& settings = {});

// A granseg DEM file's own steady window start (/steady/window_start, in shear displacement;
// dem/steady_monitor.hpp), NaN when the file has none.
double stored_steady_window_start(const std::string& dem_path);
// One DEM file. Where the file holds the run's own verdict (/steady), that verdict, its window,
// SI and dx_95 are taken over (one verdict per run: the DEM judged its particle SI, sampled more
// often than the profiles) and the bed's profiles are averaged over that window; otherwise the
// bed's own records are judged.
DemSteadyState dem_file_steady_state(const std::string& dem_path, const BedScene& scene, double bed_threshold);

// Members judged one by one and combined as described above. InputError for no member.
DemSteadyState combine_steady_states(const std::vector<DemSteadyState>& members);

}  // namespace granseg::calibration
