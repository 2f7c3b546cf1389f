#include "common/name_lookup.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

namespace granseg {
namespace {

struct Row {
  const char* name;
  int value;
};

TEST(NameLookup, OneMessageWithTheHintAndTheKnownNames) {
  EXPECT_EQ(unknown_name_message("/a/b", "segregation law", "kinematik", {"shear_rate", "kinematic"}),
            "/a/b: unknown segregation law 'kinematik' (did you mean 'kinematic'?); known: shear_rate, kinematic");
  // Nothing close: no hint, still the list.
  EXPECT_EQ(unknown_name_message("x", "field", "zzzzzz", {"c", "phi"}), "x: unknown field 'zzzzzz'; known: c, phi");
  EXPECT_EQ(unknown_name_message("/k/lenght", "key", "lenght", {"length"}, false),
            "/k/lenght: unknown key 'lenght' (did you mean 'length'?)");
}

TEST(NameLookup, FindNamedReturnsTheRowOrThrowsTheMessage) {
  const std::vector<Row> table = {{"hooke", 1}, {"hertz", 2}};
  EXPECT_EQ(find_named(table, "hertz", "normal law", "/dem/contact/normal").value, 2);
  try {
    find_named(table, "herz", "normal law", "/dem/contact/normal");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "/dem/contact/normal: unknown normal law 'herz' (did you mean 'hertz'?); known: hooke, hertz");
  }
}

TEST(NameLookup, ClosestNameNeedsAFewEditsAtMost) {
  EXPECT_EQ(closest_name("temprature", {"temperature", "shear_rate"}), "temperature");
  EXPECT_EQ(closest_name("abc", {"xyz"}), "");
}

}  // namespace
}  // namespace granseg
