#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <string>

#include "app/commands.hpp"
#include "app/eval/compare.hpp"
#include "app/eval/eval.hpp"
#include "app/keys.hpp"
#include "app/play.hpp"
#include "app/recorder.hpp"
#include "app/sim/planner_overrides.hpp"

#include <unistd.h>

namespace bc {
namespace {

// The options every rendering subcommand shares (run, replay, play).
struct RenderFlags {
  bool no_ring = false, no_estimate = false, no_goal = false, no_particles = false, no_plan = false, no_hud = false;

  void add(CLI::App* app, RenderOptions& r) {
    app->add_option("--png", r.png_dir, "Directory for PNG snapshots (created if missing); the final frame is always written")
        ->type_name("DIR");
    app->add_option("--png-every", r.png_every, "Also write a PNG every K ticks (0: only the final frame)")
        ->capture_default_str()
        ->type_name("K")
        ->check(CLI::Range(0, 10000000));
    app->add_option("--width", r.width, "Frame width, px (even, for H.264)")
        ->capture_default_str()
        ->type_name("PX")
        ->check(CLI::Range(64, 4096));
    app->add_option("--height", r.height, "Frame height, px (even, for H.264)")
        ->capture_default_str()
        ->type_name("PX")
        ->check(CLI::Range(64, 4096));
    app->add_option("--codec", r.codec, "Video codec: auto (H.264 avc1 if this OpenCV encodes it, else mp4v), avc1, mp4v")
        ->capture_default_str()
        ->type_name("CODEC")
        ->check(CLI::IsMember({"auto", "avc1", "mp4v"}));
    app->add_flag("--no-ring", no_ring, "Hide the observation ring and its noise scale");
    app->add_flag("--no-estimate", no_estimate, "Hide the EKF estimate and its 1-sigma ellipse");
    app->add_flag("--no-goal", no_goal, "Hide the predicted goal");
    app->add_flag("--no-particles", no_particles, "Hide the predictor's particles");
    app->add_flag("--no-plan", no_plan, "Hide the planned end-effector path");
    app->add_flag("--no-hud", no_hud, "Hide the text panel and legend");
  }

  void apply(RenderOptions& r) const {
    r.overlays.ring = !no_ring;
    r.overlays.estimate = !no_estimate;
    r.overlays.goal = !no_goal;
    r.overlays.particles = !no_particles;
    r.overlays.plan = !no_plan;
    r.overlays.hud = !no_hud;
  }
};

// --set NAME=VALUE, repeatable, on run, play and eval.
void add_set_option(CLI::App* app, std::vector<std::string>& items) {
  app->add_option("--set", items,
                  "Change a planner setting from its default, e.g. --set solver.iterations=7 (repeatable; "
                  "`balloon settings` lists them)")
      ->type_name("NAME=VALUE")
      ->allow_extra_args(false);  // one item per --set, so a typo cannot swallow what follows
}

// CLI11 reads unsigned integers with strtoull, which takes "-1" as 2^64 - 1 and "010" as octal.
bool parse_seed(const std::string& s, std::uint64_t& out) {
  if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (errno == ERANGE || end != s.c_str() + s.size()) return false;
  out = v;
  return true;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"balloon: a robot catches a balloon blown by an uncertain wind (docs/commands.md)", "balloon"};
  app.set_version_flag("--version", std::string("balloon ") + program_version());
  app.require_subcommand(1);

  // balloon scene check FILE
  CLI::App* scene = app.add_subcommand("scene", "Scene files");
  scene->require_subcommand(1);
  CLI::App* check = scene->add_subcommand("check", "Load a scene file and print a one-line summary or its first error");
  std::string check_file;
  check->add_option("FILE", check_file, "Scene file (YAML, docs/scene-format.md)")->required()->type_name("FILE");

  // balloon settings
  CLI::App* settings = app.add_subcommand("settings", "List the planner settings --set can change, with their defaults");

  // balloon run
  CLI::App* run = app.add_subcommand("run", "Run one episode; print its summary; optionally write a video, PNGs and a log");
  RunOptions ro;
  std::string seed_text = "1";
  RenderFlags run_flags;
  run->add_option("--scene", ro.scene, "Scene file (YAML, docs/scene-format.md)")->required()->type_name("FILE");
  run->add_option("--planner", ro.planner, "Planner: naive, ekf, ekf-pf, oracle")->capture_default_str()->type_name("NAME");
  run->add_option("--seed", seed_text, "Random seed, a whole number in [0, 2^64-1]")->capture_default_str()->type_name("N");
  run->add_option("--video", ro.render.video, "Write the episode as an MP4")->type_name("FILE.mp4");
  run->add_option("--log", ro.log, "Write the episode as JSON Lines (docs/recording-format.md)")->type_name("FILE.jsonl");
  run->add_flag("--particles", ro.particles, "Write the predictor's particles into the log (needed for replay to draw them)");
  run->add_flag("--quiet", ro.quiet, "Print only the summary (no notes on the outputs or the render speed)");
  run->add_flag("--json", ro.json, "Print the summary as one JSON object on stdout");
  run->add_flag("--force", ro.force, "Overwrite existing output files");
  std::vector<std::string> run_set;
  add_set_option(run, run_set);
  run_flags.add(run, ro.render);

