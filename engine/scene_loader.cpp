#include "engine/scene_loader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <system_error>
#include <vector>

namespace bc {
namespace {

// A scene is a page of text; anything far larger is a wrong file, not a scene.
constexpr std::size_t kMaxSceneBytes = std::size_t{1} << 20;
// Scene::ticks() returns an int, and an episode of 10^7 ticks is already hours of simulation.
constexpr double kMaxTicks = 1e7;
// Box2D is tuned for bodies of 0.1 to 10 m; a world beyond a kilometre is a units mistake.
constexpr double kMaxWorldSize = 1000.0;
// `duration` must be a whole number of ticks to this relative precision (0.1 is not exact in
// binary).
constexpr double kTickTolerance = 1e-9;
// Geometry checks allow touching: values like 5.8 + 0.2 land a rounding error past 6.
constexpr double kGeometryTolerance = 1e-9;  // m

// User text made safe for a one-line message: control bytes escaped, long text cut (never inside a
// UTF-8 sequence).
std::string printable(const std::string& s, std::size_t max_len = 40) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (out.size() >= max_len && (c & 0xC0u) != 0x80u) {
      out += "...";
      break;
    }
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20u || c == 0x7Fu) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

// Shortest text that reads back to the same double.
std::string fmt(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// For messages: short, and 5.8 + 0.2 shows as 6 rather than 6.000000000000001.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string num(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }

std::string fmt(const Vec2& v) { return "[" + fmt(v.x()) + ", " + fmt(v.y()) + "]"; }

// Optimal string alignment distance, case-insensitive: a swap of two neighbours (`raduis`) costs 1.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  auto same = [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) ==
           std::tolower(static_cast<unsigned char>(y));
  };
  const std::size_t w = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * w);
  for (std::size_t i = 0; i <= a.size(); ++i) d[i * w] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t v = std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1,
                                d[(i - 1) * w + j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1]))
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = v;
    }
  }
  return d[a.size() * w + b.size()];
}

}  // namespace

std::optional<std::string> near_miss(const std::string& got, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& k : known) {
    const std::size_t d = edit_distance(got, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  // A third of the name, at least one edit: `frction` -> friction, but not `a` -> dt.
  const std::size_t allowed = std::max<std::size_t>(1, std::min(got.size(), best.size()) / 3);
  if (best_d <= allowed) return best;
  return std::nullopt;
}

namespace {

// ` (did you mean 'x'?)` for a near miss, else the list of names.
std::string suggest(const std::string& got, std::initializer_list<const char*> known) {
  if (const auto best = near_miss(got, std::vector<std::string>(known.begin(), known.end())))
    return "(did you mean '" + *best + "'?)";
  std::string list;
  for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  return "(expected one of: " + list + ")";
}

struct Pos {
  int line = 0;    // 1-based; 0 when none
  int column = 0;  // 1-based; 0 when none
};

Pos pos_of_mark(const YAML::Mark& m) {
  if (m.is_null() || m.line < 0 || m.column < 0) return {};
  return {m.line + 1, m.column + 1};
}

Pos pos_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.is_null() || m.line < 0 || m.column < 0) return {};
  return {m.line + 1, m.column + 1};
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      if (n.Tag() == "!") return "the quoted string \"" + printable(n.Scalar()) + "\"";
      return "'" + printable(n.Scalar()) + "'";
    case YAML::NodeType::Undefined:
      break;
  }
  return "an undefined value";
}

// The YAML 1.2 core schema's float: [-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+
// )?
bool is_yaml_number(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  auto digits = [&] {
    const std::size_t start = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i;
    return i - start;
  };
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  if (i < n && s[i] == '.') {
    ++i;
    if (digits() == 0) return false;
  } else {
    if (digits() == 0) return false;
    if (i < n && s[i] == '.') {
      ++i;
      digits();
    }
  }
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == n;
}

// .inf, .nan and their spellings that a reader would take for a number.
bool is_non_finite_word(const std::string& s) {
  std::string t;
  for (const char c : s) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  return t == ".inf" || t == ".nan" || t == "inf" || t == "nan" || t == "infinity";
}

bool is_bool(const std::string& s, bool* value) {
  if (s == "true" || s == "True" || s == "TRUE") {
    *value = true;
    return true;
  }
  if (s == "false" || s == "False" || s == "FALSE") {
    *value = false;
    return true;
  }
  return false;
}

