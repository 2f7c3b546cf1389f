#pragma once
// A granseg case file: one JSON document with a schema version and one block per stage.
//   { "schema": 1, "name": "default", "seed": 1,
//     "dem": {...}, "calibration": {...}, "continuum": {...}, "report": {...} }
// Each library reads its own block through a JsonReader and never sees the others. Unknown
// top-level keys are errors; a command that does not use a block leaves it unread.
#include "common/json_input.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace granseg {

constexpr long case_schema_version = 1;

class CaseDocument {
 public:
  // Reads and checks the top level of the case file at `path`.
  static CaseDocument load(const std::string& path);
  // A case given as JSON text or object (tests, sweeps); `origin` names it in messages.
  static CaseDocument from_json(Json source, const std::string& origin);

  const std::string& name() const { return name_; }
  std::uint64_t seed() const { return seed_; }
  const std::string& origin() const { return origin_; }
  bool has_block(const std::string& block) const { return source_.contains(block); }
  // The reader of a stage's block ("/dem", "/continuum", ...); InputError when it is missing.
  JsonReader block(const std::string& block);
  // The blocks read so far with their defaults filled in, plus schema, name and seed.
  const Json& resolved() const { return resolved_; }
  const Json& source() const { return source_; }

  CaseDocument(const CaseDocument&) = delete;
  CaseDocument& operator=(const CaseDocument&) = delete;
  CaseDocument(CaseDocument&&) = default;

 private:
  CaseDocument() = default;
  Json source_;
  Json resolved_ = Json::object();
  std::string origin_;
  std::string name_;
  std::uint64_t seed_ = 1;
};

}  // namespace granseg
