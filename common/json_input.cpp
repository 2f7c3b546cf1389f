#include "common/json_input.hpp"

#include "common/errors.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace granseg {

std::string format_number(double v, int precision) {
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

Json finite_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  const bool above_lo = lo_open ? v > lo : v >= lo;
  const bool below_hi = hi_open ? v < hi : v <= hi;
  return above_lo && below_hi;
}

std::string Range::describe() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "a finite number";
  if (hi_inf) return std::string("a number ") + (lo_open ? "> " : ">= ") + format_number(lo);
  if (lo_inf) return std::string("a number ") + (hi_open ? "< " : "<= ") + format_number(hi);
  return std::string("a number in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]");
}

std::string describe_value(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

JsonReader::JsonReader(const Json& source, std::string pointer, Json& resolved)
    : source_(&source),
      pointer_(std::move(pointer)),
      resolved_(&resolved),
      used_(std::make_shared<std::set<std::string>>()) {
  if (!source.is_object()) {
    throw InputError((pointer_.empty() ? std::string("/") : pointer_) + ": expected an object, got " +
                     describe_value(source));
  }
  if (!resolved_->is_object()) *resolved_ = Json::object();
}

std::string JsonReader::pointer_of(const std::string& key) const { return pointer_ + "/" + key; }

bool JsonReader::has(const std::string& key) const { return source_->contains(key); }

void JsonReader::fail(const std::string& key, const std::string& expected, const Json& got) const {
  throw InputError(pointer_of(key) + ": expected " + expected + ", got " + describe_value(got));
}

const Json& JsonReader::require(const std::string& key) const {
  mark(key);
  auto it = source_->find(key);
  if (it == source_->end()) {
    throw InputError(pointer_of(key) + ": required key is missing");
  }
  return *it;
}

double JsonReader::number(const std::string& key, Range range) const {
  const Json& value = require(key);
  if (!value.is_number()) fail(key, range.describe(), value);
  const double v = value.get<double>();
  if (!range.contains(v)) fail(key, range.describe(), value);
  (*resolved_)[key] = v;
  return v;
}

double JsonReader::number(const std::string& key, double fallback, Range range) const {
  if (!has(key)) {
    mark(key);
    (*resolved_)[key] = fallback;
    return fallback;
  }
  return number(key, range);
}

long JsonReader::integer(const std::string& key, long lo, long hi) const {
  const Json& value = require(key);
  const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!value.is_number_integer() &&
      !(value.is_number_float() && std::floor(value.get<double>()) == value.get<double>())) {
    fail(key, expected, value);
  }
  const double v = value.get<double>();
  if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi))) fail(key, expected, value);
  (*resolved_)[key] = static_cast<long>(v);
  return static_cast<long>(v);
}

long JsonReader::integer(const std::string& key, long fallback, long lo, long hi) const {
  if (!has(key)) {
    mark(key);
    (*resolved_)[key] = fallback;
    return fallback;
  }
  return integer(key, lo, hi);
}

bool JsonReader::boolean(const std::string& key, bool fallback) const {
  mark(key);
  if (!has(key)) {
    (*resolved_)[key] = fallback;
    return fallback;
  }
  const Json& value = source_->at(key);
  if (!value.is_boolean()) fail(key, "true or false", value);
  (*resolved_)[key] = value.get<bool>();
  return value.get<bool>();
}

std::string JsonReader::string(const std::string& key) const {
  const Json& value = require(key);
  if (!value.is_string()) fail(key, "a string", value);
  (*resolved_)[key] = value;
  return value.get<std::string>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback) const {
  if (!has(key)) {
    mark(key);
    (*resolved_)[key] = fallback;
    return fallback;
  }
  return string(key);
}

std::string JsonReader::choice(const std::string& key, const std::vector<std::string>& choices,
                               std::optional<std::string> fallback) const {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  if (!has(key) && fallback) {
    mark(key);
    (*resolved_)[key] = *fallback;
    return *fallback;
  }
  const Json& value = require(key);
  if (!value.is_string()) fail(key, "one of " + list, value);
  const std::string name = value.get<std::string>();
  if (std::find(choices.begin(), choices.end(), name) == choices.end()) {
    throw_unknown_name(pointer_of(key), "name", name, choices);
  }
  (*resolved_)[key] = name;
  return name;
}

std::vector<double> JsonReader::numbers(const std::string& key, Range range, std::size_t min_size) const {
  const Json& value = require(key);
  const std::string expected = "an array of at least " + std::to_string(min_size) + " numbers";
  if (!value.is_array() || value.size() < min_size) fail(key, expected, value);
  std::vector<double> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const Json& item = value[i];
    if (!item.is_number() || !range.contains(item.get<double>())) {
      throw InputError(pointer_of(key) + "/" + std::to_string(i) + ": expected " + range.describe() + ", got " +
                       describe_value(item));
    }
    out.push_back(item.get<double>());
  }
  (*resolved_)[key] = out;
  return out;
}

std::vector<double> JsonReader::increasing(const std::string& key, std::size_t min_size) const {
  std::vector<double> out = numbers(key, Range::any(), min_size);
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (!(out[i] > out[i - 1])) {
      throw InputError(pointer_of(key) + "/" + std::to_string(i) + ": values must strictly increase, got " +
                       format_number(out[i]) + " after " + format_number(out[i - 1]));
    }
  }
  return out;
}

JsonReader JsonReader::object(const std::string& key) const {
  const Json& value = require(key);
  if (!value.is_object()) fail(key, "an object", value);
  return JsonReader(value, pointer_of(key), (*resolved_)[key]);
}

std::optional<JsonReader> JsonReader::optional_object(const std::string& key) const {
  mark(key);
  if (!has(key)) return std::nullopt;
  return object(key);
}

JsonReader JsonReader::object_or_empty(const std::string& key) const {
  static const Json empty = Json::object();
  if (has(key)) return object(key);
  mark(key);
  return JsonReader(empty, pointer_of(key), (*resolved_)[key]);
}

std::vector<JsonReader> JsonReader::objects(const std::string& key, std::size_t min_size) const {
  const Json& value = require(key);
  const std::string expected = "an array of at least " + std::to_string(min_size) + " objects";
  if (!value.is_array() || value.size() < min_size) fail(key, expected, value);
  Json& resolved_items = (*resolved_)[key];
  resolved_items = Json::array();
  for (std::size_t i = 0; i < value.size(); ++i) resolved_items.push_back(Json::object());
  std::vector<JsonReader> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.emplace_back(value[i], pointer_of(key) + "/" + std::to_string(i), resolved_items[i]);
  }
  return out;
}

const Json& JsonReader::raw(const std::string& key) const {
  const Json& value = require(key);
  (*resolved_)[key] = value;
  return value;
}

void JsonReader::finish() const {
  std::vector<std::string> known(used_->begin(), used_->end());
  for (auto it = source_->begin(); it != source_->end(); ++it) {
    if (used_->count(it.key())) continue;
    // The keys read so far are the hint's candidates, not a full list of the block's keys.
    throw_unknown_name(pointer_of(it.key()), "key", it.key(), known, false);
  }
}

Json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the byte offset into line:column, which is what an editor shows.
    const std::size_t offset = std::min<std::size_t>(e.byte, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < offset; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": invalid JSON (" + e.what() +
                     ")");
  } catch (const nlohmann::json::out_of_range& e) {
    // A number literal beyond double range (1e999): the parser reports no position.
    throw InputError(path + ": invalid JSON (" + e.what() + ")");
  }
}

}  // namespace granseg