// Distance from p to the closest point of the rectangle (0 inside it).
double distance_to_rect(const Vec2& p, const Rect& r) {
  const double dx = std::max(std::abs(p.x() - r.center.x()) - 0.5 * r.size.x(), 0.0);
  const double dy = std::max(std::abs(p.y() - r.center.y()) - 0.5 * r.size.y(), 0.0);
  return std::hypot(dx, dy);
}

bool circle_inside_world(const Vec2& p, double radius, const Vec2& world) {
  const double t = kGeometryTolerance;
  return p.x() - radius >= -t && p.y() - radius >= -t && p.x() + radius <= world.x() + t &&
         p.y() + radius <= world.y() + t;
}

enum class Range { kAny, kPositive, kNonNegative, kUnit };

std::string range_text(Range r) {
  switch (r) {
    case Range::kAny:
      return "";
    case Range::kPositive:
      return " > 0";
    case Range::kNonNegative:
      return " >= 0";
    case Range::kUnit:
      return " in [0, 1]";
  }
  return "";
}

bool in_range(double v, Range r) {
  switch (r) {
    case Range::kAny:
      return true;
    case Range::kPositive:
      return v > 0.0;
    case Range::kNonNegative:
      return v >= 0.0;
    case Range::kUnit:
      return v >= 0.0 && v <= 1.0;
  }
  return false;
}

// The items of a sequence, by iteration (indexing a const node is easy to get wrong in yaml-cpp).
std::vector<YAML::Node> items(const YAML::Node& seq) {
  std::vector<YAML::Node> out;
  for (auto it = seq.begin(); it != seq.end(); ++it) out.push_back(*it);
  return out;
}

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

