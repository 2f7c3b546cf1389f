#pragma once
// Looking a name up in a table of known names: the one message every "unknown name" error in
// granseg prints, with a "did you mean" hint from the closest known name by edit distance:
//   <where>: unknown <what> 'kinematik' (did you mean 'kinematic'?); known: shear_rate, kinematic
#include <string>
#include <vector>

namespace granseg {

// The closest candidate by edit distance, for "did you mean" hints (empty when none is close:
// more than a third of the name's letters, and at least 2, would have to change).
std::string closest_name(const std::string& name, const std::vector<std::string>& candidates);

// The message above; without list_known (or with no known names) the "; known: ..." part is left out.
std::string unknown_name_message(const std::string& where, const std::string& what, const std::string& name,
                                 const std::vector<std::string>& known, bool list_known = true);

// Throws InputError(unknown_name_message(...)).
[[noreturn]] void throw_unknown_name(const std::string& where, const std::string& what, const std::string& name,
                                     const std::vector<std::string>& known, bool list_known = true);

// The row of `table` whose `name` member equals `name`, else throw_unknown_name.
template <class Table>
const auto& find_named(const Table& table, const std::string& name, const std::string& what, const std::string& where) {
  for (const auto& row : table)
    if (name == row.name) return row;
  std::vector<std::string> known;
  for (const auto& row : table) known.emplace_back(row.name);
  throw_unknown_name(where, what, name, known);
}

}  // namespace granseg
