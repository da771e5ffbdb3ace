// The loader's entry points: the error type, parse_scene's guarantee that nothing but a SceneError
// escapes, and reading the file. The checked YAML reader is engine/scene_yaml.cpp, the schema
// engine/scene_schema.cpp, the writer engine/scene_writer.cpp.
#include "engine/scene_loader.hpp"

#include <yaml-cpp/exceptions.h>

#include <filesystem>
#include <fstream>
#include <system_error>

#include "engine/scene_schema.hpp"
#include "engine/scene_yaml.hpp"

namespace bc {

using scene_yaml::printable;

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
    return scene_from_text(text, source_name);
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
    if (text.size() > scene_yaml::kMaxSceneBytes) break;  // parse_scene reports the size
  }
  if (in.bad())
    throw SceneError(path, 0, 0, "(file)", "read error (expected a readable scene file)");
  return parse_scene(text, path);
}

}  // namespace bc