// Keeps where the second document starts; builds nothing.
struct DocumentCounter : YAML::EventHandler {
  int starts = 0;
  Pos second;
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++starts == 2) second = pos_of_mark(mark);
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}

  Scene load(const std::string& text) {
    check_bytes(text);
    YAML::Node root;
    try {
      // Not YAML::LoadAll: in yaml-cpp 0.7 it loops forever, allocating, on some malformed input
      // (github.com/falcosecurity/falco/issues/3281). Count at most two documents, then load one.
      DocumentCounter counter;
      std::istringstream in(text);
      YAML::Parser parser(in);
      int documents = 0;
      while (documents < 2 && parser.HandleNextDocument(counter)) ++documents;
      if (documents > 1)
        fail(counter.second, "(file)",
             "more than one YAML document (expected a single mapping of scene keys)");
      root = YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) {
      // Its message in 0.7 is a bare "bad file".
      fail(pos_of_mark(e.mark), "(yaml)",
           "nested more than " + std::to_string(e.depth()) +
               " levels deep (expected a scene, nested a few levels)");
    } catch (const YAML::Exception& e) {
      fail(pos_of_mark(e.mark), "(yaml)",
           "syntax error: " + printable(e.msg, 200) + " (expected valid YAML)");
    }
    if (root.IsNull() || !root.IsDefined())
      fail({1, 1}, "(file)", "empty file (expected a mapping of scene keys, docs/scene-format.md)");
    if (!root.IsMap())
      fail(pos_or(root, {1, 1}), "(top level)",
           "not a mapping: got " + describe(root) + " (expected a mapping of scene keys)");
    return scene(root);
  }

 private:
  [[noreturn]] void fail(Pos p, const std::string& field, const std::string& problem) const {
    throw SceneError(source_, p.line, p.column, field, problem);
  }

  static Pos pos_or(const YAML::Node& n, Pos fallback) {
    const Pos p = pos_of(n);
    return p.line == 0 ? fallback : p;
  }

  // NUL and other control bytes, and invalid UTF-8, with the position of the first one.
  void check_bytes(const std::string& text) const {
    if (text.size() > kMaxSceneBytes)
      fail({}, "(file)",
           "too large: " + std::to_string(text.size()) +
               " bytes (expected a scene file of at most 1 MiB)");
    int line = 1;
    std::size_t line_start = 0;
    const std::size_t n = text.size();
    std::size_t i = 0;
    while (i < n) {
      const auto c = static_cast<unsigned char>(text[i]);
      const Pos here{line, static_cast<int>(i - line_start) + 1};
      if (c == '\n') {
        ++line;
        line_start = i + 1;
        ++i;
        continue;
      }
      if (c < 0x80u) {
        if (c == 0) fail(here, "(file)", "binary file: NUL byte (expected UTF-8 text)");
        if ((c < 0x20u && c != '\t' && c != '\r') || c == 0x7Fu) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "0x%02x", static_cast<unsigned>(c));
          fail(here, "(file)",
               std::string("binary file: control byte ") + buf + " (expected UTF-8 text)");
        }
        ++i;
        continue;
      }
      // A multi-byte sequence: the lead byte gives its length and the smallest code point it
      // may encode (no overlong forms), surrogates and values past U+10FFFF are invalid.
      std::size_t len = 0;
      std::uint32_t cp = 0;
      std::uint32_t min_cp = 0;
      if ((c & 0xE0u) == 0xC0u) {
        len = 2;
        cp = c & 0x1Fu;
        min_cp = 0x80;
      } else if ((c & 0xF0u) == 0xE0u) {
        len = 3;
        cp = c & 0x0Fu;
        min_cp = 0x800;
      } else if ((c & 0xF8u) == 0xF0u) {
        len = 4;
        cp = c & 0x07u;
        min_cp = 0x10000;
      }
      bool ok = len != 0 && i + len <= n;
      for (std::size_t k = 1; ok && k < len; ++k) {
        const auto cc = static_cast<unsigned char>(text[i + k]);
        if ((cc & 0xC0u) != 0x80u) ok = false;
        cp = (cp << 6) | (cc & 0x3Fu);
      }
      if (ok && (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))) ok = false;
      if (!ok) fail(here, "(file)", "binary file: invalid UTF-8 (expected UTF-8 text)");
      i += len;
    }
  }

  // The pairs of a mapping, each key a known name given once.
  Entries entries(const YAML::Node& n, Pos pos, const std::string& path,
                  std::initializer_list<const char*> known, const std::string& expected) const {
    const std::string here = path.empty() ? "(top level)" : path;
    if (!n.IsMap())
      fail(pos, here, "wrong type: got " + describe(n) + " (expected " + expected + ")");
    std::vector<Entry> out;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      const Pos key_pos = pos_or(key, pos);
      if (!key.IsScalar())
        fail(key_pos, here, "a key that is " + describe(key) + " " + suggest("", known));
      const std::string& name = key.Scalar();
      const std::string field = join(path, printable(name));
      if (std::find_if(known.begin(), known.end(), [&](const char* k) { return name == k; }) ==
          known.end())
        fail(key_pos, field, "unknown key " + suggest(name, known));
      for (const Entry& prior : out) {
        if (prior.key == name)
          fail(key_pos, field,
               "duplicate key, first given at " + std::to_string(prior.key_pos.line) + ":" +
                   std::to_string(prior.key_pos.column) + " (expected each key once)");
      }
      const Pos value_pos = value.IsNull() ? key_pos : pos_or(value, key_pos);
      out.push_back(Entry{name, field, value, key_pos, value_pos});
    }
    return Entries(std::move(out));
  }

  [[noreturn]] void missing(const std::string& parent, const char* key,
                            const std::string& expected) const {
    fail({}, join(parent, key),
         std::string("missing required key ") +
             (parent.empty() ? "at the top level" : "in '" + parent + "'") + " (expected " +
             expected + ")");
  }

  const Entry& required(const Entries& m, const std::string& parent, const char* key,
                        const std::string& expected) const {
    const Entry* e = m.find(key);
    if (e == nullptr) missing(parent, key, expected);
    return *e;
  }

  static std::string number_text(Range r, const char* unit) {
    return "a number" + range_text(r) + (unit[0] ? std::string(", ") + unit : std::string());
  }

  double number(const YAML::Node& n, Pos pos, const std::string& field,
                const std::string& expected) const {
    const std::string wrong = "wrong type: got " + describe(n) + " (expected " + expected + ")";
    if (!n.IsScalar()) fail(pos, field, wrong);
    const std::string& tag = n.Tag();
    if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int") {
      if (tag == "!") fail(pos, field, wrong);
      fail(pos, field,
           "wrong type: got a value tagged '" + printable(tag) + "' (expected " + expected + ")");
    }
    const std::string& s = n.Scalar();
    if (is_non_finite_word(s))
      fail(pos, field,
           "non-finite value " + printable(s) + " (expected a finite " + expected.substr(2) + ")");
    if (!is_yaml_number(s)) fail(pos, field, wrong);
    const char* first = s.data();
    if (*first == '+') ++first;
    double v = 0.0;
    const auto r = std::from_chars(first, s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
      fail(pos, field,
           "non-finite value " + printable(s) +
               ": not representable as a double (expected a finite " + expected.substr(2) + ")");
    return v;
  }

  double number(const Entry& e, Range r, const char* unit) const {
    const std::string expected = number_text(r, unit);
    const double v = number(e.value, e.pos, e.field, expected);
    if (!in_range(v, r))
      fail(e.pos, e.field, "out of range: " + num(v) + " (expected " + expected + ")");
    return v;
  }

  // A list of exactly N numbers, each in range. shape names the items, e.g. "[x, y]".
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const Entry& e, const char* shape, Range r,
                                  const char* unit) const {
    const std::string item = number_text(r, unit);
    const std::string expected = std::string(shape) + ", " + std::to_string(N) + " numbers" +
                                 range_text(r) +
                                 (unit[0] ? std::string(", ") + unit : std::string());
    if (!e.value.IsSequence())
      fail(e.pos, e.field, "wrong type: got " + describe(e.value) + " (expected " + expected + ")");
    const std::vector<YAML::Node> list = items(e.value);
    if (list.size() != static_cast<std::size_t>(N))
      fail(e.pos, e.field,
           "wrong list length: got " + std::to_string(list.size()) +
               (list.size() == 1 ? " item" : " items") + " (expected " + expected + ")");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      const YAML::Node& item_node = list[static_cast<std::size_t>(i)];
      const std::string field = e.field + "[" + std::to_string(i) + "]";
      const Pos p = item_node.IsNull() ? e.pos : pos_or(item_node, e.pos);
      out[i] = number(item_node, p, field, item);
      if (!in_range(out[i], r))
        fail(p, field, "out of range: " + num(out[i]) + " (expected " + item + ")");
    }
    return out;
  }

  bool boolean(const Entry& e) const {
    bool v = false;
    if (!e.value.IsScalar() || e.value.Tag() != "?" || !is_bool(e.value.Scalar(), &v))
      fail(e.pos, e.field, "wrong type: got " + describe(e.value) + " (expected true or false)");
    return v;
  }

  std::string string_value(const Entry& e, const std::string& expected) const {
    if (!e.value.IsScalar())
      fail(e.pos, e.field, "wrong type: got " + describe(e.value) + " (expected " + expected + ")");
    return e.value.Scalar();
  }

  Scene scene(const YAML::Node& root) const {
    Scene s;  // Scene's defaults are the paper's values (docs/scene-format.md)
    s.source = source_;
    const Entries top = entries(root, {1, 1}, "",
                                {"name", "dt", "duration", "world", "wind", "obstacles", "robot",
                                 "balloon", "observation", "catch_radius", "contacts"},
                                "a mapping of scene keys");

    {
      const char* expected = "a non-empty name";
      const Entry& e = required(top, "", "name", expected);
      s.name = string_value(e, expected);
      if (s.name.empty())
        fail(e.pos, e.field, std::string("empty name (expected ") + expected + ")");
      for (const char c : s.name)
        if (static_cast<unsigned char>(c) < 0x20u || c == 0x7F)
          fail(e.pos, e.field,
               "control character in name \"" + printable(s.name) + "\" (expected printable text)");
    }

    const Entry& dt = required(top, "", "dt", number_text(Range::kPositive, "s per tick"));
    s.dt = number(dt, Range::kPositive, "s per tick");
    const Entry& duration = required(top, "", "duration", number_text(Range::kPositive, "s"));
    s.duration = number(duration, Range::kPositive, "s");
    {
      const double ticks = s.duration / s.dt;
      const double whole = std::round(ticks);
      const std::string expected = "a whole number of ticks of dt = " + num(s.dt) + " s";
      if (whole < 1.0)
        fail(duration.pos, duration.field,
             "shorter than one tick: " + num(s.duration) + " s (expected " + expected + ")");
      if (std::abs(s.duration - whole * s.dt) > kTickTolerance * s.duration)
        fail(duration.pos, duration.field,
             num(s.duration) + " s is " + num(ticks) + " ticks (expected " + expected +
                 ", within 1e-9 relative)");
      if (whole > kMaxTicks)
        fail(duration.pos, duration.field,
             "too long: " + num(whole) + " ticks (expected at most 1e7 ticks)");
    }

    {
      const Entry& world = required(top, "", "world", "a mapping {size: [width, height]}");
      const Entries w =
          entries(world.value, world.pos, "world", {"size"}, "a mapping {size: [width, height]}");
      const Entry& size = required(w, "world", "size", "[width, height], 2 numbers > 0, m");
      s.world_size = vec<2>(size, "[width, height]", Range::kPositive, "m");
      for (int i = 0; i < 2; ++i)
        if (s.world_size[i] > kMaxWorldSize)
          fail(size.pos, size.field,
               "out of range: " + num(s.world_size[i]) + " m (expected at most 1000 m per side)");
    }

    s.wind.center = 0.5 * s.world_size;
    Pos center_pos;
    std::string center_field = "wind.center";
    if (const Entry* wind = top.find("wind")) {
      const Entries w = entries(wind->value, wind->pos, "wind",
                                {"center", "phi", "phi_noise", "weights", "friction",
                                 "friction_law", "turbulence", "softening"},
                                "a mapping of wind keys");
      if (const Entry* e = w.find("center")) {
        s.wind.center = vec<2>(*e, "[x, y]", Range::kAny, "m");
        center_pos = e->pos;
      }
      if (const Entry* e = w.find("phi")) s.wind.phi = number(*e, Range::kAny, "");
      if (const Entry* e = w.find("phi_noise"))
        s.wind.phi_noise = number(*e, Range::kNonNegative, "relative to |phi|");
      if (const Entry* weights = w.find("weights")) {
        const Entries k = entries(weights->value, weights->pos, "wind.weights",
                                  {"circular", "central", "obstacles"},
                                  "a mapping {circular, central, obstacles}");
        if (const Entry* e = k.find("circular"))
          s.wind.w_circular = number(*e, Range::kNonNegative, "");
        if (const Entry* e = k.find("central"))
          s.wind.w_central = number(*e, Range::kNonNegative, "");
        if (const Entry* e = k.find("obstacles"))
          s.wind.w_obstacles = number(*e, Range::kNonNegative, "");
      }
      if (const Entry* e = w.find("friction"))
        s.wind.friction = number(*e, Range::kNonNegative, "1/m");
      if (const Entry* e = w.find("friction_law")) {
        const std::string law = string_value(*e, "paper or quadratic");
        if (law == "paper") {
          s.wind.friction_law = FrictionLaw::kPaper;
        } else if (law == "quadratic") {
          s.wind.friction_law = FrictionLaw::kQuadratic;
        } else {
          std::string hint = "(expected paper or quadratic)";
          for (const char* known : {"paper", "quadratic"})
            if (edit_distance(law, known) <= 2)
              hint = std::string("(did you mean '") + known + "'? expected paper or quadratic)";
          fail(e->pos, e->field, "unknown friction law '" + printable(law) + "' " + hint);
        }
      }
      if (const Entry* e = w.find("turbulence"))
        s.wind.turbulence = number(*e, Range::kNonNegative, "m/s per sqrt(s)");
      if (const Entry* e = w.find("softening"))
        s.wind.softening = number(*e, Range::kPositive, "m^2");
    }
    if (!circle_inside_world(s.wind.center, 0.0, s.world_size))
      fail(center_pos, center_field,
           "outside the world: " + num(s.wind.center) + " (expected a point in [0, " +
               num(s.world_size.x()) + "] x [0, " + num(s.world_size.y()) + "])");

    std::vector<Pos> obstacle_pos;
    {
      const char* expected = "a list of {center: [x, y], size: [width, height]}, possibly []";
      const Entry& obstacles = required(top, "", "obstacles", expected);
      if (!obstacles.value.IsSequence())
        fail(obstacles.pos, obstacles.field,
             "wrong type: got " + describe(obstacles.value) + " (expected " + expected + ")");
      const std::vector<YAML::Node> list = items(obstacles.value);
      for (std::size_t i = 0; i < list.size(); ++i) {
        const YAML::Node& item = list[i];
        const std::string path = "obstacles[" + std::to_string(i) + "]";
        const Pos p = item.IsNull() ? obstacles.pos : pos_or(item, obstacles.pos);
        const Entries o = entries(item, p, path, {"center", "size"},
                                  "a mapping {center: [x, y], size: [width, height]}");
        Rect r;
        r.center =
            vec<2>(required(o, path, "center", "[x, y], 2 numbers, m"), "[x, y]", Range::kAny, "m");
        r.size = vec<2>(required(o, path, "size", "[width, height], 2 numbers > 0, m"),
                        "[width, height]", Range::kPositive, "m");
        const double t = kGeometryTolerance;
        const Vec2 lo = r.center - 0.5 * r.size;
        const Vec2 hi = r.center + 0.5 * r.size;
        if (lo.x() < -t || lo.y() < -t || hi.x() > s.world_size.x() + t ||
            hi.y() > s.world_size.y() + t)
          fail(p, path,
               "reaches outside the world: spans [" + num(lo.x()) + ", " + num(hi.x()) + "] x [" +
                   num(lo.y()) + ", " + num(hi.y()) + "] (expected inside [0, " +
                   num(s.world_size.x()) + "] x [0, " + num(s.world_size.y()) + "])");
        s.obstacles.push_back(r);
        obstacle_pos.push_back(p);
      }
    }

    Pos base_pos, links_pos;
    if (const Entry* robot = top.find("robot")) {
      const Entries r =
          entries(robot->value, robot->pos, "robot",
                  {"base", "joints", "base_radius", "links", "max_base_accel", "max_joint_accel", "gripper"},
                  "a mapping of robot keys");
      if (const Entry* e = r.find("base")) {
        s.robot.base = vec<2>(*e, "[x, y]", Range::kAny, "m");
        base_pos = e->pos;
      }
      if (const Entry* e = r.find("joints"))
        s.robot.joints = vec<2>(*e, "[theta1, theta2]", Range::kAny, "rad");
      if (const Entry* e = r.find("base_radius"))
        s.robot.base_radius = number(*e, Range::kPositive, "m");
      if (const Entry* e = r.find("links")) {
        s.robot.links = vec<2>(*e, "[l1, l2]", Range::kPositive, "m");
        links_pos = e->pos;
      }
      if (const Entry* e = r.find("max_base_accel"))
        s.robot.max_base_accel = number(*e, Range::kPositive, "m/s^2 per axis");
      if (const Entry* e = r.find("max_joint_accel"))
        s.robot.max_joint_accel = number(*e, Range::kPositive, "rad/s^2 per joint");
      const Entry* gripper = r.find("gripper");
      if (gripper) s.robot.gripper = number(*gripper, Range::kNonNegative, "m");
      // Checked with the default gripper too: a short link 2 alone makes it too long.
      if (s.robot.gripper > s.robot.links[1]) {
        if (gripper)
          fail(gripper->pos, "robot.gripper",
               "the gripper (" + num(s.robot.gripper) + " m) is longer than link 2 (expected at most " +
                   num(s.robot.links[1]) + " m)");
        fail(links_pos, "robot.links",
             "link 2 (" + num(s.robot.links[1]) + " m) is shorter than the default gripper (expected at least " +
                 num(s.robot.gripper) + " m, or a shorter robot.gripper)");
      }
    }
    if (!circle_inside_world(s.robot.base, s.robot.base_radius, s.world_size))
      fail(base_pos, "robot.base",
           "the base (radius " + num(s.robot.base_radius) + " m at " + num(s.robot.base) +
               ") reaches outside the world (expected a base inside [0, " + num(s.world_size.x()) +
               "] x [0, " + num(s.world_size.y()) + "])");
    for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
      if (distance_to_rect(s.robot.base, s.obstacles[i]) < s.robot.base_radius - kGeometryTolerance)
        fail(base_pos, "robot.base",
             "the base (radius " + num(s.robot.base_radius) + " m at " + num(s.robot.base) +
                 ") overlaps obstacles[" + std::to_string(i) + "] at line " +
                 std::to_string(obstacle_pos[i].line) +
                 " (expected a base clear of every obstacle)");
    }

    Pos start_pos;
    if (const Entry* balloon = top.find("balloon")) {
      const Entries b = entries(balloon->value, balloon->pos, "balloon",
                                {"radius", "start", "restitution"}, "a mapping of balloon keys");
      if (const Entry* e = b.find("radius")) s.balloon.radius = number(*e, Range::kPositive, "m");
      if (const Entry* e = b.find("start")) {
        start_pos = e->pos;
        if (e->value.IsScalar() && e->value.Scalar() == "random") {
          s.balloon.start.reset();
        } else if (e->value.IsSequence()) {
          s.balloon.start = vec<4>(*e, "[x, y, vx, vy]", Range::kAny, "m and m/s");
        } else {
          std::string hint = "(expected random or [x, y, vx, vy])";
          if (e->value.IsScalar() && edit_distance(e->value.Scalar(), "random") <= 2)
            hint = "(did you mean 'random'? expected random or [x, y, vx, vy])";
          fail(e->pos, e->field, "wrong type: got " + describe(e->value) + " " + hint);
        }
      }
      if (const Entry* e = b.find("restitution"))
        s.balloon.restitution = number(*e, Range::kUnit, "");
    }
    if (s.balloon.start) {
      const Vec2 p = s.balloon.start->head<2>();
      if (!circle_inside_world(p, s.balloon.radius, s.world_size))
        fail(start_pos, "balloon.start",
             "the balloon (radius " + num(s.balloon.radius) + " m at " + num(p) +
                 ") reaches outside the world (expected a start inside [0, " +
                 num(s.world_size.x()) + "] x [0, " + num(s.world_size.y()) + "])");
      for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
        if (distance_to_rect(p, s.obstacles[i]) < s.balloon.radius - kGeometryTolerance)
          fail(start_pos, "balloon.start",
               "the balloon (radius " + num(s.balloon.radius) + " m at " + num(p) +
                   ") overlaps obstacles[" + std::to_string(i) + "] at line " +
                   std::to_string(obstacle_pos[i].line) +
                   " (expected a start clear of every obstacle)");
      }
    } else {
      // `random` draws the position in [0.5, size - 0.5] per axis.
      if (s.world_size.x() <= 1.0 || s.world_size.y() <= 1.0)
        fail(start_pos, "balloon.start",
             "random start in a world of size " + num(s.world_size) +
                 " (expected a world larger than 1 m per side, or a fixed [x, y, vx, vy])");
      if (s.balloon.radius > 0.5)
        fail(
            start_pos, "balloon.start",
            "random start with a balloon of radius " + num(s.balloon.radius) +
                " m, which can touch a wall (expected radius <= 0.5 m, or a fixed [x, y, vx, vy])");
    }

    if (const Entry* obs = top.find("observation")) {
      const Entries o =
          entries(obs->value, obs->pos, "observation", {"noise"}, "a mapping {noise}");
      if (const Entry* e = o.find("noise"))
        s.observation_noise = number(*e, Range::kNonNegative, "std. dev. per m of distance");
    }
    if (const Entry* e = top.find("catch_radius"))
      s.catch_radius = number(*e, Range::kPositive, "m");

    if (const Entry* contacts = top.find("contacts")) {
      const Entries c = entries(contacts->value, contacts->pos, "contacts",
                                {"base_obstacle", "base_wall", "base_balloon", "link_balloon",
                                 "balloon_obstacle", "balloon_wall"},
                                "a mapping of pair names to true or false");
      if (const Entry* e = c.find("base_obstacle")) s.contacts.base_obstacle = boolean(*e);
      if (const Entry* e = c.find("base_wall")) s.contacts.base_wall = boolean(*e);
      if (const Entry* e = c.find("base_balloon")) s.contacts.base_balloon = boolean(*e);
      if (const Entry* e = c.find("link_balloon")) s.contacts.link_balloon = boolean(*e);
      if (const Entry* e = c.find("balloon_obstacle")) s.contacts.balloon_obstacle = boolean(*e);
      if (const Entry* e = c.find("balloon_wall")) s.contacts.balloon_wall = boolean(*e);
    }
    return s;
  }

  std::string source_;
};

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20u || c == 0x7Fu) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string boolean_text(bool b) { return b ? "true" : "false"; }

}  // namespace

