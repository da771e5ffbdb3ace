#include "app/eval/eval.hpp"

#include <algorithm>
#include <exception>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/draw_api.hpp"
#include "app/eval/eval_files.hpp"
#include "app/eval/merge.hpp"
#include "app/eval/paper_table.hpp"
#include "app/eval/report.hpp"
#include "app/eval/result_csv.hpp"
#include "app/eval/result_json.hpp"
#include "app/io/text.hpp"
#include "app/sim/planner_overrides.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/registry.hpp"

namespace bc {
namespace eval {

std::optional<std::string> parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  const std::string bad = "--shard: '" + text + "' is not I/N with 0 <= I < N (e.g. 0/4)";
  if (slash == std::string::npos) return bad;
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  auto number = [](const std::string& s, int& out) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    out = std::stoi(s);
    return true;
  };
  int i = 0, n = 0;
  if (!number(a, i) || !number(b, n) || n < 1 || i >= n) return bad;
  index = i;
  count = n;
  return std::nullopt;
}

std::optional<std::string> parse_redraw(const std::string& text, NoiseRedraw& redraw) {
  const auto colon = text.find(':');
  const std::string bad = "--redraw: '" + text + "' is not K:D, a tick K >= 0 and a draw D >= 1 (e.g. 40:1)";
  if (colon == std::string::npos) return bad;
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  const auto digits = [](const std::string& s, std::size_t most) {
    return !s.empty() && s.size() <= most && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(a, 9) || !digits(b, 18)) return bad;
  const std::uint64_t draw = std::stoull(b);
  if (draw < 1) return bad;
  redraw.tick = std::stoi(a);
  redraw.draw = draw;
  return std::nullopt;
}

std::optional<std::string> parse_planner_list(const std::string& text, std::vector<std::string>& planners) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string name;
  const auto& known = planner_names();
  while (std::getline(ss, name, ',')) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      return "--planners: unknown planner '" + name + "' (expected a comma-separated list of: " + join(known) + ")";
    if (std::find(out.begin(), out.end(), name) != out.end()) return "--planners: '" + name + "' is given twice";
    out.push_back(name);
  }
  if (out.empty() || (!text.empty() && text.back() == ','))
    return "--planners: empty name in '" + text + "' (expected a comma-separated list of: " + join(known) + ")";
  planners = out;
  return std::nullopt;
}

namespace {

constexpr int kOk = 0, kFailure = 1, kBadInput = 2, kInterrupted = 130;

struct Output {
  std::string path;
  const char* what;
};

// Checks every output before any work: exit 2 material.
std::optional<std::string> outputs_problem(const std::vector<Output>& outs, bool force) {
  std::set<std::string> seen;
  for (const auto& o : outs) {
    if (o.path.empty()) continue;
    if (!seen.insert(o.path).second) return o.path + ": given for two outputs";
    if (std::string(o.what) == "plot" && !has_png_extension(o.path))
      return o.path + ": the plot must be a .png file";
    if (std::string(o.what) == "table" && !table_format_of(o.path))
      return o.path + ": the table must be a .md (Markdown) or .tex (LaTeX) file";
    if (auto p = output_problem(o.path, force)) return *p;
  }
  return std::nullopt;
}

// Writes each output whole or not at all; reports each on `err`. False if one failed.
bool write_outputs(const EvalResult& r, const std::string& json, const std::string& csv, const std::string& table,
                   const std::string& plot, std::ostream& err, const std::string& who) {
  bool ok = true;
  auto text_out = [&](const std::string& path, const std::string& text) {
    if (path.empty()) return;
    if (write_text_atomically(path, text)) {
      err << "wrote " << path << "\n";
    } else {
      err << who << ": cannot write " << path << "\n";
      ok = false;
    }
  };
  text_out(json, to_json_text(r));
  text_out(csv, csv_text(r));
  if (!table.empty()) text_out(table, paper_table_text(r, *table_format_of(table)));
  if (!plot.empty()) {
    try {
      if (draw_api().write_plot(r, plot)) {
        err << "wrote " << plot << "\n";
      } else {
        err << who << ": cannot write " << plot << "\n";
        ok = false;
      }
    } catch (const std::runtime_error& e) {  // the drawing module cannot be loaded
      err << who << ": cannot write " << plot << ": " << one_line(e.what()) << "\n";
      ok = false;
    }
  }
  return ok;
}

}  // namespace
}  // namespace eval

