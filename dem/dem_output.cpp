#include "dem/dem_output.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"
#include "common/output_stamp.hpp"

#include <cmath>

namespace granseg::dem {

namespace {

void require_finite(const std::vector<double>& values, const std::string& dataset, std::int64_t step) {
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k]))
      throw RunError("refusing to write a non-finite value to " + dataset + " (entry " + std::to_string(k) + ", step " +
                     std::to_string(step) + ")");
}

std::vector<double> cell_row(const CellGeometry& cell) {
  return {cell.length_x, cell.width, cell.z_bottom, cell.z_top, cell.wall_velocity};
}

}  // namespace

DemOutputWriter::DemOutputWriter(std::filesystem::path target, const nlohmann::json& resolved_case, std::uint64_t seed)
    : output_(std::move(target)) {
  file_.emplace(H5File::create(output_.temporary().string()));
  write_output_stamp(*file_, resolved_case, seed);
  file_->set_attribute("/h5md", "granseg_kind", "dem");
}

void DemOutputWriter::add(const std::string& group, std::int64_t step, double time, const std::vector<double>& value,
                          std::vector<std::size_t> frame_dims) {
  require_finite(value, group, step);
  Series& s = series_[group];
  if (s.step.empty())
    s.frame_dims = frame_dims;
  else if (s.frame_dims != frame_dims)
    throw RunError(group + ": frame shape changed during the run");
  s.step.push_back(step);
  s.time.push_back(time);
  s.value.insert(s.value.end(), value.begin(), value.end());
}

void DemOutputWriter::write_particles(const std::string& group, const Frame& frame,
                                      const std::vector<std::size_t>& which) {
  const std::size_t n = which.size();
  std::vector<double> position(3 * n), velocity(3 * n), omega, radius(n), mass(n);
  std::vector<std::int64_t> species(n), id(n);
  const bool spin = frame.has_angular_velocity();
  if (spin) omega.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = which[k];
    position[3 * k] = frame.x[i], position[3 * k + 1] = frame.y[i], position[3 * k + 2] = frame.z[i];
    velocity[3 * k] = frame.vx[i], velocity[3 * k + 1] = frame.vy[i], velocity[3 * k + 2] = frame.vz[i];
    if (spin) omega[3 * k] = frame.wx[i], omega[3 * k + 1] = frame.wy[i], omega[3 * k + 2] = frame.wz[i];
    radius[k] = frame.radius[i];
    mass[k] = frame.mass[i];
    species[k] = static_cast<std::int64_t>(frame.species[i]);
    id[k] = frame.id[i];
  }
  const std::string base = "/particles/" + group;
  require_finite(position, base + "/position", frame.step);
  require_finite(velocity, base + "/velocity", frame.step);
  require_finite(omega, base + "/angular_velocity", frame.step);
  auto& count = snapshot_counts_[group];
  if (count == 0) start_particle_group(base);
  file_->append(base + "/position/value", position, {n, 3});
  file_->append(base + "/velocity/value", velocity, {n, 3});
  if (spin) file_->append(base + "/angular_velocity/value", omega, {n, 3});
  file_->append(base + "/radius/value", radius, {n});
  file_->append(base + "/mass/value", mass, {n});
  file_->append(base + "/species/value", species, {n});
  file_->append(base + "/id/value", id, {n});
  const CellGeometry& c = frame.cell;
  add(base + "/box/edges", frame.step, frame.time, {c.length_x, c.width, c.z_top - c.z_bottom}, {3});
  add(base + "/box/cell", frame.step, frame.time, cell_row(c), {5});
  for (const char* element : {"position", "velocity", "radius", "mass", "species", "id"})
    add(base + "/" + element, frame.step, frame.time, {}, {0});
  if (spin) add(base + "/angular_velocity", frame.step, frame.time, {}, {0});
  ++count;
}

void DemOutputWriter::start_particle_group(const std::string& base) {
  file_->create_group(base + "/box");
  file_->set_attribute(base + "/box", "dimension", 3.0);
  file_->set_attribute(base + "/box", "boundary", "periodic none none");
}

