#include "dem/output_config.hpp"

#include "common/errors.hpp"

#include <sstream>

namespace granseg::dem {

namespace {

CgFieldSet fields_from_names(const std::vector<std::string>& names, const std::vector<std::string>& pointers) {
  CgFieldSet set;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == "all") {
      set |= all_cg_fields();
      continue;
    }
    set.set(static_cast<std::size_t>(find_cg_field(names[k], pointers[k])));
  }
  return set;
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    const auto last = item.find_last_not_of(' ');
    if (first != std::string::npos) out.push_back(item.substr(first, last - first + 1));
  }
  return out;
}

FieldOutputConfig read_field_output(const JsonReader& block, double interval, const std::string& fields) {
  FieldOutputConfig out;
  out.interval = block.number("interval", interval, Range::non_negative());
  out.fields = parse_field_list(block, "fields", fields);
  return out;
}

double read_interval(const JsonReader& block, double fallback) {
  const double interval = block.number("interval", fallback, Range::non_negative());
  block.finish();
  return interval;
}

}  // namespace

CgFieldSet parse_field_list(const JsonReader& block, const std::string& key, const std::string& fallback) {
  if (block.has(key) && block.raw(key).is_array()) {
    const Json& list = block.raw(key);
    std::vector<std::string> names, pointers;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string pointer = block.pointer_of(key) + "/" + std::to_string(k);
      if (!list[k].is_string()) throw InputError(pointer + ": expected a field name, got " + describe_value(list[k]));
      names.push_back(list[k].get<std::string>());
      pointers.push_back(pointer);
    }
    return fields_from_names(names, pointers);
  }
  const std::string text = block.string(key, fallback);
  const auto names = split_commas(text);
  return fields_from_names(names, std::vector<std::string>(names.size(), block.pointer_of(key)));
}

bool DemOutputConfig::needs_contacts() const {
  return (profiles.enabled() && cg_needs_contacts(profiles.fields)) ||
         (width_profiles.enabled() && cg_needs_contacts(width_profiles.fields));
}

DemOutputConfig parse_dem_output_config(const JsonReader& dem) {
  const JsonReader out = dem.object_or_empty("output");
  DemOutputConfig config;
  const std::string kernel = out.string("kernel", "lucy");
  config.cg.kernel = &find_cg_kernel(kernel, out.pointer_of("kernel"));
  config.cg.width = out.number("kernel_width", 2.0, Range::positive());
  config.bin_width = out.number("bin_width", 0.25, Range::positive());
  config.headroom = out.number("headroom", 2.0, Range::non_negative());

  const JsonReader profiles = out.object_or_empty("profiles");
  config.profiles = read_field_output(profiles, 2.5, "all");
  profiles.finish();

  const JsonReader width = out.object_or_empty("width_profiles");
  static_cast<FieldOutputConfig&>(config.width_profiles) = read_field_output(width, 10.0, "c,phi");
  config.width_profiles.bin_width = width.number("bin_width", 0.25, Range::positive());
  if (width.has("z_range")) {
    const auto range = width.numbers("z_range", Range::non_negative(), 2);
    if (range.size() != 2) width.fail("z_range", "[lo, hi] above the bottom wall", width.raw("z_range"));
    config.width_profiles.z_range = {range[0], range[1]};
  }
  width.finish();

  const JsonReader map = out.object_or_empty("map");
  static_cast<FieldOutputConfig&>(config.map) = read_field_output(map, 0.0, "c,phi");
  config.map.y_bin_width = map.number("y_bin_width", 0.5, Range::positive());
  config.map.z_bin_width = map.number("z_bin_width", 0.5, Range::positive());
  const CgFieldSet not_on_map = config.map.fields & ~cg_map_fields();
  if (not_on_map.any()) {
    for (const auto& info : cg_field_table())
      if (not_on_map[static_cast<std::size_t>(info.field)])
        throw InputError(map.pointer_of("fields") + ": field \"" + info.name +
                         "\" cannot be mapped (a y-z map holds c, phi, phi_L, rho, vx)");
  }
  map.finish();

  config.scalar_interval = read_interval(out.object_or_empty("scalars"), 0.5);

  const JsonReader snapshots = out.object_or_empty("snapshots");
  config.snapshots.interval = snapshots.number("interval", 25.0, Range::non_negative());
  config.snapshots.walls = snapshots.boolean("walls", false);
  snapshots.finish();

  const JsonReader displacements = out.object_or_empty("displacements");
  config.displacements.sample_interval = displacements.number("sample_interval", 0.5, Range::non_negative());
  config.displacements.bin_width = displacements.number("bin_width", 1.0, Range::positive());
  config.displacements.interval = displacements.number("interval", 25.0, Range::non_negative());
  if (displacements.has("lags")) {
    const auto lags = displacements.numbers("lags", Range::closed(1, 100000));
    config.displacements.lags.clear();
    for (std::size_t k = 0; k < lags.size(); ++k) {
      if (lags[k] != static_cast<double>(static_cast<int>(lags[k])) || (k > 0 && lags[k] <= lags[k - 1]))
        throw InputError(displacements.pointer_of("lags") + "/" + std::to_string(k) +
                         ": expected increasing whole numbers of samples, got " + describe_value(lags[k]));
      config.displacements.lags.push_back(static_cast<int>(lags[k]));
    }
  }
  displacements.finish();

  const JsonReader checkpoint = out.object_or_empty("checkpoint");
  config.checkpoint_interval = checkpoint.number("interval", 100.0, Range::non_negative());
  config.checkpoint_path = checkpoint.string("path", "");
  checkpoint.finish();

  const JsonReader lammps = out.object_or_empty("lammps_dump");
  config.lammps_dump_interval = lammps.number("interval", 0.0, Range::non_negative());
  config.lammps_dump_path = lammps.string("path", "");
  lammps.finish();

  const JsonReader progress = out.object_or_empty("progress");
  config.progress_seconds = progress.number("seconds", 10.0, Range::positive());
  progress.finish();
  out.finish();
  return config;
}

}  // namespace granseg::dem
