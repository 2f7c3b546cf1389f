#include "calibration/jackknife.hpp"

#include "common/errors.hpp"

#include <cmath>
#include <string>

namespace granseg::calibration {

double jackknife_standard_error(const std::vector<double>& leave_one_out) {
  const double N = static_cast<double>(leave_one_out.size());
  if (leave_one_out.size() < 2) return std::nan("");
  double mean = 0.0;
  for (double v : leave_one_out) mean += v;
  mean /= N;
  double ss = 0.0;
  for (double v : leave_one_out) ss += (v - mean) * (v - mean);
  return std::sqrt((N - 1.0) / N * ss);
}

std::vector<double> leave_one_out_c(const BedData& bed, std::size_t j) {
  const std::size_t members = bed.member_c.size();
  if (members < 2 || j >= members)
    throw RunError("leave_one_out_c: no realisation " + std::to_string(j) + " to leave out");
  std::vector<double> c(bed.member_c.front().size(), 0.0);
  for (std::size_t v = 0; v < c.size(); ++v) {
    double sum = 0.0;
    for (std::size_t m = 0; m < members; ++m)
      if (m != j) sum += bed.member_c[m][v];
    c[v] = sum / static_cast<double>(members - 1);
  }
  return c;
}

}  // namespace granseg::calibration
