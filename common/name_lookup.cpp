#include "common/name_lookup.hpp"

#include "common/errors.hpp"

#include <algorithm>

namespace granseg {

namespace {

// Levenshtein distance, one row at a time.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(name, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

std::string unknown_name_message(const std::string& where, const std::string& what, const std::string& name,
                                 const std::vector<std::string>& known, bool list_known) {
  std::string message = where + ": unknown " + what + " '" + name + "'";
  const std::string hint = closest_name(name, known);
  if (!hint.empty()) message += " (did you mean '" + hint + "'?)";
  if (list_known && !known.empty()) {
    message += "; known: ";
    for (std::size_t k = 0; k < known.size(); ++k) message += (k ? ", " : "") + known[k];
  }
  return message;
}

void throw_unknown_name(const std::string& where, const std::string& what, const std::string& name,
                        const std::vector<std::string>& known, bool list_known) {
  throw InputError(unknown_name_message(where, what, name, known, list_known));
}

}  // namespace granseg