void DemOutputWriter::write_snapshot(const Frame& frame, bool walls) {
  std::vector<std::size_t> flowing, wall;
  for (std::size_t i = 0; i < frame.size(); ++i) (frame.species[i] == Species::wall ? wall : flowing).push_back(i);
  write_particles("flowing", frame, flowing);
  if (walls && !wall.empty()) write_particles("walls", frame, wall);
}

void DemOutputWriter::write_profile(const std::string& group, const CgProfile& profile, std::int64_t step,
                                    double time) {
  if (group != "profiles" && group != "width_profiles")
    throw RunError("profile group must be profiles or width_profiles, got " + group);
  const std::string base = "/observables/" + group;
  const std::string axis = profile.axis == CgAxis::z ? "z" : "y";
  if (!statics_.count(base + "/" + axis)) {
    statics_[base + "/" + axis].reals = profile.grid.centres();
    attributes_[{base, "axis"}] = {axis, 0.0, true};
    attributes_[{base, "bin_width"}] = {"", profile.grid.spacing(), false};
  }
  for (const auto& info : cg_field_table()) {
    const auto& values = profile[info.field];
    if (!profile.fields[static_cast<std::size_t>(info.field)] || values.empty()) continue;
    add(base + "/" + info.name, step, time, values, {profile.grid.bins});
  }
}

void DemOutputWriter::write_map(const CgMap& map, std::int64_t step, double time) {
  const std::string base = "/observables/map";
  if (!statics_.count(base + "/y")) {
    statics_[base + "/y"].reals = map.y.centres();
    statics_[base + "/z"].reals = map.z.centres();
  }
  for (const auto& info : cg_field_table()) {
    const auto& values = map[info.field];
    if (!map.fields[static_cast<std::size_t>(info.field)] || values.empty()) continue;
    add(base + "/" + info.name, step, time, values, {map.y.bins, map.z.bins});
  }
}

void DemOutputWriter::write_scalars(std::int64_t step, double time,
                                    const std::vector<std::pair<std::string, double>>& scalars) {
  for (const auto& [name, value] : scalars) add("/observables/scalars/" + name, step, time, {value}, {});
}

void DemOutputWriter::write_displacements(std::int64_t step, double time, const DisplacementSums& sums) {
  const std::string base = "/observables/displacements";
  if (!statics_.count(base + "/z")) {
    statics_[base + "/z"].reals = sums.bins.centres();
    Static& lags = statics_[base + "/lags"];
    lags.kind = Static::Kind::integer;
    lags.ints.assign(sums.lags.begin(), sums.lags.end());
    std::vector<double> lag_time;
    for (int lag : sums.lags) lag_time.push_back(lag * sums.sample_interval);
    statics_[base + "/lag_time"].reals = lag_time;
    attributes_[{base, "layout"}] = {"value[T][species (0 small, 1 large)][lag][z bin of the window start]", 0.0, true};
  }
  add(base + "/count", step, time, sums.count, sums.dims());
  add(base + "/sum_dz", step, time, sums.sum_dz, sums.dims());
  add(base + "/sum_dz2", step, time, sums.sum_dz2, sums.dims());
}

void DemOutputWriter::put(const std::string& name, double value) {
  Static& s = statics_[name] = Static{};
  s.reals = {value};
  s.scalar = true;
}

void DemOutputWriter::put(const std::string& name, std::int64_t value) {
  Static& s = statics_[name] = Static{};
  s.kind = Static::Kind::integer;
  s.ints = {value};
  s.scalar = true;
}

void DemOutputWriter::put(const std::string& name, const std::string& value) {
  Static& s = statics_[name] = Static{};
  s.kind = Static::Kind::text;
  s.text = value;
}

void DemOutputWriter::put(const std::string& name, const std::vector<std::int64_t>& values) {
  Static& s = statics_[name] = Static{};
  s.kind = Static::Kind::integer;
  s.ints = values;
}

void DemOutputWriter::put(const std::string& name, const std::vector<double>& values) {
  require_finite(values, name, 0);
  Static& s = statics_[name] = Static{};
  s.reals = values;
}