  // balloon replay LOG
  CLI::App* replay = app.add_subcommand("replay", "Re-render a log into a video and/or PNGs, frame-identical to its run; with --from K, a what-if branch from tick K");
  ReplayOptions po;
  RenderFlags replay_flags;
  replay->add_option("LOG", po.log, "Log written by `balloon run --log`")->required()->type_name("LOG.jsonl");
  replay->add_option("--video", po.render.video, "Write an MP4")->type_name("FILE.mp4");
  replay->add_flag("--quiet", po.quiet, "Print only the log's summary");
  replay->add_flag("--force", po.force, "Overwrite existing output files");
  int replay_from = 0;
  CLI::Option* from_option =
      replay->add_option("--from", replay_from,
                         "What-if branch: re-simulate the log to tick K (checking every tick against it), then let "
                         "--planner and/or --keys go on from K")
          ->type_name("K");
  replay->add_option("--planner", po.planner, "With --from: the planner from tick K on (default: the one that ran tick K-1)")
      ->type_name("NAME");
  replay->add_option("--keys", po.keys, "With --from: a keyboard script played from tick K on (docs/keys.md)")
      ->type_name("SCRIPT");
  replay->add_option("--log", po.branch_log, "With --from: write the branch as JSON Lines")->type_name("FILE.jsonl");
  replay_flags.add(replay, po.render);

  // balloon play
  CLI::App* play = app.add_subcommand("play", "Play an episode by keys: a keyboard script headless, or live in a window (docs/keys.md)");
  play->footer("Keys (docs/keys.md):\n" + key_help());
  PlayOptions yo;
  std::string play_seed_text = "1";
  RenderFlags play_flags;
  play->add_option("--scene", yo.scene, "Scene file (YAML, docs/scene-format.md)")->required()->type_name("FILE");
  play->add_option("--seed", play_seed_text, "Random seed of the first episode (r adds 1)")->capture_default_str()->type_name("N");
  play->add_option("--planner", yo.planner, "Planner at the start: naive, ekf, ekf-pf, oracle (p cycles)")
      ->capture_default_str()
      ->type_name("NAME");
  play->add_option("--keys", yo.keys, "Keyboard script to play (docs/keys.md); headless it runs at full speed")->type_name("SCRIPT");
  play->add_option("--video", yo.render.video, "Write the (last) episode as an MP4")->type_name("FILE.mp4");
  play->add_option("--log", yo.log, "Write the (last) episode as JSON Lines, with an event line per key")->type_name("FILE.jsonl");
  play->add_flag("--particles", yo.particles, "Write the predictor's particles into the log");
  play->add_flag("--window", yo.window, "Show the episode in a window at real time, with the keys live");
  play->add_flag("--quiet", yo.quiet, "Print only the summaries");
  play->add_flag("--force", yo.force, "Overwrite existing output files");
  std::vector<std::string> play_set;
  add_set_option(play, play_set);
  play_flags.add(play, yo.render);

