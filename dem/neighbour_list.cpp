#include "dem/neighbour_list.hpp"

#include "common/errors.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace granseg::dem {

void NeighbourList::configure(double length_x, double width, double skin, double max_diameter) {
  length_x_ = length_x;
  width_ = width;
  skin_ = skin;
  cell_ = max_diameter + skin;
  cells_x_ = std::max(3, static_cast<int>(std::floor(length_x / cell_)));
}

int NeighbourList::cell_index(const Vec3& p) const {
  const double cell_x = length_x_ / cells_x_;
  int cx = static_cast<int>(p.x / cell_x);
  cx = std::clamp(cx, 0, cells_x_ - 1);
  const int cy = std::clamp(static_cast<int>((p.y - y_low_) / cell_), 0, cells_y_ - 1);
  const int cz = std::clamp(static_cast<int>((p.z - z_low_) / cell_), 0, cells_z_ - 1);
  return (cz * cells_y_ + cy) * cells_x_ + cx;
}

void NeighbourList::bin(const ParticleState& state) {
  const std::size_t n = state.size();
  double y_lo = 0.0, y_hi = width_, z_lo = state.position[0].z, z_hi = z_lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = state.position[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw RunError("non-finite position of particle " + std::to_string(state.id[i]) +
                     " at a neighbour-list build; reduce /dem/contact/dt_fraction");
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
    z_lo = std::min(z_lo, p.z);
    z_hi = std::max(z_hi, p.z);
  }
  y_low_ = y_lo;
  z_low_ = z_lo;
  cells_y_ = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / cell_)) + 1);
  cells_z_ = std::max(1, static_cast<int>(std::floor((z_hi - z_lo) / cell_)) + 1);
  const std::size_t cells = static_cast<std::size_t>(cells_x_) * cells_y_ * cells_z_;
  if (cells > 50'000'000)
    throw RunError("the scene has spread over " + std::to_string(cells) +
                   " neighbour cells; a grain has escaped (z from " + std::to_string(z_lo) + " to " +
                   std::to_string(z_hi) + ")");
  cell_of_.resize(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of_[i] = cell_index(state.position[i]);
    ++cell_start_[cell_of_[i] + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  cell_items_.resize(n);
  count_.assign(cells, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell_of_[i];
    cell_items_[cell_start_[c] + count_[c]++] = static_cast<std::int32_t>(i);
  }
}

namespace {
template <typename T>
void permute(std::vector<T>& values, const std::vector<std::int32_t>& perm, std::vector<T>& scratch) {
  scratch.resize(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) scratch[k] = values[perm[k]];
  std::copy(scratch.begin(), scratch.end(), values.begin());
}
}  // namespace

void NeighbourList::sort_grains(ParticleState& state) {
  // Grains in cell order (cells run x fastest): neighbours in space become neighbours in memory.
  const std::size_t n = state.n_flowing;
  permutation_.resize(n);
  std::iota(permutation_.begin(), permutation_.end(), 0);
  std::stable_sort(permutation_.begin(), permutation_.end(),
                   [&](std::int32_t a, std::int32_t b) { return cell_of_[a] < cell_of_[b]; });
  std::vector<std::int64_t> s64;
  std::vector<Species> ssp;
  std::vector<double> sd;
  std::vector<Vec3> sv;
  permute(state.id, permutation_, s64);
  permute(state.species, permutation_, ssp);
  permute(state.radius, permutation_, sd);
  permute(state.mass, permutation_, sd);
  permute(state.inv_mass, permutation_, sd);
  permute(state.inv_inertia, permutation_, sd);
  permute(state.position, permutation_, sv);
  permute(state.velocity, permutation_, sv);
  permute(state.omega, permutation_, sv);
  permute(state.force, permutation_, sv);
  permute(state.torque, permutation_, sv);
}

std::size_t NeighbourList::max_pairs_per_sphere() const {
  std::int32_t most = 0;
  for (std::size_t i = 0; i + 1 < first.size(); ++i) most = std::max(most, first[i + 1] - first[i]);
  return static_cast<std::size_t>(most);
}

void NeighbourList::wrap_x(ParticleState& state) const {
  for (auto& p : state.position) p.x -= length_x_ * std::floor(p.x / length_x_);
  for (auto& p : state.position)
    if (p.x >= length_x_) p.x -= length_x_;  // floor rounding of -tiny
}

void NeighbourList::bin_and_order(ParticleState& state, bool sort_grains_now) {
  const std::size_t n = state.size();
  bin(state);
  permutation_.clear();
  old_to_new_.resize(n);
  std::iota(old_to_new_.begin(), old_to_new_.end(), 0);
  if (sort_grains_now) {
    sort_grains(state);
    for (std::size_t k = 0; k < state.n_flowing; ++k) old_to_new_[permutation_[k]] = static_cast<std::int32_t>(k);
    bin(state);
  }
}

void NeighbourList::find_pairs(const ParticleState& state, int threads) {
  const std::size_t n = state.size();
  const std::size_t n_flowing = state.n_flowing;
  thread_partner_.resize(threads);
  thread_shift_.resize(threads);
  first.assign(n + 1, 0);
  touching_.assign(n, 0);

  const double skin = skin_;
  const double half_length = 0.5 * length_x_;
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    auto& out_j = thread_partner_[t];
    auto& out_s = thread_shift_[t];
    out_j.clear();
    out_s.clear();
    std::vector<std::pair<std::int32_t, double>> found;
    for (std::size_t i = begin; i < end; ++i) {
      found.clear();
      std::int32_t touching = 0;
      const Vec3 pi = state.position[i];
      const double ri = state.radius[i];
      const int c = cell_of_[i];
      const int cx = c % cells_x_;
      const int cy = (c / cells_x_) % cells_y_;
      const int cz = c / (cells_x_ * cells_y_);
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= cells_z_) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= cells_y_) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = (cx + dx + cells_x_) % cells_x_;
            const int cell = (z * cells_y_ + y) * cells_x_ + x;
            for (std::int32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
              const std::int32_t j = cell_items_[k];
              if (static_cast<std::size_t>(j) <= i) continue;
              if (i >= n_flowing && static_cast<std::size_t>(j) >= n_flowing) continue;
              const Vec3 pj = state.position[j];
              double sx = 0.0;
              const double ddx = pj.x - pi.x;
              if (ddx > half_length)
                sx = -length_x_;
              else if (ddx < -half_length)
                sx = length_x_;
              const Vec3 d{pj.x + sx - pi.x, pj.y - pi.y, pj.z - pi.z};
              const double radsum = ri + state.radius[j];
              const double reach = radsum + skin;
              const double r2 = norm2(d);
              if (r2 < reach * reach) found.emplace_back(j, sx);
              if (r2 < radsum * radsum) ++touching;
            }
          }
        }
      }
      std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      first[i + 1] = static_cast<std::int32_t>(found.size());
      touching_[i] = touching;
      for (const auto& [j, sx] : found) {
        out_j.push_back(j);
        out_s.push_back(sx);
      }
    }
  }
}

