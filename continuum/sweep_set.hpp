#pragma once
// The --set specifications of `granseg sweep`: POINTER=VALUES, the pointer naming a numeric key of
// the continuum block (written in the case, or filled in by a default), the values written as
// START:STOP:COUNT, log:START:STOP:COUNT or V1,V2,... Every malformed text is one InputError
// "--set '<text>': <why>". Kept in the library (not the app) so that the test suite can fuzz it.
#include "continuum/sweep.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace granseg::continuum {

// The syntax of VALUES, as the help text and the messages give it.
extern const char* const sweep_value_syntax;

// Reads one --set text against the base case document `base` (its source JSON) and the resolved
// case `resolved`; a key that only `resolved` holds (a default) is copied into `base`, so that
// every point starts from the document the base run read.
SweepParameter parse_sweep_set(const std::string& set, nlohmann::json& base, const nlohmann::json& resolved);

// The --set list as a whole: at least one, no pointer twice, equal counts for --list, and a grid
// of at most 1e7 points.
void check_sweep_combination(const std::vector<SweepParameter>& parameters, bool list);

}  // namespace granseg::continuum
