// The checked JSON reader: each accessor gives the value when its type (and range) fits, and
// otherwise one problem naming the field's place in the document and what was expected.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/io/json_reader.hpp"

namespace bc {
namespace {

// Throws the problem itself, for the tests to look at.
class Capture final : public JsonErrors {
 protected:
  void throw_for(const JsonProblem& p) const override { throw p; }
};

using Kind = JsonProblem::Kind;

const nlohmann::json kDoc = nlohmann::json::parse(R"({
  "name": "paper", "dt": 0.1, "ticks": 80, "neg": -1, "big": 18446744073709551615, "half": 2.5,
  "float_thousand": 1e3, "flag": true, "none": null,
  "shard": {"index": 1, "count": 3},
  "cov": [[1, 0], [0, "x"]],
  "list": [1, 2, 3]
})");

// The problem `f` raises; fails the test if it raises none.
template <class F>
JsonProblem problem_of(F f) {
  try {
    f();
  } catch (const JsonProblem& p) {
    return p;
  }
  ADD_FAILURE() << "no problem raised";
  return {};
}

TEST(JsonReader, ReadsValuesOfTheRightType) {
  const Capture errors;
  const JsonReader<nlohmann::json> in(kDoc, errors);
  EXPECT_EQ(in.at("name").text(), "paper");
  EXPECT_EQ(in.at("dt").number(), 0.1);
  EXPECT_EQ(in.at("ticks").number(), 80.0);  // a whole number is a number too
  EXPECT_EQ(in.at("ticks").integer(0, 100), 80);
  EXPECT_EQ(in.at("neg").integer(-5, 5), -1);
  EXPECT_EQ(in.at("big").unsigned64(), 18446744073709551615ull);
  EXPECT_TRUE(in.at("flag").boolean());
  EXPECT_TRUE(std::isnan(in.at("none").number_or_nan()));
  EXPECT_EQ(in.at("dt").number_or_nan(), 0.1);
  EXPECT_EQ(in.at("none").number_or_null(), std::nullopt);
  EXPECT_EQ(in.at("half").number_or_null(), std::optional<double>(2.5));
  EXPECT_EQ(in.at("shard").at("count").integer(1, 3), 3);
  EXPECT_TRUE(in.has("shard"));
  EXPECT_FALSE(in.has("absent"));
  EXPECT_FALSE(in.at("name").has("name"));  // not an object
}

TEST(JsonReader, NamesTheFieldByItsPlaceInTheDocument) {
  const Capture errors;
  const JsonReader<nlohmann::json> in(kDoc, errors);
  EXPECT_EQ(in.at("shard").at("count").path(), "shard.count");
  EXPECT_EQ(in.at("cov").item(1).item(0).path(), "cov[1][0]");
  EXPECT_EQ(in.at("shard").field("index"), "shard.index");
  EXPECT_EQ(in.field("seed"), "seed");

  const JsonProblem cell = problem_of([&] { in.at("cov").item(1).item(1).number(); });
  EXPECT_EQ(cell.kind, Kind::kWrongType);
  EXPECT_EQ(cell.field, "cov[1][1]");
  EXPECT_EQ(cell.expected, "a number");
  EXPECT_EQ(cell.got, "a string");

  const JsonProblem missing = problem_of([&] { in.at("shard").at("size"); });
  EXPECT_EQ(missing.kind, Kind::kMissing);
  EXPECT_EQ(missing.field, "shard.size");

  // A member of something that is not an object: the problem is the container, here.
  const JsonProblem not_object = problem_of([&] { in.at("list").at("x"); });
  EXPECT_EQ(not_object.kind, Kind::kWrongType);
  EXPECT_EQ(not_object.field, "list");
  EXPECT_EQ(not_object.expected, "an object");
  EXPECT_EQ(not_object.got, "an array of 3");
}

TEST(JsonReader, SaysWhatWasExpectedAndWhatWasThere) {
  const Capture errors;
  const JsonReader<nlohmann::json> in(kDoc, errors);
  struct Case {
    JsonProblem p;
    const char* field;
    const char* expected;
    const char* got;
  };
  const Case cases[] = {
      {problem_of([&] { in.at("flag").number(); }), "flag", "a number", "a boolean"},
      {problem_of([&] { in.at("none").number(); }), "none", "a number", "null"},  // null is NaN only if asked
      {problem_of([&] { in.at("list").number_or_null(); }), "list", "a number or null", "an array of 3"},
      {problem_of([&] { in.at("name").number_or_nan(); }), "name", "a number", "a string"},
      {problem_of([&] { in.at("half").integer(0, 10); }), "half", "a whole number", "a number"},
      {problem_of([&] { in.at("float_thousand").integer(0, 5000); }), "float_thousand", "a whole number", "a number"},
      {problem_of([&] { in.at("neg").unsigned64(); }), "neg", "a whole number >= 0", "a number"},
      {problem_of([&] { in.at("dt").boolean(); }), "dt", "true or false", "a number"},
      {problem_of([&] { in.at("shard").text(); }), "shard", "a string", "an object"},
      {problem_of([&] { in.at("name").wrong_type("an object of counts"); }), "name", "an object of counts", "a string"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.p.kind, Kind::kWrongType) << c.field;
    EXPECT_EQ(c.p.field, c.field);
    EXPECT_EQ(c.p.expected, c.expected) << c.field;
    EXPECT_EQ(c.p.got, c.got) << c.field;
  }
}

TEST(JsonReader, AWholeNumberOutsideItsRangeIsNamedWithTheValue) {
  const Capture errors;
  const JsonReader<nlohmann::json> in(kDoc, errors);
  const JsonProblem below = problem_of([&] { in.at("neg").integer(0, 10); });
  EXPECT_EQ(below.kind, Kind::kOutOfRange);
  EXPECT_EQ(below.field, "neg");
  EXPECT_EQ(below.got, "-1");
  ASSERT_TRUE(below.range.has_value());
  EXPECT_EQ(below.range->first, 0);
  EXPECT_EQ(below.range->second, 10);
  // Above: compared as unsigned, named by its value alone (even 2^64 - 1, beyond a long long).
  const JsonProblem above = problem_of([&] { in.at("ticks").integer(0, 79); });
  EXPECT_EQ(above.kind, Kind::kOutOfRange);
  EXPECT_EQ(above.got, "80");
  EXPECT_FALSE(above.range.has_value());
  EXPECT_EQ(problem_of([&] { in.at("big").integer(0, 10); }).got, "18446744073709551615");
  EXPECT_EQ(in.at("shard").at("index").integer(1, 1), 1);  // the bounds are inclusive
}

TEST(JsonReader, KeysNamesTheFirstMissingThenTheFirstUnknownKey) {
  const Capture errors;
  const nlohmann::ordered_json doc = nlohmann::ordered_json::parse(R"({"b": 1, "z\u0001": 2, "a": 3, "y": 4})");
  const JsonReader<nlohmann::ordered_json> in(doc, errors, "faults");
  in.keys({"a", "b"}, {"y", "z\x01"});  // every key known: no problem
  const JsonProblem missing = problem_of([&] { in.keys({"a", "c", "d"}, {"b", "y", "z\x01"}); });
  EXPECT_EQ(missing.kind, Kind::kMissing);
  EXPECT_EQ(missing.field, "faults.c");
  // Unknown: the first in the document's order, its bytes made printable.
  const JsonProblem unknown = problem_of([&] { in.keys({"a", "b"}); });
  EXPECT_EQ(unknown.kind, Kind::kUnknownKey);
  EXPECT_EQ(unknown.field, "faults.z\\x01");
  // A table of names (any range) does the same.
  const std::array<const char*, 3> names{"a", "b", "y"};
  EXPECT_EQ(problem_of([&] { in.keys(names); }).field, "faults.z\\x01");
}

TEST(JsonReader, FailPassesTheFormatsOwnWordsThrough) {
  const Capture errors;
  const JsonReader<nlohmann::json> in(kDoc, errors);
  const JsonProblem p = problem_of([&] { in.fail("dt", "does not match the scene's dt"); });
  EXPECT_EQ(p.kind, Kind::kInvalid);
  EXPECT_EQ(p.field, "dt");
  EXPECT_EQ(p.message, "does not match the scene's dt");
}

TEST(JsonReader, JsonNumberWritesNonFiniteValuesAsNull) {
  EXPECT_EQ(json_number(0.1).dump(), "0.1");
  EXPECT_EQ(json_number(-0.0).dump(), "-0.0");
  EXPECT_TRUE(json_number(std::nan("")).is_null());
  EXPECT_TRUE(json_number(-HUGE_VAL).is_null());
  // And the reader takes the null back as NaN.
  const Capture errors;
  const nlohmann::ordered_json a = nlohmann::ordered_json::array({json_number(HUGE_VAL), json_number(2.0)});
  const JsonReader<nlohmann::ordered_json> in(a, errors, "v");
  EXPECT_TRUE(std::isnan(in.item(0).number_or_nan()));
  EXPECT_EQ(in.item(1).number_or_nan(), 2.0);
}

}  // namespace
}  // namespace bc
