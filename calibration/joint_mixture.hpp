#pragma once
// One mixture's share of the joint fit across mixtures (joint_fit.hpp): what its own inverse fit
// uses (inverse_fit.hpp: the continuum base case with its fitted kinematics and diffusion, the
// DEM's C_L(z, t) and the fit window), plus what the joint laws read (R and the composition) and
// what must agree for mixtures to be pooled (the law and the scene geometry). The pooling checks
// are here so that the study refuses a set of mixtures before any fit runs.
#include "calibration/bed_calibration.hpp"
#include "calibration/inverse_fit.hpp"
#include "continuum/case.hpp"
#include "dem/scene_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace granseg::calibration {

// The scene quantities that make two mixtures the same experiment apart from R and M: the cell
// (periodic length, width), the shear (bottom wall speed), the load (the total flowing mass sets
// the lid's load and so the pressure) and the wall roughness (its sphere diameter).
struct MixtureGeometry {
  double length_x = 20.0;
  double width = 11.25;
  double wall_velocity = 2.0;
  double total_mass = 6000.0;
  double wall_sphere_diameter = 1.0;
};
MixtureGeometry mixture_geometry(const dem::SceneConfig& scene);
// The first quantity in which a and b differ by more than 1e-9 relative, as "width 11.25 vs 12";
// empty when they agree.
std::string geometry_difference(const MixtureGeometry& a, const MixtureGeometry& b);

// Whether two size or mass ratios are the same mixture's (1e-9 relative: ratios read from case
// files, never computed).
bool same_ratio(double a, double b);

struct JointMixture {
  std::string name;               // names the mixture in messages and outputs (e.g. the case file)
  std::string law;                // the segregation law of its calibration (segregation_laws.hpp)
  double R = 0.0;                 // d_L / d_S
  double mass_ratio = 0.0;        // composition M = M_L / M_S
  MixtureGeometry geometry;       //
  continuum::ContinuumCase base;  // kinematics and diffusion; the law's terms are replaced
  ObservedProfiles observed;      // the DEM's C_L(z, t), continuum coordinates
  std::size_t fit_records = 0;    // records [0, fit_records) form the fit window (0 = all)
  // The law's values from the mixture's own inverse fit: the joint fit's start (law_start when
  // unset).
  std::optional<std::vector<double>> start;
  std::size_t window_records() const { return fit_records == 0 ? observed.records() : fit_records; }
};

// A mixture from its calibration: the candidate `law` of `cal` (its case is the base, its fitted
// values the start), the bed's C_L and the fit window. InputError when `cal` has no such candidate.
JointMixture joint_mixture(const std::string& name, const std::string& law, const BedData& bed, const Calibration& cal,
                           const dem::SceneConfig& scene);

// The pooling checks, one InputError "joint fit: mixture '<name>': <reason>" for the first
// mixture that fails: fewer than 2 mixtures; an empty name or a name given twice; a law unknown
// or other than the first mixture's; R not above 1 or M not positive; observed data that
// check_observed refuses or a fit window outside them; a geometry other than the first mixture's;
// a start of the wrong length.
void check_poolable(const std::vector<JointMixture>& mixtures);

}  // namespace granseg::calibration
