#include "engine/scene_yaml.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <system_error>

namespace bc {

std::optional<std::string> near_miss(const std::string& got, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& k : known) {
    const std::size_t d = scene_yaml::edit_distance(got, k);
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

namespace scene_yaml {

std::string printable(const std::string& s, std::size_t max_len) {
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

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string num(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }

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

std::vector<YAML::Node> items(const YAML::Node& seq) {
  std::vector<YAML::Node> out;
  for (auto it = seq.begin(); it != seq.end(); ++it) out.push_back(*it);
  return out;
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

namespace {

constexpr double kPi = 3.14159265358979323846;

Pos pos_of_mark(const YAML::Mark& m) {
  if (m.is_null() || m.line < 0 || m.column < 0) return {};
  return {m.line + 1, m.column + 1};
}

Pos pos_of(const YAML::Node& n) { return pos_of_mark(n.Mark()); }

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// ` (did you mean 'x'?)` for a near miss, else the list of names.
std::string suggest(const std::string& got, const std::vector<const char*>& known) {
  if (const auto best = near_miss(got, std::vector<std::string>(known.begin(), known.end())))
    return "(did you mean '" + *best + "'?)";
  std::string list;
  for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  return "(expected one of: " + list + ")";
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

}  // namespace

Pos pos_or(const YAML::Node& n, Pos fallback) {
  const Pos p = pos_of(n);
  return p.line == 0 ? fallback : p;
}

void Reader::fail(Pos p, const std::string& field, const std::string& problem) const {
  throw SceneError(source_, p.line, p.column, field, problem);
}

YAML::Node Reader::document(const std::string& text) const {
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
  return root;
}

// NUL and other control bytes, and invalid UTF-8, with the position of the first one.
void Reader::check_bytes(const std::string& text) const {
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

Entries Reader::entries(const YAML::Node& n, Pos pos, const std::string& path,
                        std::initializer_list<const char*> known, const std::string& expected) const {
  return entries(n, pos, path, std::vector<const char*>(known), expected);
}

Entries Reader::entries(const YAML::Node& n, Pos pos, const std::string& path, const std::vector<const char*>& known,
                        const std::string& expected) const {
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

const Entry& Reader::required(const Entries& m, const std::string& parent, const char* key,
                              const std::string& expected) const {
  const Entry* e = m.find(key);
  if (e == nullptr)
    fail({}, join(parent, key),
         std::string("missing required key ") +
             (parent.empty() ? "at the top level" : "in '" + parent + "'") + " (expected " +
             expected + ")");
  return *e;
}

std::string Reader::range_text(Range r) {
  switch (r) {
    case Range::kAny:
      return "";
    case Range::kPositive:
      return " > 0";
    case Range::kNonNegative:
      return " >= 0";
    case Range::kUnit:
      return " in [0, 1]";
    case Range::kOneTurn:
      return " in [-2 pi, 2 pi]";
  }
  return "";
}

bool Reader::in_range(double v, Range r) {
  switch (r) {
    case Range::kAny:
      return true;
    case Range::kPositive:
      return v > 0.0;
    case Range::kNonNegative:
      return v >= 0.0;
    case Range::kUnit:
      return v >= 0.0 && v <= 1.0;
    case Range::kOneTurn:
      return std::abs(v) <= 2.0 * kPi;
  }
  return false;
}

std::string Reader::number_text(Range r, const char* unit) {
  return "a number" + range_text(r) + (unit[0] ? std::string(", ") + unit : std::string());
}

double Reader::number(const YAML::Node& n, Pos pos, const std::string& field,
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

double Reader::number(const Entry& e, Range r, const char* unit) const {
  const std::string expected = number_text(r, unit);
  const double v = number(e.value, e.pos, e.field, expected);
  if (!in_range(v, r))
    fail(e.pos, e.field, "out of range: " + num(v) + " (expected " + expected + ")");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> Reader::vec(const Entry& e, const char* shape, Range r,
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

template Eigen::Matrix<double, 2, 1> Reader::vec<2>(const Entry&, const char*, Range,
                                                   const char*) const;
template Eigen::Matrix<double, 4, 1> Reader::vec<4>(const Entry&, const char*, Range,
                                                   const char*) const;

bool Reader::boolean(const Entry& e) const {
  bool v = false;
  if (!e.value.IsScalar() || e.value.Tag() != "?" || !is_bool(e.value.Scalar(), &v))
    fail(e.pos, e.field, "wrong type: got " + describe(e.value) + " (expected true or false)");
  return v;
}

std::string Reader::string_value(const Entry& e, const std::string& expected) const {
  if (!e.value.IsScalar())
    fail(e.pos, e.field, "wrong type: got " + describe(e.value) + " (expected " + expected + ")");
  return e.value.Scalar();
}

std::size_t Reader::word(const Entry& e, const char* what,
                         const std::vector<std::string>& words) const {
  // "a or b", "a, b or c"
  std::string expected;
  for (std::size_t i = 0; i < words.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  const std::string got = string_value(e, expected);
  for (std::size_t i = 0; i < words.size(); ++i)
    if (got == words[i]) return i;
  // A word within two edits of a known one is suggested (the last such, should two be that close).
  std::string hint = "(expected " + expected + ")";
  for (const std::string& w : words)
    if (edit_distance(got, w) <= 2) hint = "(did you mean '" + w + "'? expected " + expected + ")";
  fail(e.pos, e.field, std::string("unknown ") + what + " '" + printable(got) + "' " + hint);
}

}  // namespace scene_yaml
}  // namespace bc