void NeighbourList::gather_thread_pairs(std::size_t n, int threads) {
  std::partial_sum(first.begin(), first.end(), first.begin());
  const std::size_t pairs = static_cast<std::size_t>(first[n]);
  partner.resize(pairs);
  shift_x.resize(pairs);
  shear.assign(pairs, Vec3{});
  std::size_t at = 0;
  for (int t = 0; t < threads; ++t) {
    std::copy(thread_partner_[t].begin(), thread_partner_[t].end(), partner.begin() + at);
    std::copy(thread_shift_[t].begin(), thread_shift_[t].end(), shift_x.begin() + at);
    at += thread_partner_[t].size();
  }
}

void NeighbourList::carry_history(std::size_t n) {
  // new index -> old index, to look each new pair up in the previous list
  std::vector<std::int32_t>& new_to_old = count_;
  new_to_old.resize(n);
  for (std::size_t k = 0; k < n; ++k) new_to_old[old_to_new_[k]] = static_cast<std::int32_t>(k);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int32_t k = first[i]; k < first[i + 1]; ++k) {
      const std::int32_t oi = new_to_old[i];
      const std::int32_t oj = new_to_old[partner[k]];
      const std::int32_t owner = std::min(oi, oj), other = std::max(oi, oj);
      const auto b = old_partner_.begin() + old_first_[owner];
      const auto e = old_partner_.begin() + old_first_[owner + 1];
      const auto it = std::lower_bound(b, e, other);
      if (it != e && *it == other) {
        const Vec3 s = old_shear_[it - old_partner_.begin()];
        shear[k] = owner == oi ? s : -s;
      }
    }
  }
}