std::optional<DemOutputWriter::SeriesView> DemOutputWriter::series(const std::string& name) const {
  const auto it = series_.find(name);
  if (it == series_.end()) return std::nullopt;
  return SeriesView{&it->second.time, &it->second.value};
}

const std::vector<double>* DemOutputWriter::grid(const std::string& name) const {
  const auto it = statics_.find(name);
  return it == statics_.end() || it->second.kind != Static::Kind::real ? nullptr : &it->second.reals;
}

void DemOutputWriter::commit() {
  for (const auto& [name, s] : statics_) {
    if (s.kind == Static::Kind::text)
      file_->write_string(name, s.text);
    else if (s.kind == Static::Kind::integer && s.scalar)
      file_->write_scalar(name, s.ints.at(0));
    else if (s.kind == Static::Kind::integer)
      file_->write(name, s.ints);
    else if (s.scalar)
      file_->write_scalar(name, s.reals.at(0));
    else
      file_->write(name, s.reals);
  }
  for (const auto& [group, s] : series_) {
    file_->write(group + "/step", s.step);
    file_->write(group + "/time", s.time);
    if (s.frame_dims == std::vector<std::size_t>{0}) continue;  // particle elements: values already appended
    std::vector<std::size_t> dims{s.step.size()};
    dims.insert(dims.end(), s.frame_dims.begin(), s.frame_dims.end());
    file_->write(group + "/value", s.value, dims);
  }
  for (const auto& [key, a] : attributes_) {
    if (a.is_text)
      file_->set_attribute(key.first, key.second, a.text);
    else
      file_->set_attribute(key.first, key.second, a.value);
  }
  file_->flush();  // a failure (full disk) throws here, before the file is moved into place
  file_.reset();
  output_.commit();
}

// ---------------------------------------------------------------------------------------------
// Readers

namespace {

H5File open_dem_output(const std::string& path) {
  H5File file = H5File::open_read(path);
  if (!file.exists("/h5md") || !file.exists("/parameters/case"))
    throw InputError(path + ": not a granseg output (no /h5md or /parameters/case)");
  return file;
}

void read_particle_group(const H5File& file, const std::string& group, std::vector<Frame>& frames, bool first) {
  const std::string base = "/particles/" + group;
  const std::string& path = file.path();
  std::vector<std::size_t> dims;
  const auto position = file.read_doubles(base + "/position/value", &dims);
  if (dims.size() != 3 || dims[2] != 3)
    throw InputError(path + ": " + base + "/position/value: expected shape [T][N][3]");
  const std::size_t t_count = dims[0], n = dims[1];
  auto expect = [&](const std::string& name, std::vector<std::size_t> shape) {
    const auto got = file.dims(base + "/" + name);
    if (got != shape)
      throw InputError(path + ": " + base + "/" + name + ": shape disagrees with position ([" +
                       std::to_string(t_count) + "][" + std::to_string(n) + "]...)");
  };
  expect("velocity/value", {t_count, n, 3});
  expect("radius/value", {t_count, n});
  expect("mass/value", {t_count, n});
  expect("species/value", {t_count, n});
  expect("id/value", {t_count, n});
  expect("box/cell/value", {t_count, 5});
  expect("position/step", {t_count});
  expect("position/time", {t_count});
  const auto velocity = file.read_doubles(base + "/velocity/value");
  const bool spin = file.exists(base + "/angular_velocity/value");
  std::vector<double> omega;
  if (spin) {
    expect("angular_velocity/value", {t_count, n, 3});
    omega = file.read_doubles(base + "/angular_velocity/value");
  }
  const auto radius = file.read_doubles(base + "/radius/value");
  const auto mass = file.read_doubles(base + "/mass/value");
  const auto species = file.read_ints(base + "/species/value");
  const auto id = file.read_ints(base + "/id/value");
  const auto cell = file.read_doubles(base + "/box/cell/value");
  const auto step = file.read_ints(base + "/position/step");
  const auto time = file.read_doubles(base + "/position/time");
  if (first)
    frames.resize(t_count);
  else if (frames.size() != t_count)
    throw InputError(path + ": " + base + " has " + std::to_string(t_count) + " snapshots, flowing has " +
                     std::to_string(frames.size()));
  for (std::size_t t = 0; t < t_count; ++t) {
    Frame& f = frames[t];
    if (first) {
      f.step = step[t];
      f.time = time[t];
      f.cell = CellGeometry{cell[5 * t], cell[5 * t + 1], cell[5 * t + 2], cell[5 * t + 3], cell[5 * t + 4]};
    } else if (f.step != step[t]) {
      throw InputError(path + ": " + base + " snapshot " + std::to_string(t) + " is at another step than flowing");
    }
    const std::size_t offset = f.size();
    f.resize(offset + n);
    if (spin || !first) {
      f.wx.resize(offset + n, 0.0);
      f.wy.resize(offset + n, 0.0);
      f.wz.resize(offset + n, 0.0);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t src = t * n + k, i = offset + k;
      const std::int64_t code = species[src];
      if (code < 0 || code > 2)
        throw InputError(path + ": " + base + "/species/value[" + std::to_string(t) + "][" + std::to_string(k) +
                         "]: unknown species code " + std::to_string(code));
      f.species[i] = static_cast<Species>(code);
      f.id[i] = id[src];
      f.radius[i] = radius[src];
      f.mass[i] = mass[src];
      f.x[i] = position[3 * src], f.y[i] = position[3 * src + 1], f.z[i] = position[3 * src + 2];
      f.vx[i] = velocity[3 * src], f.vy[i] = velocity[3 * src + 1], f.vz[i] = velocity[3 * src + 2];
      if (spin) f.wx[i] = omega[3 * src], f.wy[i] = omega[3 * src + 1], f.wz[i] = omega[3 * src + 2];
    }
  }
}

}  // namespace