SceneError::SceneError(const std::string& file_name, int line_number, int column_number,
                       const std::string& field_name, const std::string& problem_text)
    : std::runtime_error(
          printable(file_name, std::string::npos) +
          (line_number > 0 ? ":" + std::to_string(line_number) + ":" + std::to_string(column_number)
                           : std::string()) +
          ": " + field_name + ": " + problem_text),
      file(file_name),
      line(line_number),
      column(column_number),
      field(field_name),
      problem(problem_text) {}

Scene parse_scene(const std::string& text, const std::string& source_name) {
  // The loader reports its own findings as SceneError; everything else that can escape yaml-cpp
  // or the standard library (a fuzzer will look for it) is turned into one here.
  try {
    return Loader(source_name).load(text);
  } catch (const SceneError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    const int column = e.mark.is_null() ? 0 : e.mark.column + 1;
    throw SceneError(source_name, line, column, "(yaml)",
                     "yaml-cpp: " + printable(e.msg, 200) + " (expected valid YAML)");
  } catch (const std::exception& e) {
    throw SceneError(
        source_name, 0, 0, "(file)",
        "internal error: " + printable(e.what(), 200) + " (expected a loadable scene)");
  } catch (...) {
    throw SceneError(source_name, 0, 0, "(file)",
                     "internal error: unknown exception (expected a loadable scene)");
  }
}

