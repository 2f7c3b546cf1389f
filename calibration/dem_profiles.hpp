#pragma once
// A granseg DEM output seen from the continuum: the coarse-grained profiles cut to the bed (where
// grains are) and shifted so that z = 0 is the bottom of the bed, plus the vertical diffusivity
// measured from the displacement sums the DEM stores (calibration::measure_diffusion needs
// particle frames; the DEM keeps the sums instead, binned and lagged the same way).
//
// The bed: where the run-averaged solid fraction exceeds `bed_threshold` times its peak, the
// edges interpolated between bin centres. Every problem with the file (not HDF5, not a granseg
// DEM output, no profiles, too few records, no bed, shapes that disagree, non-finite values) is an
// InputError naming the file and the dataset.
#include "calibration/diffusion_fit.hpp"
#include "common/json_input.hpp"
#include "dem/scene_config.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace granseg::calibration {

// Whether the file carries the HDF5 signature (at offset 0 or after a user block of 512, 1024,
// 2048, ... bytes), whatever its name. false for a missing or unreadable file.
bool is_hdf5_file(const std::string& path);

// The resolved case a granseg DEM output stores, with its scene parsed (R, U, box come from it).
struct StoredDemCase {
  Json resolved;
  dem::SceneConfig scene;
  std::uint64_t seed = 0;
  std::string case_hash;
};
// InputError "<path>: ..." for a file that is not a granseg output or whose stored dem block
// does not parse.
StoredDemCase read_stored_dem_case(const std::string& dem_path);

// Where the solid-fraction profile f(z) first (from the bottom) or last (from_top) reaches
// `level`, interpolated between bin centres: an edge of the bed. InputError "<what> never
// reaches ..." when it does not (`what` names the profile, e.g. "<file>: /observables/profiles/phi").
double bed_edge(const std::string& what, const std::vector<double>& z, const std::vector<double>& f, double level,
                bool from_top);

// What the bed needs to know of the scene.
struct BedScene {
  double R = 1.5;  // d_L / d_S
  double d_S = 1.0;
  double U = 2.0;  // bottom wall speed
};
BedScene bed_scene(const dem::SceneConfig& scene);

struct BedData {
  std::string source;     // the DEM file (an ensemble: the files, joined by ", ")
  double z_offset = 0.0;  // continuum z = DEM z - z_offset
  double H = 0.0;
  double R = 1.5, d_S = 1.0, U = 2.0;
  std::vector<double> times;  // DEM profile times of the shearing phase
  std::vector<double> z;      // DEM bin centres inside the bed, continuum coordinates
  // [times][z] row-major
  std::vector<double> c, phi, vx, shear_rate, T, p, I, omega_L, omega_S;
  // Vertical diffusion from the displacement sums of the fit window, per DEM displacement bin
  // (continuum z); empty when the file holds no displacement sums written by the fit window's end.
  DiffusionProfile diffusion;
  std::string data_hash;  // of the profile data used
  // The seeds of the realisations averaged, in order, when the data is an ensemble mean of two or
  // more DEM files (bed_ensemble.hpp); empty for one file (its stored case holds its seed).
  std::vector<std::uint64_t> seeds;
  // Each realisation's own C_L [times][z] on this z grid, in the order of `seeds` (empty for one
  // file): the comparison's scores get their scatter over realisations from them (jackknife,
  // add_realisation_spread in calibration/realisation_spread.hpp).
  std::vector<std::vector<double>> member_c;
  std::size_t records() const { return times.size(); }
  std::size_t bins() const { return z.size(); }
};

// The displacement sums a DEM file stores, added over the records written by `fit_end_time`
// (DEM coordinates, [species][lag][z] with species 0 = small, 1 = large). Kept apart from the fit
// so that realisations of one case can add their sums before D is formed (bed_ensemble.hpp).
// The file's view of dem::DisplacementSums (bin centres and lag times, as written, instead of the
// tracker's grid and lags in samples), summed over records.
struct StoredDisplacementSums {
  std::vector<double> z;  // displacement bin centres, DEM coordinates
  std::vector<double> lag_time;
  std::vector<double> count, sum_dz, sum_dz2;
  std::size_t records = 0;  // sum records added; 0: none (no sums, or none by fit_end_time)
  bool empty() const { return records == 0; }
};
StoredDisplacementSums read_displacement_sums(const std::string& dem_path, double fit_end_time);
// D per bin from var(dz) = 2 D tau + b over the lags (the DEM bins shifted by -z_offset); an
// empty profile for empty sums.
DiffusionProfile diffusion_from_sums(const StoredDisplacementSums& sums, double z_offset);

// Everything of load_bed_data but the diffusion (left empty): for an ensemble, which pools the
// members' displacement sums over the common fit window instead (bed_ensemble.hpp).
BedData load_bed_profiles(const std::string& dem_path, const BedScene& scene, double bed_threshold);

// `fit_fraction`: the diffusion uses the displacement sums up to the end of the fit window (the
// first fit_fraction of the profile time span), as the other fits do.
BedData load_bed_data(const std::string& dem_path, const BedScene& scene, double bed_threshold, double fit_fraction);

// Time average of field rows [first, last) of a [records][bins] array.
std::vector<double> time_average(const std::vector<double>& field, std::size_t bins, std::size_t first,
                                 std::size_t last);

// The DEM's C_L at record k at the given heights (continuum coordinates), clamped to [0, 1].
std::vector<double> bed_profile_on_cells(const BedData& bed, std::size_t record, const std::vector<double>& centres);

}  // namespace granseg::calibration
