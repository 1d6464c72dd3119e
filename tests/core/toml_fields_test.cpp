#include "core/toml_fields.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "tests/support/error_of.h"

namespace svx {
namespace {

using svx::testing::error_of;

TEST(TomlFields, SyntaxErrorsNameLineAndColumn) {
  const TomlFields f{"job.toml"};
  EXPECT_EQ(error_of([&] { f.parse("a = 1\nb = = 2\n"); }).rfind("job.toml:2:", 0), 0u);
  EXPECT_NE(error_of([&] { f.parse("a = 1\nb = = 2\n"); }).find("invalid TOML"), std::string::npos);
}

TEST(TomlFields, IntegersOnlyFromIntegerNodesWithinRange) {
  const TomlFields f{"t.toml"};
  const toml::table t = f.parse("a = 4e97\nb = 7\nc = -3\nd = \"7\"\n");
  EXPECT_EQ(error_of([&] { f.integer(*t.get("a"), "", "a"); }),
            "t.toml:1:5: 'a' must be an integer");
  EXPECT_EQ(f.integer(*t.get("b"), "", "b"), 7);
  EXPECT_EQ(error_of([&] { f.integer(*t.get("c"), "[x]", "c", 0); }),
            "t.toml:3:5: [x]: 'c' must be an integer ≥ 0, not -3");
  EXPECT_EQ(error_of([&] { f.integer(*t.get("b"), "", "b", 0, 3); }),
            "t.toml:2:5: 'b' must be an integer in [0, 3], not 7");
  int narrow = 1;
  EXPECT_TRUE(f.optional(t, "", "b", narrow, 0, 10));
  EXPECT_EQ(narrow, 7);
  EXPECT_FALSE(f.optional(t, "", "missing", narrow));
  EXPECT_EQ(narrow, 7);  // absent keys leave the default
  EXPECT_EQ(error_of([&] { f.optional(t, "", "d", narrow); }),
            "t.toml:4:5: 'd' must be an integer");
}

TEST(TomlFields, NumbersStringsBooleansAndTriples) {
  const TomlFields f{"t.toml"};
  const toml::table t = f.parse(
      "n = 3\nx = 2.5\ns = \"hi\"\nb = true\nv = [1, 2.5, 3]\nw = [1, 2]\nz = [1, 2.0, 3]\n");
  EXPECT_EQ(f.number(*t.get("n"), "", "n"), 3.0);
  EXPECT_EQ(f.number(*t.get("x"), "", "x"), 2.5);
  EXPECT_EQ(error_of([&] { f.number(*t.get("s"), "", "s"); }), "t.toml:3:5: 's' must be a number");
  EXPECT_EQ(f.string(*t.get("s"), "", "s"), "hi");
  EXPECT_EQ(error_of([&] { f.string(*t.get("n"), "", "n", "a path"); }),
            "t.toml:1:5: 'n' must be a path");
  EXPECT_TRUE(f.boolean(*t.get("b"), "", "b"));
  EXPECT_EQ(error_of([&] { f.boolean(*t.get("n"), "", "n"); }),
            "t.toml:1:5: 'n' must be true or false");
  EXPECT_EQ(f.numbers3(*t.get("v"), "", "v"), (std::array<double, 3>{1.0, 2.5, 3.0}));
  EXPECT_EQ(error_of([&] { f.numbers3(*t.get("w"), "", "w"); }),
            "t.toml:6:5: 'w' must be an array of 3 numbers");
  EXPECT_EQ(error_of([&] { f.integers3(*t.get("z"), "", "z", 1, 9); }),
            "t.toml:7:9: 'z' must be an integer");
}

TEST(TomlFields, UnknownAndMissingKeys) {
  const TomlFields f{"t.toml"};
  const toml::table t = f.parse("[build]\nsoler = 1\n");
  const toml::table& b = *t.get("build")->as_table();
  EXPECT_EQ(error_of([&] {
              f.reject_unknown_keys(b, "[build]", {"solver", "kind"});
            }),
            "t.toml:2:1: [build]: unknown key 'soler' (expected one of: solver, kind)");
  EXPECT_EQ(error_of([&] { f.required(b, "[build]", "kind"); }),
            "t.toml:1:1: [build]: missing key 'kind'");
}

}  // namespace
}  // namespace svx