int eval_command(const EvalOptions& o, std::ostream& out, std::ostream& err) {
  using namespace eval;
  const std::string who = "balloon eval";
  // ---- bad input, all of it before any episode runs --------------------------------------------
  if (o.trials < 1 || o.trials > kMaxTrials) {
    err << who << ": --trials: " << o.trials << " is not in [1, " << kMaxTrials << "]\n";
    return kBadInput;
  }
  if (o.jobs < 0) {
    err << who << ": --jobs: " << o.jobs << " is negative (0: one per core)\n";
    return kBadInput;
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    err << who << ": --shard: " << o.shard_index << "/" << o.shard_count << " is not I/N with 0 <= I < N\n";
    return kBadInput;
  }
  if (o.planners.empty()) {
    err << who << ": --planners: none given (expected a comma-separated list of: " << join(planner_names()) << ")\n";
    return kBadInput;
  }
  {
    std::vector<std::string> checked;
    if (auto p = parse_planner_list(join(o.planners, ","), checked)) {
      err << who << ": " << *p << "\n";
      return kBadInput;
    }
  }
  Scene scene = o.scene;
  if (!o.scene_path.empty()) {
    try {
      scene = load_scene(o.scene_path);
    } catch (const SceneError& e) {
      err << one_line(e.what()) << "\n";
      return kBadInput;
    } catch (const std::exception& e) {
      err << who << ": " << o.scene_path << ": " << one_line(e.what()) << "\n";
      return kBadInput;
    }
  }
  if (o.redraw) {
    if (const auto p = redraw_problem(*o.redraw, scene.ticks())) {
      err << who << ": --redraw: " << *p << "\n";
      return kBadInput;
    }
  }
  if (auto p = outputs_problem(
          {{o.json_path, "json"}, {o.csv_path, "csv"}, {o.table_path, "table"}, {o.plot_path, "plot"}}, o.force)) {
    err << who << ": " << *p << "\n";
    return kBadInput;
  }

  if (const auto p = overrides_problem(o.settings)) {
    err << who << ": --set: " << *p << "\n";
    return kBadInput;
  }

  // ---- the run ---------------------------------------------------------------------------------
  EvalResult r;
  try {
    r = run_evaluation(scene, o, o.progress ? &err : nullptr);
  } catch (const std::exception& e) {
    err << who << ": an episode failed: " << one_line(e.what()) << "\n";
    return kFailure;
  }
  out << table_text(r) << std::flush;
  const bool ok = write_outputs(r, o.json_path, o.csv_path, o.table_path, o.plot_path, err, who);
  if (r.interrupted) {
    err << who << ": interrupted: " << r.trials_completed() << " of "
        << shard_trials(o.trials, o.shard_index, o.shard_count).size() << " trials completed"
        << (o.json_path.empty() ? "" : " (written with \"interrupted\": true)") << "\n";
    return kInterrupted;
  }
  return ok ? kOk : kFailure;
}

int eval_merge_command(const MergeOptions& o, std::ostream& out, std::ostream& err) {
  using namespace eval;
  const std::string who = "balloon eval merge";
  if (o.shard_paths.empty()) {
    err << who << ": no shard files given\n";
    return kBadInput;
  }
  if (auto p = outputs_problem(
          {{o.json_path, "json"}, {o.csv_path, "csv"}, {o.table_path, "table"}, {o.plot_path, "plot"}}, o.force)) {
    err << who << ": " << *p << "\n";
    return kBadInput;
  }
  std::vector<EvalResult> shards;
  for (const auto& path : o.shard_paths) {
    std::string text;
    if (!read_text_file(path, text)) {
      err << who << ": " << path << ": cannot read\n";
      return kBadInput;
    }
    try {
      shards.push_back(parse_result(text, path));
    } catch (const std::exception& e) {
      err << who << ": " << one_line(e.what()) << "\n";
      return kBadInput;
    }
  }
  EvalResult merged;
  try {
    merged = merge_results(shards, o.shard_paths);
  } catch (const std::exception& e) {
    err << who << ": " << one_line(e.what()) << "\n";
    return kBadInput;
  }
  out << table_text(merged) << std::flush;
  return write_outputs(merged, o.json_path, o.csv_path, o.table_path, o.plot_path, err, who) ? kOk : kFailure;
}

int eval_merge_command(const std::vector<std::string>& shard_paths, const std::string& json_path, bool force,
                       std::ostream& out, std::ostream& err) {
  MergeOptions m;
  m.shard_paths = shard_paths;
  m.json_path = json_path;
  m.force = force;
  return eval_merge_command(m, out, err);
}

}  // namespace bc
