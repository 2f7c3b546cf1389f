#include "dem/cg_kernel.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

namespace granseg::dem {

const std::vector<CgKernel>& cg_kernel_table() {
  static const std::vector<CgKernel> table = {
      {"lucy", "Lucy polynomial, compact support w (the seed paper's choice, w = 2 d)", lucy_density, lucy_cumulative},
      {"gauss", "Gaussian with standard deviation w/3, cut and renormalised at w", gauss_density, gauss_cumulative},
      {"heaviside", "box average over |s| < w", heaviside_density, heaviside_cumulative},
  };
  return table;
}

std::vector<std::string> cg_kernel_names() {
  std::vector<std::string> names;
  for (const auto& kernel : cg_kernel_table()) names.emplace_back(kernel.name);
  return names;
}

const CgKernel& find_cg_kernel(const std::string& name, const std::string& pointer) {
  for (const auto& kernel : cg_kernel_table())
    if (name == kernel.name) return kernel;
  throw_unknown_name(pointer, "coarse-graining kernel", name, cg_kernel_names());
}

}  // namespace granseg::dem
