#pragma once
// The writer of the app's JSON documents (the episode log, the eval JSON): nlohmann-json's layout,
// compact or indented as its dump() lays them out, with every double spelled by number_text
// (app/io/number_text.hpp), the one number form of the app's files. Strings are escaped by
// nlohmann, invalid UTF-8 replaced rather than rejected, so writing never throws for a string's
// content. Non-finite doubles, which JSON cannot hold, are written null (app/io/json_reader.hpp
// reads them back as NaN where a format allows it).
// Header-only, like app/io/json_reader.hpp: the recorder's fuzz target and bc_eval use it without
// bc_app.
#include <string>

#include <nlohmann/json.hpp>

#include "app/io/number_text.hpp"

namespace bc {

namespace detail {

template <typename Json>
void write_json(const Json& j, int indent, int level, std::string& out) {
  const auto newline = [&](int l) {
    if (indent < 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * l), ' ');
  };
  switch (j.type()) {
    case Json::value_t::object: {
      if (j.empty()) {
        out += "{}";
        return;
      }
      out += '{';
      bool first = true;
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!first) out += ',';
        first = false;
        newline(level + 1);
        out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace);
        out += indent < 0 ? ":" : ": ";
        write_json(it.value(), indent, level + 1, out);
      }
      newline(level);
      out += '}';
      return;
    }
    case Json::value_t::array: {
      if (j.empty()) {
        out += "[]";
        return;
      }
      out += '[';
      bool first = true;
      for (const auto& e : j) {
        if (!first) out += ',';
        first = false;
        newline(level + 1);
        write_json(e, indent, level + 1, out);
      }
      newline(level);
      out += ']';
      return;
    }
    case Json::value_t::number_float: {
      const double v = j.template get<double>();
      out += std::isfinite(v) ? number_text(v) : "null";
      return;
    }
    default:  // null, booleans, integers and strings: nlohmann's own spelling
      out += j.dump(-1, ' ', false, Json::error_handler_t::replace);
      return;
  }
}

}  // namespace detail

// The document `j`: compact with indent < 0 (one line, no spaces), else one value per line, nested
// values indented by `indent` spaces a level: the layout of nlohmann's dump(indent).
template <typename Json>
std::string json_text(const Json& j, int indent = -1) {
  std::string out;
  detail::write_json(j, indent, 0, out);
  return out;
}

}  // namespace bc
