#include "calibration/prediction.hpp"

#include "continuum/model.hpp"

#include <algorithm>

namespace granseg::calibration {

continuum::ContinuumResult predict(const continuum::ContinuumCase& spec, const BedData& bed, std::size_t from,
                                   std::size_t to) {
  continuum::ContinuumCase run = spec;
  const continuum::Grid grid = continuum::make_grid(run.grid, run.H);
  run.initial.kind = continuum::InitialSpec::Kind::cells;
  run.initial.cells = bed_profile_on_cells(bed, from, grid.centres);
  double mass = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) mass += grid.widths[i] * run.initial.cells[i];
  run.c_mean = std::clamp(mass / run.H, 1e-6, 1 - 1e-6);
  run.time.outputs.clear();
  for (std::size_t k = from + 1; k <= to; ++k) run.time.outputs.push_back(bed.times[k] - bed.times[from]);
  run.time.t_end = run.time.outputs.back();
  return continuum::solve_transient(run);
}

}  // namespace granseg::calibration
