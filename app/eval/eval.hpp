#pragma once
// The commands `balloon eval` and `balloon eval merge` (docs/evaluation.md, docs/eval-format.md):
// their input checked before any work, the runner (runner.hpp) or the merge (merge.hpp) run, the
// summary (report.hpp) printed and the outputs written, each whole or not at all: the JSON
// (result_json.hpp), the CSV (result_csv.hpp), the paper table (paper_table.hpp) and the plot
// (plot.hpp). The options are parsed in app/cli.cpp.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "app/eval/runner.hpp"
#include "engine/scene.hpp"

namespace bc {

struct EvalOptions : eval::RunnerOptions {
  std::string scene_path;            // scene file; when empty, `scene` is evaluated as given
  Scene scene;                       // used only when scene_path is empty (tests: paper_scene())
  std::string json_path;             // empty: no JSON
  std::string csv_path;              // empty: no CSV
  std::string table_path;            // empty: none; .md (Markdown) or .tex (LaTeX): paper_table.hpp
  std::string plot_path;             // empty: no plot; must end in .png
  bool force = false;                // overwrite existing outputs
  bool progress = false;             // a progress bar with an ETA on `err` (the CLI: stderr is a terminal)
};

struct MergeOptions {
  std::vector<std::string> shard_paths;  // JSON files written by `balloon eval --shard I/N --json F`
  std::string json_path;             // the merged JSON; empty: none
  std::string csv_path;              // empty: none
  std::string table_path;            // empty: none; .md or .tex
  std::string plot_path;             // empty: none; must end in .png
  bool force = false;
};

// Exit codes: 0 done; 1 a runtime failure (an episode threw, a write failed); 2 bad input (scene,
// planner, trial count, shard, an output that exists or cannot be written, mismatched shards);
// 130 interrupted (the completed trials are written, marked "interrupted": true).
// The table goes to `out`; errors (one line each) and the progress bar to `err`.
int eval_command(const EvalOptions& options, std::ostream& out, std::ostream& err);
int eval_merge_command(const MergeOptions& options, std::ostream& out, std::ostream& err);
int eval_merge_command(const std::vector<std::string>& shard_paths, const std::string& json_path, bool force,
                       std::ostream& out, std::ostream& err);

namespace eval {

// Parses `I/N` (0 <= I < N, decimal) for --shard; returns the problem as text, or nothing.
std::optional<std::string> parse_shard(const std::string& text, int& index, int& count);
// Parses `K:D` (decimal, D >= 1) for --redraw: the noise of every episode redrawn from tick K with
// draw D; returns the problem as text, or nothing. K is checked against the scene's ticks later.
std::optional<std::string> parse_redraw(const std::string& text, NoiseRedraw& redraw);
// Splits a comma-separated planner list (`naive,ekf-pf`); checks each name and rejects repeats.
std::optional<std::string> parse_planner_list(const std::string& text, std::vector<std::string>& planners);

}  // namespace eval
}  // namespace bc
