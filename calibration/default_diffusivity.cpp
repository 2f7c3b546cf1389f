#include "calibration/default_diffusivity.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"
#include "continuum/terms.hpp"

#include <string>

namespace granseg::calibration {

double default_shear_rate_diffusivity() {
  const continuum::DiffusionTermInfo& term =
      continuum::find_diffusion_term(shear_rate_diffusion_term, "/continuum/diffusion/term");
  for (const auto& parameter : term.parameters)
    if (std::string(parameter.name) == shear_rate_diffusivity && parameter.default_value != nullptr)
      return parameter.default_value(1.0, 1.0);  // A does not depend on the mixture
  throw RunError(std::string("the continuum's ") + shear_rate_diffusion_term + " diffusion term has no default " +
                 shear_rate_diffusivity);
}

std::string default_shear_rate_diffusivity_text() {
  return std::string(shear_rate_diffusivity) + " = " + format_number(default_shear_rate_diffusivity());
}

}  // namespace granseg::calibration
