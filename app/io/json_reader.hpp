#pragma once
// The checked reader of the app's JSON documents: the episode log (app/recorder.cpp) and the eval
// JSON (app/eval/result_json.cpp). A JsonReader is one value of a document with its place in it
// (`seed`, `shard.count`, `trials_detail[3].eps`, `cov[1][2]`); each accessor checks the value's type
// (and range) and otherwise reports a JsonProblem naming that place and what was expected. Each
// document says the problem in its own words and throws its own exception (a log's names its line)
// through the JsonErrors it hands the reader, so one reader serves formats whose messages differ.
//
// Numbers: JSON has no NaN or infinity. A format that keeps non-finite values writes them as null
// (json_number) and reads null back as NaN (number_or_nan).
//
// Header-only, like app/io/text.hpp: the recorder (in bc_app, and compiled alone by the log's fuzz
// target) and bc_eval, which does not link bc_app, both use it.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "app/io/text.hpp"

namespace bc {

// What is wrong with one field of a document.
struct JsonProblem {
  enum class Kind {
    kMissing,     // a required key is absent
    kUnknownKey,  // a key the format does not have (JsonReader::keys)
    kWrongType,   // `expected` says what was wanted, `got` what was there
    kOutOfRange,  // a whole number outside the accepted range: `got` is its value
    kInvalid,     // any other problem, the format's own words in `message` (JsonReader::fail)
  };
  Kind kind = Kind::kInvalid;
  std::string field;     // the place: `seed`, `shard.count`, `robot[7]`
  std::string expected;  // kWrongType: "a number", "a whole number >= 0", "an array of 4 numbers"
  std::string got;       // kWrongType: "a boolean", "an array of 3"; kOutOfRange: the value, "-1"
  // kOutOfRange: the accepted [lo, hi]; empty for a value above hi (as parsed, every whole number
  // >= 0 is unsigned and is compared with hi first): both formats then name only the value.
  std::optional<std::pair<long long, long long>> range;
  std::string message;   // kInvalid
};

// A document's way of saying a problem: `throw_for` words it and throws the format's exception.
class JsonErrors {
 public:
  virtual ~JsonErrors() = default;
  [[noreturn]] void raise(const JsonProblem& problem) const {
    throw_for(problem);
    std::abort();  // throw_for returned: a bug of the format, not a problem of the document
  }

 protected:
  virtual void throw_for(const JsonProblem& problem) const = 0;
};

// What a value is, for `got`: "null", "a boolean", "a string", "a number", "an array of 3", "an object".
template <class Json>
std::string describe_json(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::string: return "a string";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    case Json::value_t::array: return "an array of " + std::to_string(j.size());
    case Json::value_t::object: return "an object";
    default: return "an unsupported value";
  }
}

// A double as a JSON value: a number, or null when it is not finite (nlohmann would write null too;
// saying so here keeps the formats' rule in one place).
inline nlohmann::ordered_json json_number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// Json: nlohmann::json or nlohmann::ordered_json. Holds references: the value and `errors` must
// outlive the reader and the readers it hands out.
template <class Json>
class JsonReader {
 public:
  JsonReader(const Json& value, const JsonErrors& errors, std::string path = {})
      : value_(value), errors_(errors), path_(std::move(path)) {}

  const Json& value() const { return value_; }
  const std::string& path() const { return path_; }
  bool is_null() const { return value_.is_null(); }
  // The place of `key` in this object: `key` at the top of the document, `path.key` below it.
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  // Problems found by the caller: `message` about `field`, in the format's words.
  [[noreturn]] void fail(const std::string& field_name, const std::string& message) const {
    JsonProblem p;
    p.kind = JsonProblem::Kind::kInvalid;
    p.field = field_name;
    p.message = message;
    errors_.raise(p);
  }
  // This value is not `expected` ("an object of counts").
  [[noreturn]] void wrong_type(const std::string& expected) const {
    JsonProblem p;
    p.kind = JsonProblem::Kind::kWrongType;
    p.field = path_;
    p.expected = expected;
    p.got = describe_json(value_);
    errors_.raise(p);
  }

