#include "common/output_stamp.hpp"

#include "common/errors.hpp"
#include "common/provenance.hpp"

namespace granseg {

void write_output_stamp(H5File& file, const nlohmann::json& resolved_case, std::optional<std::uint64_t> seed) {
  file.create_group("/h5md");
  file.set_attribute("/h5md", "version", "1.1");
  file.set_attribute("/h5md/creator", "name", "granseg");
  file.set_attribute("/h5md/creator", "version", program_version() + " (" + git_commit() + ")");
  file.set_attribute("/h5md/author", "name", "granseg user");
  file.write_string("/provenance/json", provenance_json().dump(2));
  const std::string case_text = resolved_case.dump(2);
  file.write_string("/parameters/case", case_text);
  file.write_string("/parameters/case_hash", hash_text(resolved_case.dump()));
  if (seed) file.write_scalar("/parameters/seed", static_cast<std::int64_t>(*seed));
}

nlohmann::json read_stamped_case(const H5File& file) {
  if (!file.exists("/parameters/case")) throw InputError(file.path() + ": no /parameters/case (not a granseg file?)");
  try {
    return nlohmann::json::parse(file.read_string("/parameters/case"));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file.path() + ": /parameters/case is not valid JSON (" + e.what() + ")");
  }
}

}  // namespace granseg
