// The records of a DEM output carried in its checkpoints (DemOutputWriter::save_records and
// restore_records), so a run killed at any moment and resumed from its last checkpoint writes
// the whole run. Layout under /granseg_dem_output/records of the checkpoint file:
//   index                  JSON: format, the series (name, frame shape), the once-written
//                          datasets (name, kind, scalar), the attributes, the snapshot counts
//   series/<k>/{step,time,value}     the k-th series of the index (value absent when empty)
//   statics/<k>                      the k-th once-written dataset
//   particles/<group>/<element>      the snapshots so far, [T][N] or [T][N][3], as in the output
// Numbers are stored as the doubles and integers they are, so the output of a resumed run is
// bit-identical to the uninterrupted run's.
#include "common/errors.hpp"
#include "dem/dem_output.hpp"

#include <nlohmann/json.hpp>

namespace granseg::dem {

namespace {

constexpr const char* records_root = "/granseg_dem_output/records";
constexpr int records_format = 1;

std::string in_records(const std::string& name) { return std::string(records_root) + "/" + name; }

struct ParticleElement {
  const char* name;
  bool integer;
  bool vector;  // [T][N][3]
};
constexpr ParticleElement particle_elements[] = {
    {"position", false, true}, {"velocity", false, true}, {"angular_velocity", false, true},
    {"radius", false, false},  {"mass", false, false},    {"species", true, false},
    {"id", true, false}};

}  // namespace

void DemOutputWriter::save_records(H5File& into) const {
  nlohmann::json index = {{"format", records_format}};
  nlohmann::json& series = index["series"] = nlohmann::json::array();
  std::size_t k = 0;
  for (const auto& [name, s] : series_) {
    const std::string at = in_records("series/" + std::to_string(k++));
    series.push_back({{"name", name}, {"frame_dims", s.frame_dims}});
    into.write(at + "/step", s.step);
    into.write(at + "/time", s.time);
    if (!s.value.empty()) into.write(at + "/value", s.value);
  }
  nlohmann::json& statics = index["statics"] = nlohmann::json::array();
  k = 0;
  for (const auto& [name, s] : statics_) {
    const std::string at = in_records("statics/" + std::to_string(k++));
    statics.push_back({{"name", name}, {"kind", static_cast<int>(s.kind)}, {"scalar", s.scalar}});
    if (s.kind == Static::Kind::text)
      into.write_string(at, s.text);
    else if (s.kind == Static::Kind::integer)
      into.write(at, s.ints);
    else
      into.write(at, s.reals);
  }
  nlohmann::json& attributes = index["attributes"] = nlohmann::json::array();
  for (const auto& [key, a] : attributes_)
    attributes.push_back(
        {{"object", key.first}, {"name", key.second}, {"is_text", a.is_text}, {"text", a.text}, {"value", a.value}});
  // The snapshots live in the output file only (they can be large): copied from it as they are.
  nlohmann::json& snapshots = index["snapshots"] = nlohmann::json::object();
  for (const auto& [group, count] : snapshot_counts_) {
    snapshots[group] = count;
    const std::string base = "/particles/" + group;
    for (const ParticleElement& e : particle_elements) {
      const std::string source = base + "/" + e.name + "/value";
      if (!file_->exists(source)) continue;
      const std::string target = in_records("particles/" + group + "/" + e.name);
      std::vector<std::size_t> dims;
      if (e.integer) {
        const auto values = file_->read_ints(source, &dims);
        into.write(target, values, dims);
      } else {
        const auto values = file_->read_doubles(source, &dims);
        into.write(target, values, dims);
      }
    }
  }
  into.write_string(in_records("index"), index.dump());
}

bool DemOutputWriter::restore_records(const H5File& from) {
  if (!from.exists(in_records("index"))) return false;
  auto broken = [&](const std::string& what) {
    return InputError(from.path() + ": checkpoint " + records_root + ": " + what);
  };
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(from.read_string(in_records("index")));
  } catch (const nlohmann::json::exception& e) {
    throw broken(std::string("index is not JSON (") + e.what() + ")");
  }
  if (index.value("format", 0) != records_format) throw broken("unknown format (expected format = 1)");
  try {
    series_.clear();
    std::size_t k = 0;
    for (const auto& entry : index.at("series")) {
      const std::string at = in_records("series/" + std::to_string(k++));
      Series& s = series_[entry.at("name").get<std::string>()];
      s.frame_dims = entry.at("frame_dims").get<std::vector<std::size_t>>();
      s.step = from.read_ints(at + "/step");
      s.time = from.read_doubles(at + "/time");
      if (from.exists(at + "/value")) s.value = from.read_doubles(at + "/value");
      std::size_t row = 1;
      for (std::size_t d : s.frame_dims) row *= d;
      const bool elements_only = s.frame_dims == std::vector<std::size_t>{0};
      if (s.time.size() != s.step.size() || (!elements_only && s.value.size() != row * s.step.size()))
        throw broken("series " + entry.at("name").get<std::string>() + " does not hold steps x its frame shape");
    }
    statics_.clear();
    k = 0;
    for (const auto& entry : index.at("statics")) {
      const std::string at = in_records("statics/" + std::to_string(k++));
      Static& s = statics_[entry.at("name").get<std::string>()];
      s.kind = static_cast<Static::Kind>(entry.at("kind").get<int>());
      s.scalar = entry.at("scalar").get<bool>();
      if (s.kind == Static::Kind::text)
        s.text = from.read_string(at);
      else if (s.kind == Static::Kind::integer)
        s.ints = from.read_ints(at);
      else
        s.reals = from.read_doubles(at);
    }
    attributes_.clear();
    for (const auto& entry : index.at("attributes"))
      attributes_[{entry.at("object").get<std::string>(), entry.at("name").get<std::string>()}] = {
          entry.at("text").get<std::string>(), entry.at("value").get<double>(), entry.at("is_text").get<bool>()};
    snapshot_counts_.clear();
    for (const auto& [group, count] : index.at("snapshots").items()) {
      const auto frames = count.get<std::size_t>();
      snapshot_counts_[group] = frames;
      if (frames == 0) continue;
      const std::string base = "/particles/" + group;
      start_particle_group(base);
      for (const ParticleElement& e : particle_elements) {
        const std::string source = in_records("particles/" + group + "/" + e.name);
        if (!from.exists(source)) continue;
        std::vector<std::size_t> dims;
        const std::string target = base + "/" + e.name + "/value";
        // Appended frame by frame, as the run appends them, so later snapshots extend them.
        if (e.integer) {
          const auto values = from.read_ints(source, &dims);
          if (dims.size() != 2 || dims[0] != frames) throw broken(source + " does not hold its snapshot count");
          for (std::size_t t = 0; t < frames; ++t)
            file_->append(target,
                          std::vector<std::int64_t>(values.begin() + t * dims[1], values.begin() + (t + 1) * dims[1]),
                          {dims[1]});
        } else {
          const auto values = from.read_doubles(source, &dims);
          if (dims.empty() || dims[0] != frames) throw broken(source + " does not hold its snapshot count");
          std::vector<std::size_t> frame_dims(dims.begin() + 1, dims.end());
          const std::size_t row = values.size() / frames;
          for (std::size_t t = 0; t < frames; ++t)
            file_->append(target, std::vector<double>(values.begin() + t * row, values.begin() + (t + 1) * row),
                          frame_dims);
        }
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw broken(std::string("index is incomplete (") + e.what() + ")");
  }
  return true;
}

}  // namespace granseg::dem
