// Checkpoint and resume of the full engine state. Everything that feeds the next step is stored
// exactly (doubles as doubles), including the neighbour list in its current order, its
// tangential history, its reference positions and thread partition, because the order of the
// force sums is part of the state: a resumed run repeats the uninterrupted one bit for bit.
#include "dem/checkpoint.hpp"
#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "dem/simulation.hpp"

#include <sstream>

namespace granseg::dem {

namespace {

constexpr const char* root = "/checkpoint";
constexpr std::int64_t checkpoint_format = 1;

std::string at(const std::string& name) { return std::string(root) + "/" + name; }

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& a : v) {
    out.push_back(a.x);
    out.push_back(a.y);
    out.push_back(a.z);
  }
  return out;
}

void write_vec3(H5File& file, const std::string& name, const std::vector<Vec3>& v) {
  file.write(at(name), flatten(v), {v.size(), 3});
}

std::vector<Vec3> read_vec3(const H5File& file, const std::string& name, std::size_t expected) {
  const std::vector<double> flat = file.read_doubles(at(name));
  if (flat.size() != 3 * expected)
    throw InputError(file.path() + ": checkpoint dataset " + at(name) + " has " + std::to_string(flat.size() / 3) +
                     " rows, expected " + std::to_string(expected));
  std::vector<Vec3> out(expected);
  for (std::size_t i = 0; i < expected; ++i) out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

template <typename T>
std::vector<std::int64_t> widen(const std::vector<T>& v) {
  std::vector<std::int64_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<std::int64_t>(v[i]);
  return out;
}

std::vector<std::int32_t> narrow(const std::vector<std::int64_t>& v) {
  return std::vector<std::int32_t>(v.begin(), v.end());
}

double scalar(const H5File& file, const std::string& name) { return file.read_doubles(at(name)).at(0); }
std::int64_t integer(const H5File& file, const std::string& name) { return file.read_ints(at(name)).at(0); }

constexpr const char* tracker_root = "/granseg_dem_output/displacement_tracker";
constexpr std::int64_t tracker_format = 1;

std::string tracker_at(const std::string& name) { return std::string(tracker_root) + "/" + name; }

}  // namespace

void write_displacement_tracker(H5File& file, const DisplacementTrackerState& state) {
  file.write_scalar(tracker_at("format"), tracker_format);
  file.write(tracker_at("bins"), std::vector<double>{state.bins.lo, state.bins.hi});
  file.write_scalar(tracker_at("bin_count"), static_cast<std::int64_t>(state.bins.bins));
  file.write(tracker_at("lags"), widen(state.lags));
  file.write_scalar(tracker_at("sample_interval"), state.sample_interval);
  file.write(tracker_at("counters"), std::vector<std::int64_t>{state.samples_seen, state.last_step,
                                                               static_cast<std::int64_t>(state.history.size())});
  file.write(tracker_at("id"), state.ids);
  file.write(tracker_at("species"), widen(state.species));
  // The z history as one [samples][particles] array, oldest first (absent while empty).
  if (!state.history.empty()) {
    std::vector<double> flat;
    flat.reserve(state.history.size() * state.ids.size());
    for (const auto& z : state.history) flat.insert(flat.end(), z.begin(), z.end());
    file.write(tracker_at("z_history"), flat, {state.history.size(), state.ids.size()});
  }
  const std::vector<std::size_t> dims = state.sums.dims();
  file.write(tracker_at("count"), state.sums.count, dims);
  file.write(tracker_at("sum_dz"), state.sums.sum_dz, dims);
  file.write(tracker_at("sum_dz2"), state.sums.sum_dz2, dims);
}

