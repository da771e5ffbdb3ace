#pragma once
// The checked YAML reader under the scene loader: yaml-cpp with positions. It turns text into one
// document (refusing bad bytes, syntax, depth and a second document), reads mappings whose keys are
// known names given once, and reads numbers, lists, booleans and words of a given list, each
// failure a SceneError at FILE:LINE:COL naming the field and what was expected. It knows no scene
// key: the schema (engine/scene_schema.cpp) names the keys and their ranges.
// Private to bc_engine: it includes yaml-cpp, which no public header may.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "engine/scene_loader.hpp"
#include "planning/model/types.hpp"

namespace bc::scene_yaml {

// A scene is a page of text; anything far larger is a wrong file, not a scene.
constexpr std::size_t kMaxSceneBytes = std::size_t{1} << 20;

// User text made safe for a one-line message: control bytes escaped, long text cut (never inside a
// UTF-8 sequence).
std::string printable(const std::string& s, std::size_t max_len = 40);

// Numbers for messages: short, and 5.8 + 0.2 shows as 6 rather than 6.000000000000001.
std::string num(double v);
std::string num(const Vec2& v);

// Optimal string alignment distance, case-insensitive: a swap of two neighbours (`raduis`) costs 1.
std::size_t edit_distance(const std::string& a, const std::string& b);

struct Pos {
  int line = 0;    // 1-based; 0 when none
  int column = 0;  // 1-based; 0 when none
};

// What a number must be, beyond finite. kOneTurn: an angle of at most one turn either way,
// |v| <= 2 pi.
enum class Range { kAny, kPositive, kNonNegative, kUnit, kOneTurn };

// What a node is, for messages: `nothing`, `a list of 2 items`, `a mapping`, `'word'`, ...
std::string describe(const YAML::Node& n);

// The items of a sequence, by iteration (indexing a const node is easy to get wrong in yaml-cpp).
std::vector<YAML::Node> items(const YAML::Node& seq);

// n's position, or fallback when it has none.
Pos pos_or(const YAML::Node& n, Pos fallback);

// One key: value pair of a mapping, checked against the known names.
struct Entry {
  std::string key;
  std::string field;  // dotted path
  YAML::Node value;
  Pos key_pos;
  Pos pos;  // of the value; of the key when the value is empty
};

class Entries {
 public:
  explicit Entries(std::vector<Entry> e) : entries_(std::move(e)) {}
  const Entry* find(const char* key) const {
    for (const Entry& e : entries_)
      if (e.key == key) return &e;
    return nullptr;
  }

 private:
  std::vector<Entry> entries_;
};

// Reads the text of one source; every failure is a SceneError naming that source.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  [[noreturn]] void fail(Pos p, const std::string& field, const std::string& problem) const;

  // The single document of `text`, a mapping.
  YAML::Node document(const std::string& text) const;

  // The pairs of a mapping, each key a known name given once. path is the mapping's dotted path
  // ("" at the top level); expected says what the mapping should be, for a value of another type.
  Entries entries(const YAML::Node& n, Pos pos, const std::string& path,
                  std::initializer_list<const char*> known, const std::string& expected) const;
  Entries entries(const YAML::Node& n, Pos pos, const std::string& path, const std::vector<const char*>& known,
                  const std::string& expected) const;

  // `key` of `m`, whose parent is the dotted path `parent`; missing, a SceneError without position.
  const Entry& required(const Entries& m, const std::string& parent, const char* key,
                        const std::string& expected) const;

  // "a number > 0, m": how a number in range r of unit `unit` is named in messages.
  static std::string number_text(Range r, const char* unit);

  // A finite number in range r; unit ("" for none) only names it in messages.
  double number(const Entry& e, Range r, const char* unit) const;

  // A list of exactly N numbers, each in range. shape names the items, e.g. "[x, y]". Defined for
  // N = 2 and 4.
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const Entry& e, const char* shape, Range r,
                                  const char* unit) const;

  bool boolean(const Entry& e) const;

  // A scalar's text, whatever it spells; expected names what it should be, for another type.
  std::string string_value(const Entry& e, const std::string& expected) const;

  // The index in `words` of the word e holds; `what` names the kind of word in messages
  // ("friction law"), and a near miss is suggested.
  std::size_t word(const Entry& e, const char* what, const std::vector<std::string>& words) const;

 private:
  void check_bytes(const std::string& text) const;
  double number(const YAML::Node& n, Pos pos, const std::string& field,
                const std::string& expected) const;
  // " > 0", " in [0, 1]", ...
  static std::string range_text(Range r);
  static bool in_range(double v, Range r);

  std::string source_;
};

}  // namespace bc::scene_yaml
