#pragma once
// Scene files (assets/scenes/*.yaml) to Scene and back. The format and every check are documented
// in docs/scene-format.md. No yaml-cpp type escapes this header: yaml-cpp stays private to
// bc_engine.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace bc {

// Everything that can be wrong with a scene file, as one line:
//   FILE:LINE:COL: field: what is wrong (expected ...)
// or, where no position exists (a missing key, an unreadable file), `FILE: field: ...`.
// line and column are 1-based, 0 when there is no position. The column counts bytes, as yaml-cpp
// does.
struct SceneError : std::runtime_error {
  SceneError(const std::string& file_name, int line_number, int column_number,
             const std::string& field_name, const std::string& problem_text);

  std::string file;     // the source name given to parse_scene, or the path given to load_scene
  int line = 0;         // 1-based; 0 when none exists
  int column = 0;       // 1-based; 0 when none exists
  std::string field;    // dotted path of the key, e.g. `wind.phi`, `obstacles[2].size[0]`;
                        // `(file)`, `(yaml)` or `(top level)` when the problem is not one key's
  std::string problem;  // the text after `field: `, including `(expected ...)`
};

// Reads and parses a scene file; an unreadable, oversized or invalid file is a SceneError whose
// file is `path` as given.
Scene load_scene(const std::string& path);

// Parses scene text. Never throws anything but SceneError, whatever the bytes. Sets Scene::source
// to source_name.
Scene parse_scene(const std::string& text, const std::string& source_name);

// The fully resolved scene in the same schema (every key written, numbers in their shortest
// round-trip form), so that parse_scene(scene_to_yaml(s), ...) equals s in every field but source.
// Two exceptions keep the scenes written before those keys existed byte for byte: a differential
// base's keys (robot.drive, robot.heading, robot.max_turn_accel) are written for a differential
// base only (a holonomic robot's heading and max_turn_accel do not apply and do not round-trip),
// and observation.measures only when it is not `state`.
std::string scene_to_yaml(const Scene& scene);

// The name of `known` nearest to `got`, if it is a near miss: within a third of its letters (at
// least one) in optimal string alignment distance, case-insensitive (a swap of neighbours is one
// edit). The loader's "did you mean" for unknown keys, and the app's for unknown setting names.
std::optional<std::string> near_miss(const std::string& got, const std::vector<std::string>& known);

}  // namespace bc
