#include "common/case_document.hpp"

#include "common/errors.hpp"

#include <filesystem>

namespace granseg {

namespace {
const std::vector<std::string> known_blocks = {"dem", "calibration", "continuum", "report"};
}

CaseDocument CaseDocument::from_json(Json source, const std::string& origin) {
  CaseDocument doc;
  doc.source_ = std::move(source);
  doc.origin_ = origin;
  // The reader lives only for this check; blocks are re-read on demand by block().
  Json top_resolved = Json::object();
  JsonReader top(doc.source_, "", top_resolved);
  const long schema = top.integer("schema", 1, 1 << 20);
  if (schema != case_schema_version) {
    throw InputError("/schema: this granseg reads schema " + std::to_string(case_schema_version) + ", got " +
                     std::to_string(schema));
  }
  doc.name_ = top.string("name", std::filesystem::path(origin).stem().string());
  doc.seed_ = static_cast<std::uint64_t>(top.integer("seed", 1, 0, 2147483647L));
  // Marks every known block as allowed (for "did you mean") and checks that present ones are objects.
  for (const auto& block : known_blocks) top.optional_object(block);
  top.finish();
  doc.resolved_["schema"] = schema;
  doc.resolved_["name"] = doc.name_;
  doc.resolved_["seed"] = doc.seed_;
  return doc;
}

CaseDocument CaseDocument::load(const std::string& path) { return from_json(read_json_file(path), path); }

JsonReader CaseDocument::block(const std::string& block) {
  if (!source_.contains(block)) throw InputError("/" + block + ": required block is missing from " + origin_);
  return JsonReader(source_.at(block), "/" + block, resolved_[block]);
}

}  // namespace granseg
