// The neighbour list carries the tangential history of every pair across a rebuild that
// re-orders the grains, with the sign turned where the re-ordering swaps a pair's owner and
// partner (the history is the displacement of the owner relative to the partner).
#include "dem/neighbour_list.hpp"
#include "dem/particle_state.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using namespace granseg::dem;

// Antisymmetric in (a, b) and non-zero for a != b: the history pair a-b would have as seen
// from a.
Vec3 history_of(std::int64_t a, std::int64_t b) {
  const double d = static_cast<double>(a - b);
  return {d, 0.5 * static_cast<double>(a * a - b * b), 3.0 * d};
}

// A row of touching grains along x whose indices run against the cell order, so the sort
// reverses them and every pair changes owner.
ParticleState reversed_row(std::size_t n) {
  ParticleState state;
  state.resize(n);
  state.n_flowing = n;
  for (std::size_t k = 0; k < n; ++k) {
    state.id[k] = static_cast<std::int64_t>(k);
    state.species[k] = Species::small;
    state.radius[k] = 0.5;
    state.mass[k] = state.inv_mass[k] = 1.0;
    state.inv_inertia[k] = 10.0;
    state.position[k] = {9.0 - 0.9 * static_cast<double>(k), 1.5, 1.0};
  }
  return state;
}

TEST(NeighbourList, SortingRebuildCarriesEveryHistoryWithTheOwnersSign) {
  ParticleState state = reversed_row(10);
  NeighbourList list;
  list.configure(12.0, 3.0, 0.5, 1.0);
  list.rebuild(state, false, 1);
  ASSERT_EQ(list.pair_count(), 9u);  // each grain with the next one along the row
  for (std::size_t i = 0; i < state.size(); ++i)
    for (std::int32_t k = list.first[i]; k < list.first[i + 1]; ++k)
      list.shear[k] = history_of(state.id[i], state.id[list.partner[k]]);

  list.rebuild(state, true, 1);
  ASSERT_EQ(list.pair_count(), 9u);
  ASSERT_EQ(list.last_permutation().size(), state.size());
  EXPECT_EQ(state.id.front(), 9) << "the sort must reverse the row for this test to swap owners";
  for (std::size_t i = 0; i < state.size(); ++i) {
    for (std::int32_t k = list.first[i]; k < list.first[i + 1]; ++k) {
      const Vec3 expected = history_of(state.id[i], state.id[list.partner[k]]);
      EXPECT_EQ(list.shear[k].x, expected.x) << "pair " << state.id[i] << "-" << state.id[list.partner[k]];
      EXPECT_EQ(list.shear[k].y, expected.y);
      EXPECT_EQ(list.shear[k].z, expected.z);
    }
  }
}

}  // namespace
