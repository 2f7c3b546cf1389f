#include "dem/run_resume.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "dem/dem_run.hpp"

namespace granseg::dem {

namespace {

// The case with the keys a resumed run may change removed: those of the output that do not shape
// the records (checkpoint, lammps_dump, progress), or with `physics_only` everything but the
// physics of the state (seed and the dem block without run, threads, stability and output).
Json reduced_case(const Json& resolved, bool physics_only) {
  Json out;
  if (resolved.contains("seed")) out["seed"] = resolved["seed"];
  if (resolved.contains("dem") && resolved["dem"].is_object()) out["dem"] = resolved["dem"];
  Json& dem = out["dem"];
  if (!dem.is_object()) dem = Json::object();
  if (physics_only) {
    for (const char* key : {"run", "threads", "stability", "output"}) dem.erase(key);
    return out;
  }
  Json output = dem.contains("output") ? dem["output"] : Json::object();
  for (const char* key : {"checkpoint", "lammps_dump", "progress"}) output.erase(key);
  return Json{{"output", output}};
}

// The first JSON pointer at which `a` and `b` differ, with both values ("" when equal).
std::string first_difference(const Json& a, const Json& b, const std::string& prefix) {
  const Json patch = Json::diff(a, b);
  if (patch.empty()) return "";
  const std::string pointer = patch.front()["path"].get<std::string>();
  const Json::json_pointer p(pointer);
  auto value = [&](const Json& doc) { return doc.contains(p) ? doc.at(p).dump() : std::string("(absent)"); };
  return prefix + pointer + " = " + value(b) + " in the case, " + value(a) + " in the checkpoint";
}

}  // namespace

bool same_physics(const Json& stored, const Json& current) {
  return first_difference(reduced_case(stored, true), reduced_case(current, true), "").empty();
}

std::string first_output_difference(const Json& stored, const Json& current) {
  return first_difference(reduced_case(stored, false), reduced_case(current, false), "/dem");
}

void require_same_physics(const Json& stored, const Json& current, const std::string& checkpoint) {
  const std::string differs = first_difference(reduced_case(stored, true), reduced_case(current, true), "");
  if (differs.empty()) return;
  throw InputError("--resume " + checkpoint + ": " + differs +
                   "; a resumed run may change only /dem/run, /dem/threads, /dem/stability and /dem/output");
}

std::int64_t checkpoint_step_if_continuing(const std::string& checkpoint, const Json& resolved_case) {
  const H5File file = H5File::open_read(checkpoint);
  if (!file.exists("/checkpoint/clock")) throw InputError(checkpoint + ": not a granseg DEM checkpoint");
  const Json stored = read_stamped_case(file);
  if (!same_physics(stored, resolved_case)) return -1;
  return file.read_ints("/checkpoint/clock").at(0);
}

}  // namespace granseg::dem