  // balloon eval, and balloon eval merge
  CLI::App* eval = app.add_subcommand("eval", "Evaluate planners over many seeded, paired trials (docs/evaluation.md)");
  EvalOptions eo;
  std::string eval_seed_text = "1", planners_text = "naive,ekf,ekf-pf,oracle", shard_text = "0/1";
  eval->add_option("--scene", eo.scene_path, "Scene file (YAML, docs/scene-format.md)")->type_name("FILE");
  eval->add_option("--planners", planners_text, "Comma-separated planners to compare")->capture_default_str()->type_name("LIST");
  eval->add_option("--trials", eo.trials, "Number of trials N; trial i uses seed S+i for every planner")
      ->capture_default_str()
      ->type_name("N")
      ->check(CLI::Range(1, 100000000));
  eval->add_option("--seed", eval_seed_text, "First seed S")->capture_default_str()->type_name("S");
  eval->add_option("--jobs", eo.jobs, "Worker threads (0: the number of cores); results do not depend on it")
      ->capture_default_str()
      ->type_name("J")
      ->check(CLI::Range(0, 1024));
  eval->add_option("--shard", shard_text, "Run only shard I of N (0-based): the trials i with i % N == I")
      ->capture_default_str()
      ->type_name("I/N");
  std::string redraw_text;
  CLI::Option* redraw_option =
      eval->add_option("--redraw", redraw_text,
                       "Redraw every episode's noise from tick K with draw D >= 1: the same episodes up to K, "
                       "other turbulence and observation noise after it (docs/evaluation.md)")
          ->type_name("K:D");
  eval->add_option("--json", eo.json_path, "Write the results as JSON (docs/eval-format.md)")->type_name("F.json");
  eval->add_option("--csv", eo.csv_path, "Write one row per trial and planner")->type_name("F.csv");
  eval->add_option("--table", eo.table_path, "Write the results table for a paper: Markdown (.md) or LaTeX (.tex)")
      ->type_name("F.md|F.tex");
  eval->add_option("--plot", eo.plot_path, "Write a PNG plot of epsilon and success rates")->type_name("F.png");
  eval->add_flag("--force", eo.force, "Overwrite existing output files");
  std::vector<std::string> eval_set;
  add_set_option(eval, eval_set);
  CLI::App* merge = eval->add_subcommand("merge", "Combine shard JSON files into one evaluation");
  MergeOptions mo;
  merge->add_option("SHARDS", mo.shard_paths, "JSON files written by eval --shard I/N --json")->required()->type_name("SHARD.json");
  merge->add_option("--json", mo.json_path, "Write the merged JSON")->type_name("F.json");
  merge->add_option("--csv", mo.csv_path, "Write the merged CSV")->type_name("F.csv");
  merge->add_option("--table", mo.table_path, "Write the merged results table: Markdown (.md) or LaTeX (.tex)")
      ->type_name("F.md|F.tex");
  merge->add_option("--plot", mo.plot_path, "Write the merged plot")->type_name("F.png");
  merge->add_flag("--force", mo.force, "Overwrite existing output files");
  CLI::App* compare = eval->add_subcommand("compare", "Pair two evaluations of the same scene and seeds, trial by trial");
  std::string compare_a, compare_b;
  compare->add_option("A", compare_a, "The first evaluation's JSON (eval --json)")->required()->type_name("A.json");
  compare->add_option("B", compare_b, "The second evaluation's JSON, e.g. with a setting changed")->required()->type_name("B.json");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::cerr << "balloon: " << what << " (see balloon --help)\n";
    return kExitBadInput;
  }

  if (check->parsed()) return scene_check_command(check_file, std::cout, std::cerr);
  if (settings->parsed()) {
    std::cout << settings_table();
    return kExitOk;
  }
  // --set items: one line naming the item and what was expected, before anything runs.
  const auto parse_set = [](const char* who, const std::vector<std::string>& items, std::vector<SettingOverride>& out) {
    if (const auto e = parse_overrides(items, out)) {
      std::cerr << who << ": " << *e << "\n";
      return false;
    }
    return true;
  };
  if (run->parsed()) {
    if (!parse_seed(seed_text, ro.seed)) {
      std::cerr << "balloon run: --seed: '" << seed_text << "' is not a whole number in [0, 2^64-1]\n";
      return kExitBadInput;
    }
    if (!parse_set("balloon run", run_set, ro.settings)) return kExitBadInput;
    run_flags.apply(ro.render);
    return run_command(ro, std::cout, std::cerr);
  }
  if (play->parsed()) {
    if (!parse_seed(play_seed_text, yo.seed)) {
      std::cerr << "balloon play: --seed: '" << play_seed_text << "' is not a whole number in [0, 2^64-1]\n";
      return kExitBadInput;
    }
    if (!parse_set("balloon play", play_set, yo.settings)) return kExitBadInput;
    play_flags.apply(yo.render);
    return play_command(yo, std::cout, std::cerr);
  }
  if (merge->parsed()) return eval_merge_command(mo, std::cout, std::cerr);
  if (compare->parsed()) return eval_compare_command(compare_a, compare_b, std::cout, std::cerr);
  if (eval->parsed()) {
    if (eo.scene_path.empty()) {
      std::cerr << "balloon eval: --scene is required\n";
      return kExitBadInput;
    }
    if (!parse_seed(eval_seed_text, eo.seed)) {
      std::cerr << "balloon eval: --seed: '" << eval_seed_text << "' is not a whole number in [0, 2^64-1]\n";
      return kExitBadInput;
    }
    if (const auto e = eval::parse_planner_list(planners_text, eo.planners)) {
      std::cerr << "balloon eval: --planners: " << *e << "\n";
      return kExitBadInput;
    }
    if (const auto e = eval::parse_shard(shard_text, eo.shard_index, eo.shard_count)) {
      std::cerr << "balloon eval: --shard: " << *e << "\n";
      return kExitBadInput;
    }
    if (redraw_option->count() > 0) {
      NoiseRedraw d;
      if (const auto e = eval::parse_redraw(redraw_text, d)) {
        std::cerr << "balloon eval: " << *e << "\n";
        return kExitBadInput;
      }
      eo.redraw = d;
    }
    if (!parse_set("balloon eval", eval_set, eo.settings)) return kExitBadInput;
    eo.progress = isatty(STDERR_FILENO) != 0;
    InterruptGuard guard;
    eo.stop = &interrupt_flag();
    return eval_command(eo, std::cout, std::cerr);
  }
  if (replay->parsed()) {
    if (from_option->count() > 0) po.from = replay_from;
    replay_flags.apply(po.render);
    return replay_command(po, std::cout, std::cerr);
  }
  return kExitBadInput;
}

}  // namespace bc
