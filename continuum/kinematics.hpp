#pragma once
// The kinematic inputs gdot(z), T(z), p(z), phi(z) evaluated at given heights: analytic forms or
// tables interpolated with GSL Steffen splines (monotone between nodes, so no overshoot to
// negative shear rates). Only the fields in `needs` are evaluated; a table must cover [0, H].
#include "continuum/case.hpp"
#include "continuum/closures.hpp"
#include "continuum/terms.hpp"

#include <vector>

namespace granseg::continuum {

// InputError (naming /continuum/kinematics/...) when a needed field is missing, a table does
// not cover [0, H] or holds out-of-range values.
std::vector<PointKinematics> evaluate_kinematics(const ContinuumCase& spec, const FieldNeeds& needs,
                                                 const std::vector<double>& z);

}  // namespace granseg::continuum