std::optional<DisplacementTrackerState> read_displacement_tracker(const H5File& file) {
  if (!file.exists(tracker_root)) return std::nullopt;
  auto broken = [&](const std::string& what) {
    return InputError(file.path() + ": checkpoint " + tracker_root + ": " + what);
  };
  if (!file.exists(tracker_at("format")) || file.read_ints(tracker_at("format")).at(0) != tracker_format)
    throw broken("unknown format (expected format = 1)");
  DisplacementTrackerState s;
  const std::vector<double> bins = file.read_doubles(tracker_at("bins"));
  if (bins.size() != 2) throw broken("bins must hold lo and hi");
  s.bins = CgGrid{bins[0], bins[1], static_cast<std::size_t>(file.read_ints(tracker_at("bin_count")).at(0))};
  for (std::int64_t lag : file.read_ints(tracker_at("lags"))) s.lags.push_back(static_cast<int>(lag));
  s.sample_interval = file.read_doubles(tracker_at("sample_interval")).at(0);
  const std::vector<std::int64_t> counters = file.read_ints(tracker_at("counters"));
  if (counters.size() != 3 || counters[2] < 0)
    throw broken("counters must hold samples seen, last step, history length");
  s.samples_seen = counters[0];
  s.last_step = counters[1];
  s.ids = file.read_ints(tracker_at("id"));
  for (std::int64_t sp : file.read_ints(tracker_at("species"))) s.species.push_back(static_cast<int>(sp));
  const auto samples = static_cast<std::size_t>(counters[2]);
  if (samples > 0) {
    const std::vector<double> flat = file.read_doubles(tracker_at("z_history"));
    if (flat.size() != samples * s.ids.size()) throw broken("z_history does not hold history length x particles");
    for (std::size_t k = 0; k < samples; ++k)
      s.history.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(k * s.ids.size()),
                             flat.begin() + static_cast<std::ptrdiff_t>((k + 1) * s.ids.size()));
  }
  s.sums.lags = s.lags;
  s.sums.sample_interval = s.sample_interval;
  s.sums.bins = s.bins;
  s.sums.count = file.read_doubles(tracker_at("count"));
  s.sums.sum_dz = file.read_doubles(tracker_at("sum_dz"));
  s.sums.sum_dz2 = file.read_doubles(tracker_at("sum_dz2"));
  return s;
}

void Simulation::save_checkpoint(const std::string& path, const nlohmann::json& resolved_case,
                                 const std::function<void(H5File&)>& extra) const {
  AtomicOutput out(path);
  {
    H5File file = H5File::create(out.temporary().string());
    write_output_stamp(file, resolved_case, std::nullopt);
    file.write_scalar(at("format"), checkpoint_format);
    file.write(at("counts"), std::vector<std::int64_t>{static_cast<std::int64_t>(state_.n_flowing),
                                                       static_cast<std::int64_t>(state_.n_bottom),
                                                       static_cast<std::int64_t>(state_.n_top)});
    file.write(at("particles/id"), state_.id);
    file.write(at("particles/species"), widen(state_.species));
    file.write(at("particles/radius"), state_.radius);
    file.write(at("particles/mass"), state_.mass);
    file.write(at("particles/inv_mass"), state_.inv_mass);
    file.write(at("particles/inv_inertia"), state_.inv_inertia);
    write_vec3(file, "particles/position", state_.position);
    write_vec3(file, "particles/velocity", state_.velocity);
    write_vec3(file, "particles/omega", state_.omega);
    write_vec3(file, "particles/force", state_.force);
    write_vec3(file, "particles/torque", state_.torque);
    write_vec3(file, "side_wall_shear", side_shear_);
    file.write(at("lid"), std::vector<double>{lid_.z, lid_.velocity, lid_.mass, lid_.load, lid_.contact_force});
    file.write(at("list/first"), widen(list_.first));
    file.write(at("list/partner"), widen(list_.partner));
    file.write(at("list/shift_x"), list_.shift_x);
    write_vec3(file, "list/shear", list_.shear);
    write_vec3(file, "list/reference", list_.reference);
    file.write(at("list/thread_begin"), widen(list_.thread_begin));
    file.write_scalar(at("list/builds"), list_.build_count());
    file.write(at("clock"), std::vector<std::int64_t>{step_, particle_steps_, rebuilds_since_sort_,
                                                      phase_ == Phase::shearing ? 1 : 0, threads_});
    file.write_scalar(at("time"), time_);
    file.write(
        at("wall_forces"),
        std::vector<double>{wall_forces_.bottom.x, wall_forces_.bottom.y, wall_forces_.bottom.z, wall_forces_.top_z,
                            wall_forces_.side_low_y, wall_forces_.side_high_y, max_overlap_ratio_});
    // The overlap watches (interval since the last scalar record, whole run), so a resumed run
    // writes the overlap statistics of the uninterrupted one.
    std::vector<double> largest;
    std::vector<std::int64_t> counters;
    for (const OverlapWatch* w : {&interval_watch_, &run_watch_}) {
      largest.push_back(w->largest);
      counters.insert(counters.end(), {w->step, w->id_i, w->id_j, w->steps, w->steps_above_warning});
    }
    file.write(at("overlap_watch/largest"), largest);
    file.write(at("overlap_watch/counters"), counters);
    std::ostringstream rng_text;
    rng_text << rng_;
    file.write_string(at("rng"), rng_text.str());
    if (extra) extra(file);
    file.flush();
  }
  out.commit();
}

