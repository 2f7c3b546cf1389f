#pragma once
// The diffusivity the calibration falls back on when the DEM's displacement sums give no usable
// MSD fit: the default of A in the continuum's shear-rate diffusion term (continuum/terms.cpp,
// the published value of Utter & Behringer 2004), so the calibration, the closure file and the
// report all state the number the continuum itself would take.
#include <string>

namespace granseg::calibration {

// The continuum term table's name of D = A gdot dbar^2, and of its parameter.
inline constexpr const char* shear_rate_diffusion_term = "shear_rate";
inline constexpr const char* shear_rate_diffusivity = "A";

// The default value of A in the continuum term table (continuum::default_shear_diffusivity).
double default_shear_rate_diffusivity();
// "A = 0.042", as messages print it.
std::string default_shear_rate_diffusivity_text();

}  // namespace granseg::calibration