void NeighbourList::partition_pairs(std::size_t n, std::size_t n_flowing, int threads) {
  // Static partition of the pair loop by owner, balanced by a cost model in units of one gap
  // test: a listed pair costs its gap test, a touching one (counted at the build) also the
  // contact law, about 3.5 gap tests, and each grain `grain_cost`. Every thread but the first
  // is charged `band_cost` for each grain of the band that the previous thread's pairs reach
  // (thread_reach), measured on a first partition, after which the partition is redone. The two
  // constants are fitted, not derived: with them the two threads' pair passes on the sheared
  // paper cell took 2.30 and 2.27 G cycles (2.13 and 2.42 with a grain cost of 0.5 and no band
  // term). Wall spheres own no pairs. Static, so that the same thread count always sums the
  // same forces in the same order.
  constexpr double touching_cost = 3.5, grain_cost = 4.5, band_cost = 12;
  const auto cost = [&](std::size_t i) {
    return (first[i + 1] - first[i]) + touching_cost * touching_[i] + grain_cost;
  };
  double total = 0.0;
  for (std::size_t i = 0; i < n_flowing; ++i) total += cost(i);
  const auto partition = [&](double band) {
    // shares S_t + band [t > 0] all equal: boundary t after t (total + (T - 1) band) / T - (t - 1) band
    thread_begin.assign(threads + 1, static_cast<std::int32_t>(n));
    thread_begin[0] = 0;
    const double share = (total + (threads - 1) * band) / threads;
    double done = 0.0;
    int t = 1;
    for (std::size_t i = 0; i < n_flowing && t < threads; ++i) {
      if (done >= t * share - (t - 1) * band) thread_begin[t++] = static_cast<std::int32_t>(i);
      done += cost(i);
    }
    finish_partition(n_flowing);
  };
  partition(0.0);
  if (threads > 1) {
    double band_grains = 0.0;
    for (int t = 1; t < threads; ++t) band_grains += thread_reach[t - 1] - thread_begin[t];
    partition(band_cost * band_grains / (threads - 1));
  }
}

void NeighbourList::rebuild(ParticleState& state, bool sort_grains_now, int threads) {
  const std::size_t n = state.size();
  wrap_x(state);
  bin_and_order(state, sort_grains_now);
  std::swap(old_first_, first);
  std::swap(old_partner_, partner);
  std::swap(old_shear_, shear);
  const bool have_old = old_first_.size() == n + 1;
  threads = std::max(1, threads);
  find_pairs(state, threads);
  gather_thread_pairs(n, threads);
  if (have_old) carry_history(n);
  reference = state.position;
  partition_pairs(n, state.n_flowing, threads);
  ++builds_;
}

void NeighbourList::finish_partition(std::size_t n_flowing) {
  const std::size_t threads = thread_begin.size() - 1;
  thread_reach.assign(threads, 0);
  for (std::size_t t = 0; t < threads; ++t) {
    std::int32_t reach = thread_begin[t + 1];
    for (std::int32_t i = thread_begin[t]; i < thread_begin[t + 1]; ++i)
      for (std::int32_t k = first[i]; k < first[i + 1]; ++k)
        if (static_cast<std::size_t>(partner[k]) < n_flowing) reach = std::max(reach, partner[k] + 1);
    thread_reach[t] = reach;
  }
  // The reduction's partition: a grain costs about the same everywhere, except in the band a
  // thread's buffer shares with the previous thread's (thread_reach), where two buffers are
  // summed and the cache lines the other core wrote move over, about three times a plain grain
  // (per-thread timings of the sheared paper cell). The pair partition puts the whole band on
  // one thread's reduction; moving the boundary into the band by 0.3 of its width balanced the
  // two threads' reduction times (0.99 and 0.98 against 0.86 and 1.04 G cycles unshifted).
  constexpr double band_share = 0.3;
  reduce_begin.assign(threads + 1, static_cast<std::int32_t>(n_flowing));
  reduce_begin[0] = 0;
  for (std::size_t t = 1; t < threads; ++t) {
    const double band = std::max(0, thread_reach[t - 1] - thread_begin[t]);
    const auto shifted = thread_begin[t] + static_cast<std::int32_t>(band_share * band);
    reduce_begin[t] = std::clamp(shifted, reduce_begin[t - 1], static_cast<std::int32_t>(n_flowing));
  }
}

}  // namespace granseg::dem