std::vector<Frame> read_snapshots(const std::string& path, bool with_walls) {
  const H5File file = open_dem_output(path);
  if (!file.exists("/particles/flowing/position/value"))
    throw InputError(path + ": not a granseg DEM output with snapshots (no /particles/flowing/position)");
  std::vector<Frame> frames;
  read_particle_group(file, "flowing", frames, true);
  if (with_walls && file.exists("/particles/walls/position/value")) read_particle_group(file, "walls", frames, false);
  return frames;
}

ProfileSeries read_profile_series(const std::string& path, const std::string& group, const std::string& field) {
  const H5File file = open_dem_output(path);
  const std::string base = "/observables/" + group;
  const std::string axis = group == "width_profiles" ? "y" : "z";
  if (!file.exists(base + "/" + axis))
    throw InputError(path + ": not a granseg DEM output with " + group + " (no " + base + "/" + axis + ")");
  if (!file.exists(base + "/" + field + "/value"))
    throw InputError(path + ": no " + group + " field \"" + field + "\" (the run did not ask for it)");
  ProfileSeries out;
  out.coordinate = file.read_doubles(base + "/" + axis);
  std::vector<std::size_t> dims;
  out.value = file.read_doubles(base + "/" + field + "/value", &dims);
  out.step = file.read_ints(base + "/" + field + "/step");
  out.time = file.read_doubles(base + "/" + field + "/time");
  if (dims.size() != 2 || dims[1] != out.coordinate.size() || dims[0] != out.step.size() ||
      out.time.size() != out.step.size())
    throw InputError(path + ": " + base + "/" + field + "/value: shape disagrees with its grid, steps and times");
  // Bin centres increase strictly: the readers cut the bed out of the grid by position and take
  // the bins between two heights as one contiguous run (a damaged axis would run past its end).
  for (std::size_t k = 0; k < out.coordinate.size(); ++k)
    if (!std::isfinite(out.coordinate[k]) || (k > 0 && !(out.coordinate[k] > out.coordinate[k - 1])))
      throw InputError(path + ": " + base + "/" + axis + ": the bin centres must be finite and increase; entry " +
                       std::to_string(k) + " is " + format_number(out.coordinate[k]) +
                       (k > 0 ? " after " + format_number(out.coordinate[k - 1]) : std::string()));
  return out;
}

}  // namespace granseg::dem
