#pragma once
// The bed data of an ensemble: several DEM realisations of one case (different seeds), averaged
// record by record. One realisation is a noisy target (two seeds of the default case differ in
// their held-out change of C_L by as much as the change itself), so a modeller calibrates and
// compares against the ensemble mean.
//
// What the mean is:
//  - the members must be the same case but for the seed: their stored resolved cases agree once
//    the keys that cannot change the particles' motion are removed (case_without_realisation_keys);
//  - their profile times agree record by record (relative 1e-9); a longer run is cut to the common
//    records (one line on `log`, when given: the commands pass std::cerr);
//  - every [times][z] field is the mean over members on the FIRST member's z grid (continuum
//    coordinates): the other members' bed edges differ by a fraction of a bin, so their rows are
//    interpolated (interpolate_clamped, common/linear_interpolation.hpp) onto it. z_offset and H
//    are the first member's too;
//  - member_c keeps every member's own C_L on that grid, for the scatter of the comparison's scores
//    over realisations (add_realisation_spread, calibration/realisation_spread.hpp);
//  - the diffusion comes from the members' displacement sums added before D is formed (the same
//    var(dz) fit as one file, on all displacements), so it is the profile one longer run would
//    give, not an average of noisy per-run fits. The DEM fits its displacement bins to each run's
//    settled height, so realisations' bins differ slightly in spacing and count: a member's sums
//    are split among the first member's bins by the overlap of the bin intervals (bin to bin when
//    the grids agree).
#include "calibration/dem_profiles.hpp"
#include "common/json_input.hpp"

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace granseg::calibration {

// The stored resolved case reduced to what makes the DEM data: "schema" and the "dem" block
// without its thread count ("threads"), output paths ("output/checkpoint/path",
// "output/lammps_dump/path") and progress printing ("output/progress"). The seed, the name and
// the other blocks (report, calibration, continuum) do not move a particle.
Json case_without_realisation_keys(const Json& resolved);

// Stored cases that must be one scene, once each is reduced to the keys that must agree
// (case_without_realisation_keys, or less): InputError at the first file whose reduced case
// differs from the first file's, "<paths[m]>: /parameters/case<pointer> = <its value>, but
// <paths[0]> has <that value>: <rule>", with `hint` added when it names a pointer (the first
// difference's pointer in, a parenthesis or nothing out).
void require_same_reduced_case(const std::vector<std::string>& paths, const std::vector<Json>& reduced,
                               const std::string& rule,
                               const std::function<std::string(const std::string&)>& hint = nullptr);

// One path: exactly load_bed_data(path, ...). Two or more: the ensemble mean described above,
// with `source` the paths joined by ", ", `data_hash` a hash over the members' data hashes in
// order (and the records used), `seeds` the members' seeds. InputError (naming both files) for
// members of different cases (with the first differing JSON pointer), times that disagree,
// fewer than 3 common records, displacement lags that differ or bin spacings 25 % apart.
BedData load_bed_ensemble(const std::vector<std::string>& paths, const BedScene& scene, double bed_threshold,
                          double fit_fraction, std::ostream* log = nullptr);

}  // namespace granseg::calibration