Simulation Simulation::resume(const std::string& path, SceneConfig config) {
  const H5File file = H5File::open_read(path);
  if (!file.exists(at("format")) || integer(file, "format") != checkpoint_format)
    throw InputError(path + ": not a granseg DEM checkpoint (no " + at("format") + " = 1)");
  Simulation sim(std::move(config), 1, false);
  const std::vector<std::int64_t> counts = file.read_ints(at("counts"));
  auto& s = sim.state_;
  s.n_flowing = static_cast<std::size_t>(counts.at(0));
  s.n_bottom = static_cast<std::size_t>(counts.at(1));
  s.n_top = static_cast<std::size_t>(counts.at(2));
  const std::size_t n = s.n_flowing + s.n_bottom + s.n_top;
  s.resize(n);
  s.id = file.read_ints(at("particles/id"));
  const std::vector<std::int64_t> species = file.read_ints(at("particles/species"));
  if (s.id.size() != n || species.size() != n)
    throw InputError(path + ": checkpoint particle arrays do not match its counts");
  for (std::size_t i = 0; i < n; ++i) s.species[i] = static_cast<Species>(species[i]);
  s.radius = file.read_doubles(at("particles/radius"));
  s.mass = file.read_doubles(at("particles/mass"));
  s.inv_mass = file.read_doubles(at("particles/inv_mass"));
  s.inv_inertia = file.read_doubles(at("particles/inv_inertia"));
  s.position = read_vec3(file, "particles/position", n);
  s.velocity = read_vec3(file, "particles/velocity", n);
  s.omega = read_vec3(file, "particles/omega", n);
  s.force = read_vec3(file, "particles/force", n);
  s.torque = read_vec3(file, "particles/torque", n);
  sim.side_shear_ = read_vec3(file, "side_wall_shear", 2 * s.n_flowing);
  const std::vector<double> lid = file.read_doubles(at("lid"));
  sim.lid_ = {lid.at(0), lid.at(1), lid.at(2), lid.at(3), lid.at(4)};
  auto& list = sim.list_;
  list.first = narrow(file.read_ints(at("list/first")));
  list.partner = narrow(file.read_ints(at("list/partner")));
  list.shift_x = file.read_doubles(at("list/shift_x"));
  list.shear = read_vec3(file, "list/shear", list.partner.size());
  list.reference = read_vec3(file, "list/reference", n);
  list.thread_begin = narrow(file.read_ints(at("list/thread_begin")));
  list.set_build_count(integer(file, "list/builds"));
  const std::vector<std::int64_t> clock = file.read_ints(at("clock"));
  sim.step_ = clock.at(0);
  sim.particle_steps_ = clock.at(1);
  sim.rebuilds_since_sort_ = clock.at(2);
  sim.phase_ = clock.at(3) == 1 ? Phase::shearing : Phase::settling;
  sim.time_ = scalar(file, "time");
  const std::vector<double> walls = file.read_doubles(at("wall_forces"));
  sim.wall_forces_ = {{walls.at(0), walls.at(1), walls.at(2)}, walls.at(3), walls.at(4), walls.at(5)};
  sim.max_overlap_ratio_ = walls.at(6);
  if (file.exists(at("overlap_watch/largest"))) {  // absent in checkpoints of earlier versions
    const std::vector<double> largest = file.read_doubles(at("overlap_watch/largest"));
    const std::vector<std::int64_t> counters = file.read_ints(at("overlap_watch/counters"));
    if (largest.size() != 2 || counters.size() != 10)
      throw InputError(path + ": checkpoint " + at("overlap_watch") + " must hold 2 maxima and 10 counters");
    OverlapWatch* watches[2] = {&sim.interval_watch_, &sim.run_watch_};
    for (std::size_t k = 0; k < 2; ++k) {
      const std::int64_t* c = counters.data() + 5 * k;
      *watches[k] = OverlapWatch{largest[k], c[0], c[1], c[2], c[3], c[4]};
    }
  }
  std::istringstream rng_text(file.read_string(at("rng")));
  rng_text >> sim.rng_;
  if (list.first.size() != n + 1 || list.shift_x.size() != list.partner.size())
    throw InputError(path + ": checkpoint neighbour list does not match its particles");
  if (static_cast<int>(clock.at(4)) != sim.threads_ ||
      list.thread_begin.size() != static_cast<std::size_t>(sim.threads_) + 1) {
    // Another thread count changes the order of the force sums: the run continues correctly
    // but not bit-identically, so the list (history kept) is rebuilt with the new partition.
    list.rebuild(s, false, sim.threads_);
  } else {
    list.finish_partition(s.n_flowing);
  }
  return sim;
}

}  // namespace granseg::dem
