#pragma once
// Provenance stamped into every output: program version, git commit (with a dirty flag), compiler,
// library versions, UTC date, and, from the caller, the seed and the resolved case with its hash.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace granseg {

std::string program_version();  // "0.1.0"
std::string git_commit();       // "abc123def456" or "abc123def456-dirty"
// What `granseg --version` prints: one "name: value" per line.
std::string version_report();
// Everything above as a JSON object, plus the UTC date of this call.
nlohmann::json provenance_json();
// FNV-1a 64-bit of a text, as 16 hex digits (case and data hashes).
std::string hash_text(const std::string& text);

}  // namespace granseg