  // Whether this is an object with `key`.
  bool has(const std::string& key) const { return value_.is_object() && value_.contains(key); }

  // The member `key` of this object. Problems: this is not an object (here), `key` is absent (there).
  JsonReader at(const std::string& key) const {
    if (!value_.is_object()) wrong_type("an object");
    const auto it = value_.find(key);
    if (it == value_.end()) problem(JsonProblem::Kind::kMissing, field(key));
    return JsonReader(*it, errors_, field(key));
  }
  // Element i of this array, `path[i]`; the caller has checked that it is an array of more than i.
  JsonReader item(std::size_t i) const { return JsonReader(value_[i], errors_, path_ + "[" + std::to_string(i) + "]"); }

  // This object has every `required` key and no key outside `required` and `optional`: the first
  // absent one in the order given, else the first unknown one in the document's order, is the problem.
  void keys(std::initializer_list<const char*> required, std::initializer_list<const char*> optional = {}) const {
    keys<std::initializer_list<const char*>, std::initializer_list<const char*>>(required, optional);
  }
  // The same for any ranges of names (a table's).
  template <class Required, class Optional = std::initializer_list<const char*>>
  void keys(const Required& required, const Optional& optional = {}) const {
    if (!value_.is_object()) wrong_type("an object");
    std::set<std::string> known;
    for (const char* k : required) {
      known.insert(k);
      if (!value_.contains(k)) problem(JsonProblem::Kind::kMissing, field(k));
    }
    for (const char* k : optional) known.insert(k);
    for (auto it = value_.begin(); it != value_.end(); ++it) {
      if (!known.count(it.key())) problem(JsonProblem::Kind::kUnknownKey, field(printable(it.key(), 60)));
    }
  }

  double number() const {
    if (!value_.is_number()) wrong_type("a number");
    return value_.template get<double>();
  }
  // A number, with null standing for a value that was not finite (NaN).
  double number_or_nan() const { return value_.is_null() ? std::numeric_limits<double>::quiet_NaN() : number(); }
  // A number, or nothing for null (a value that is undefined).
  std::optional<double> number_or_null() const {
    if (value_.is_null()) return std::nullopt;
    if (!value_.is_number()) wrong_type("a number or null");
    return value_.template get<double>();
  }
  // A whole number in [lo, hi] (hi >= 0).
  long long integer(long long lo, long long hi) const {
    long long v = 0;
    if (value_.is_number_unsigned()) {
      const auto u = value_.template get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) out_of_range(std::to_string(u), std::nullopt);
      v = static_cast<long long>(u);
    } else if (value_.is_number_integer()) {
      v = value_.template get<long long>();
    } else {
      wrong_type("a whole number");
    }
    if (v < lo || v > hi) out_of_range(std::to_string(v), std::make_pair(lo, hi));
    return v;
  }
  std::uint64_t unsigned64() const {
    if (!value_.is_number_unsigned()) wrong_type("a whole number >= 0");
    return value_.template get<std::uint64_t>();
  }
  bool boolean() const {
    if (!value_.is_boolean()) wrong_type("true or false");
    return value_.template get<bool>();
  }
  std::string text() const {
    if (!value_.is_string()) wrong_type("a string");
    return value_.template get<std::string>();
  }

 private:
  [[noreturn]] void problem(JsonProblem::Kind kind, const std::string& field_name) const {
    JsonProblem p;
    p.kind = kind;
    p.field = field_name;
    errors_.raise(p);
  }
  [[noreturn]] void out_of_range(const std::string& value, std::optional<std::pair<long long, long long>> range) const {
    JsonProblem p;
    p.kind = JsonProblem::Kind::kOutOfRange;
    p.field = path_;
    p.got = value;
    p.range = range;
    errors_.raise(p);
  }

  const Json& value_;
  const JsonErrors& errors_;
  std::string path_;
};

}  // namespace bc
