#include "calibration/default_diffusivity.hpp"

#include "common/json_input.hpp"
#include "continuum/closures.hpp"

#include <string>

namespace granseg::calibration {

// The same constant continuum/terms.cpp gives A as its default.
double default_shear_rate_diffusivity() { return continuum::default_shear_diffusivity; }

std::string default_shear_rate_diffusivity_text() {
  return std::string(shear_rate_diffusivity) + " = " + format_number(default_shear_rate_diffusivity());
}

}  // namespace granseg::calibration
