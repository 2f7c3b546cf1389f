#pragma once
// Checked reading of JSON case files. A JsonReader walks one JSON object: every getter validates
// type and range and records the value it resolved (default included) in a "resolved" document,
// so the fully resolved case can be written into every output. finish() rejects unknown keys
// with a "did you mean" hint. Every error names the JSON pointer and the offending value, e.g.
//   /continuum/diffusion/A: expected a number > 0, got -1
#include "common/name_lookup.hpp"

#include <nlohmann/json.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace granseg {

using Json = nlohmann::json;

// An interval constraint on a number. Factory helpers read like the message they produce.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range at_least(double v) { return {v, std::numeric_limits<double>::infinity(), false, false}; }
  static Range above(double v) { return {v, std::numeric_limits<double>::infinity(), true, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open(double a, double b) { return {a, b, true, true}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  bool contains(double v) const;
  std::string describe() const;  // "a number > 0", "a number in (0, 1)"
};

class JsonReader {
 public:
  // Reads `source` (must be an object) found at `pointer`; resolved values go to `resolved`.
  JsonReader(const Json& source, std::string pointer, Json& resolved);

  const std::string& pointer() const { return pointer_; }
  std::string pointer_of(const std::string& key) const;
  bool has(const std::string& key) const;

  double number(const std::string& key, Range range = Range::any()) const;
  double number(const std::string& key, double fallback, Range range = Range::any()) const;
  long integer(const std::string& key, long lo, long hi) const;
  long integer(const std::string& key, long fallback, long lo, long hi) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `choices`; the error lists them.
  std::string choice(const std::string& key, const std::vector<std::string>& choices,
                     std::optional<std::string> fallback = std::nullopt) const;
  // An array of numbers (at least min_size), each in range.
  std::vector<double> numbers(const std::string& key, Range range = Range::any(), std::size_t min_size = 1) const;
  // An array of numbers that must strictly increase (table abscissae).
  std::vector<double> increasing(const std::string& key, std::size_t min_size = 2) const;

  // A required / optional sub-object.
  JsonReader object(const std::string& key) const;
  std::optional<JsonReader> optional_object(const std::string& key) const;
  // A sub-object whose keys all have defaults: an absent key reads as {} (defaults recorded).
  JsonReader object_or_empty(const std::string& key) const;
  // An array of objects (at least min_size); item i is read at <key>/i and resolved in place.
  std::vector<JsonReader> objects(const std::string& key, std::size_t min_size = 1) const;
  // The raw value (for free-form parts such as tables of strings); marks the key as used.
  const Json& raw(const std::string& key) const;

  // Throws InputError for the first key that no getter asked for.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const Json& got) const;

 private:
  const Json* source_;
  std::string pointer_;
  Json* resolved_;
  std::shared_ptr<std::set<std::string>> used_;
  const Json& require(const std::string& key) const;
  void mark(const std::string& key) const { used_->insert(key); }
};

// Reads a JSON file; a syntax error names the file, line and column.
Json read_json_file(const std::string& path);

// A number as messages print it: shortest form at `precision` significant digits.
std::string format_number(double v, int precision = 12);

// A finite number as itself, anything else as null: no NaN or infinity is written as a result.
Json finite_or_null(double v);

// Text of a value for messages: numbers as written, strings quoted, long values shortened.
std::string describe_value(const Json& value);

}  // namespace granseg