Scene load_scene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path, 0, 0, "(file)", "is a directory (expected a scene file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const bool exists = std::filesystem::exists(path, ec);
    throw SceneError(path, 0, 0, "(file)",
                     std::string(exists ? "cannot be read" : "no such file") +
                         " (expected a readable scene file)");
  }
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes) break;  // parse_scene reports the size
  }
  if (in.bad())
    throw SceneError(path, 0, 0, "(file)", "read error (expected a readable scene file)");
  return parse_scene(text, path);
}

std::string scene_to_yaml(const Scene& s) {
  std::ostringstream o;
  o << "# The fully resolved scene, every key written (docs/scene-format.md).\n";
  o << "name: " << quoted(s.name) << "\n";
  o << "dt: " << fmt(s.dt) << "\n";
  o << "duration: " << fmt(s.duration) << "\n";
  o << "world: {size: " << fmt(s.world_size) << "}\n";
  o << "wind:\n";
  o << "  center: " << fmt(s.wind.center) << "\n";
  o << "  phi: " << fmt(s.wind.phi) << "\n";
  o << "  phi_noise: " << fmt(s.wind.phi_noise) << "\n";
  o << "  weights: {circular: " << fmt(s.wind.w_circular) << ", central: " << fmt(s.wind.w_central)
    << ", obstacles: " << fmt(s.wind.w_obstacles) << "}\n";
  o << "  friction: " << fmt(s.wind.friction) << "\n";
  o << "  friction_law: "
    << (s.wind.friction_law == FrictionLaw::kQuadratic ? "quadratic" : "paper") << "\n";
  o << "  turbulence: " << fmt(s.wind.turbulence) << "\n";
  o << "  softening: " << fmt(s.wind.softening) << "\n";
  if (s.obstacles.empty()) {
    o << "obstacles: []\n";
  } else {
    o << "obstacles:\n";
    for (const Rect& r : s.obstacles)
      o << "  - {center: " << fmt(r.center) << ", size: " << fmt(r.size) << "}\n";
  }
  o << "robot:\n";
  o << "  base: " << fmt(s.robot.base) << "\n";
  o << "  joints: " << fmt(s.robot.joints) << "\n";
  o << "  base_radius: " << fmt(s.robot.base_radius) << "\n";
  o << "  links: " << fmt(s.robot.links) << "\n";
  o << "  max_base_accel: " << fmt(s.robot.max_base_accel) << "\n";
  o << "  max_joint_accel: " << fmt(s.robot.max_joint_accel) << "\n";
  o << "  gripper: " << fmt(s.robot.gripper) << "\n";
  o << "balloon:\n";
  o << "  radius: " << fmt(s.balloon.radius) << "\n";
  if (s.balloon.start) {
    const Vec4& z = *s.balloon.start;
    o << "  start: [" << fmt(z[0]) << ", " << fmt(z[1]) << ", " << fmt(z[2]) << ", " << fmt(z[3])
      << "]\n";
  } else {
    o << "  start: random\n";
  }
  o << "  restitution: " << fmt(s.balloon.restitution) << "\n";
  o << "observation: {noise: " << fmt(s.observation_noise) << "}\n";
  o << "catch_radius: " << fmt(s.catch_radius) << "\n";
  const ContactMatrix& c = s.contacts;
  o << "contacts:\n";
  o << "  base_obstacle: " << boolean_text(c.base_obstacle) << "\n";
  o << "  base_wall: " << boolean_text(c.base_wall) << "\n";
  o << "  base_balloon: " << boolean_text(c.base_balloon) << "\n";
  o << "  link_balloon: " << boolean_text(c.link_balloon) << "\n";
  o << "  balloon_obstacle: " << boolean_text(c.balloon_obstacle) << "\n";
  o << "  balloon_wall: " << boolean_text(c.balloon_wall) << "\n";
  return o.str();
}

}  // namespace bc
