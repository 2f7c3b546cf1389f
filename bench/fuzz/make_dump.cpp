// make_dump DEM.h5 OUT: the particle snapshots of a granseg DEM output (walls included), the
// first two, as granseg's LAMMPS export writes them: the dump seed of the dump fuzzer's corpus.
#include "dem/dem_output.hpp"
#include "dem/lammps_dump.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_dump DEM.h5 OUT\n";
    return 2;
  }
  const auto frames = granseg::dem::read_snapshots(argv[1], true);
  std::ofstream out(argv[2]);
  for (std::size_t k = 0; k < std::min<std::size_t>(frames.size(), 2); ++k)
    granseg::dem::write_lammps_dump_step(out, frames[k], granseg::dem::LammpsDumpOptions{});
  return out ? 0 : 1;
}
