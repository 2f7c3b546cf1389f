// The --set texts of `granseg sweep` turned into (pointer, values) pairs and checked against the
// base case, so that a typo is reported before any run starts (see sweep_set.hpp).
#include "continuum/sweep_set.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace granseg::continuum {

using Json = nlohmann::json;

const char* const sweep_value_syntax =
    "VALUES is START:STOP:COUNT (COUNT evenly spaced values, both ends included), "
    "log:START:STOP:COUNT (COUNT log-spaced values, START and STOP > 0), or V1,V2,... (the values listed)";

namespace {

// Far beyond any useful sweep, and small enough that the result table always fits in memory.
constexpr double max_points = 1e7;
constexpr long max_values_per_set = 1000000;

[[noreturn]] void bad_set(const std::string& set, const std::string& why) {
  throw InputError("--set '" + set + "': " + why);
}

double parse_number(const std::string& set, const std::string& token) {
  double value = 0.0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (!token.empty() && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  if (token.empty() || error != std::errc() || end != last) bad_set(set, "'" + token + "' is not a number");
  if (!std::isfinite(value)) bad_set(set, "'" + token + "' is not a finite number");
  return value;
}

long parse_count(const std::string& set, const std::string& token) {
  long count = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), count);
  if (token.empty() || error != std::errc() || end != token.data() + token.size() || count < 1 ||
      count > max_values_per_set) {
    bad_set(set, "COUNT must be an integer in [1, " + std::to_string(max_values_per_set) + "], got '" + token + "'");
  }
  return count;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

std::vector<double> parse_values(const std::string& set, const std::string& text) {
  if (text.empty()) bad_set(set, "no values after '='; " + std::string(sweep_value_syntax));
  std::vector<std::string> parts = split(text, ':');
  const bool log_spacing = parts.size() == 4 && parts[0] == "log";
  if (log_spacing) parts.erase(parts.begin());
  if (parts.size() == 3) {
    const double start = parse_number(set, parts[0]);
    const double stop = parse_number(set, parts[1]);
    const long count = parse_count(set, parts[2]);
    if (log_spacing && !(start > 0.0 && stop > 0.0)) bad_set(set, "log spacing needs START > 0 and STOP > 0");
    if (count == 1 && start != stop) bad_set(set, "COUNT 1 needs START == STOP (or give the one value alone)");
    std::vector<double> values(static_cast<std::size_t>(count));
    for (long k = 0; k < count; ++k) {
      const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
      values[static_cast<std::size_t>(k)] =
          log_spacing ? std::exp(std::log(start) + s * (std::log(stop) - std::log(start))) : start + s * (stop - start);
    }
    values.back() = stop;  // the end point exactly as written, free of rounding in the spacing
    return values;
  }
  if (parts.size() != 1) bad_set(set, "cannot read '" + text + "'; " + std::string(sweep_value_syntax));
  std::vector<double> values;
  for (const auto& token : split(text, ',')) values.push_back(parse_number(set, token));
  return values;
}

// Whether `doc` has the key `p`. Json::contains throws instead of answering false for an array
// token that is no index (an empty token as in /continuum/segregation//S, or more digits than
// size_t holds): such a pointer names no key of the case.
bool holds(const Json& doc, const Json::json_pointer& p) {
  try {
    return doc.contains(p);
  } catch (const Json::exception&) {
    return false;
  }
}

// A pointer the sweep may vary: inside /continuum (the only block a sweep runs) and naming a
// number, either written in the case or filled in as a default (then its resolved value is copied
// into the base case, so that every point starts from the same document the base run read).
void check_pointer(const std::string& set, const std::string& pointer, Json& base, const Json& resolved) {
  Json::json_pointer parsed;
  try {
    parsed = Json::json_pointer(pointer);
  } catch (const Json::exception&) {
    bad_set(set, "'" + pointer + "' is not a JSON pointer (it starts with '/', e.g. /continuum/segregation/0/S)");
  }
  if (pointer.rfind("/continuum/", 0) != 0) {
    bad_set(set, "a sweep varies keys of the continuum block; '" + pointer + "' does not start with /continuum/");
  }
  if (!holds(base, parsed)) {
    if (!holds(resolved, parsed)) {
      std::string hint;
      const Json::json_pointer parent = parsed.parent_pointer();
      if (holds(resolved, parent) && resolved.at(parent).is_object()) {
        std::vector<std::string> keys;
        for (const auto& item : resolved.at(parent).items()) keys.push_back(item.key());
        const std::string close = closest_name(parsed.back(), keys);
        if (!close.empty()) hint = " (did you mean " + (parent / close).to_string() + "?)";
      }
      bad_set(set, pointer + " is not a key of the case" + hint);
    }
    base[parsed] = resolved.at(parsed);
  }
  const Json& value = base.at(parsed);
  if (!value.is_number()) bad_set(set, pointer + " holds " + describe_value(value) + " in the case, not a number");
}

}  // namespace

SweepParameter parse_sweep_set(const std::string& set, Json& base, const Json& resolved) {
  const std::size_t equals = set.find('=');
  if (equals == std::string::npos) bad_set(set, "expected POINTER=VALUES; " + std::string(sweep_value_syntax));
  SweepParameter parameter;
  parameter.pointer = set.substr(0, equals);
  check_pointer(set, parameter.pointer, base, resolved);
  parameter.values = parse_values(set, set.substr(equals + 1));
  return parameter;
}

void check_sweep_combination(const std::vector<SweepParameter>& parameters, bool list) {
  if (parameters.empty()) throw InputError("sweep: give at least one --set POINTER=VALUES");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (parameters[i].pointer == parameters[j].pointer) {
        throw InputError("--set " + parameters[i].pointer + ": given twice");
      }
    }
  }
  if (list) {
    for (const auto& p : parameters) {
      if (p.values.size() != parameters.front().values.size()) {
        throw InputError("--list: every --set needs the same number of values; " + parameters.front().pointer +
                         " has " + std::to_string(parameters.front().values.size()) + ", " + p.pointer + " has " +
                         std::to_string(p.values.size()));
      }
    }
    return;
  }
  double points = 1.0;
  for (const auto& p : parameters) points *= static_cast<double>(p.values.size());
  if (points > max_points) {
    throw InputError("sweep: the grid has " + std::to_string(static_cast<long long>(points)) +
                     " points, more than the limit of 1e7; use fewer values or --list");
  }
}

}  // namespace granseg::continuum
