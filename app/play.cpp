#include "app/play.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "app/branch.hpp"
#include "app/commands.hpp"
#include "app/keys.hpp"
#include "app/recorder.hpp"
#include "app/draw_api.hpp"
#include "app/render_settings.hpp"
#include "app/sim/episode.hpp"
#include "app/sim/planner_overrides.hpp"
#include "app/io/text.hpp"
#include "app/window.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner.hpp"

namespace bc {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

bool& overlay_flag(Overlays& o, int number) {
  switch (number) {
    case 1: return o.ring;
    case 2: return o.estimate;
    case 3: return o.goal;
    case 4: return o.particles;
    case 5: return o.plan;
    default: return o.hud;
  }
}

std::string next_planner(const std::string& name) {
  const std::vector<std::string>& names = planner_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end() || it + 1 == names.end()) return names.front();
  return *(it + 1);
}

// The outputs of one episode, under their temporary names until commit(), and what they hold so
// far (a step back re-simulates the episode from it).
class EpisodeFiles {
 public:
  EpisodeFiles(const PlayOptions& o, const Scene& scene, const RecordingHeader& header, const RenderOptions& render) {
    history_.header = header;
    if (!o.log.empty()) {
      remove_stale_partials(o.log);
      log_file_ = std::make_unique<PendingFile>(o.log);
      log_ = std::make_unique<LogWriter>(log_file_->temp_path(), header);
    }
    frames_ = std::make_unique<FrameOutputs>(scene, render);
  }

  FrameOutputs& frames() { return *frames_; }
  void event(const KeyEvent& e) {
    if (log_) log_->write_event(e);
    history_.key_events.push_back(e);
  }
  void tick(const TickRecord& r) {
    if (log_) log_->write(r);
    frames_->push(r);
    history_.records.push_back(r);
  }
  // The header, the records of ticks 0..k-1 and the key events written so far.
  const Recording& history() const { return history_; }
  // The final state and the summary, then every file under its final name.
  void commit(const TickRecord& last, const EpisodeSummary& s) {
    if (log_) {
      log_->write(last);
      log_->write_summary(s);
      log_->close();
    }
    frames_->push(last);
    frames_->commit();
    if (log_file_) log_file_->commit();
  }
  void discard() {
    frames_->discard();
    if (log_file_) log_file_->discard();
  }

 private:
  std::unique_ptr<PendingFile> log_file_;
  std::unique_ptr<LogWriter> log_;
  std::unique_ptr<FrameOutputs> frames_;
  Recording history_;
};

// What a key taken now asks of the loop.
struct Press {
  bool tick = false;                                   // run one tick for it
  std::optional<Eigen::Vector4d> command;              // the manual command of that tick
};

class Play {
 public:
  Play(const PlayOptions& o, const Scene& scene, const KeyScript& script, std::ostream& out, std::ostream& err)
      : o_(o),
        planner_settings_(planner_settings(o.settings)),
        scene_(scene),
        script_(script),
        out_(out),
        err_(err),
        seed_(o.seed),
        planner_(o.planner),
        overlays_(o.render.overlays),
        snapshot_dir_(snapshot_dir(o)) {}
  ~Play() {
    if (files_) files_->discard();  // an exception left the episode unfinished
  }
  Play(const Play&) = delete;
  Play& operator=(const Play&) = delete;

  // Runs the whole session; returns the exit code.
  int run() {
    if (!o_.quiet && !o_.settings.empty())
      err_ << settings_note(o_.settings) << "\n";
    if (o_.branch) {
      start_branch();
    } else {
      start_episode(std::nullopt);
    }
    if (o_.window) {
      window_ = open_window("balloon play: " + scene_.name);
      if (help_) window_->set_help(key_help_lines());
    }
    std::size_t next = 0;  // the script entry being taken
    int left = script_.entries.empty() ? 0 : script_.entries.front().count;
    auto take = [&] {
      if (--left == 0 && ++next < script_.entries.size()) left = script_.entries[next].count;
    };
    while (!quit_ && !stopped()) {
      if (next < script_.entries.size()) {
        const ScriptEntry& e = script_.entries[next];
        if (e.key.empty()) {
          if (paused_ || episode_->done()) {
            // Nothing advances: the whole wait is skipped (the window shows it for its length).
            const int ticks = left;
            next += 1;
            left = next < script_.entries.size() ? script_.entries[next].count : 0;
            if (window_) idle(ticks * scene_.dt);
          } else {
            take();
            run_tick(std::nullopt);
          }
        } else {
          take();
          const Press p = press(e.key);
          if (p.tick) run_tick(p.command);
        }
        drain();
        continue;
      }
      if (!window_) {
        // The end of a script resumes a pause: the episode runs on to T.
        paused_ = false;
        if (episode_->done()) break;
        run_tick(std::nullopt);
        continue;
      }
      if (paused_ || episode_->done()) {
        idle(0.03);
      } else {
        run_tick(std::nullopt);
      }
      drain();
    }
    end_episode(false);
    window_.reset();
    return stopped() ? kExitInterrupted : kExitOk;
  }

 private:
  static bool stopped() { return interrupt_flag().load(); }

  // ---- episodes ----------------------------------------------------------------------------------
  void start_episode(const std::optional<KeyEvent>& first_event) {
    EpisodeOptions eo;
    eo.planner = planner_;
    eo.seed = seed_;
    eo.planner_settings = planner_settings_;
    eo.keep_particles = true;
    eo.measure_time = o_.window;  // a script's log must not depend on the machine's speed
    episode_ = std::make_unique<Episode>(scene_, eo);
    ++episodes_;
    RecordingHeader h;
    h.command = "play";
    h.scene = scene_;
    h.planner = planner_;
    h.planner_settings_json = overrides_json(o_.settings);
    h.seed = seed_;
    h.phi_told = episode_->world().phi_told();
    h.phi_true = episode_->world().phi_true();
    h.particles = o_.particles;
    open_files(h, {}, {}, 0);
    caught_seen_ = false;
    catch_counted_ = false;
    catch_seconds_.reset();
    manual_since_ = 0;
    if (first_event) files_->event(*first_event);
    files_->frames().set_hud_note(hud_note());
  }

  // The files of the episode, with the ticks 0..k-1 of `records` and the events taken before tick k
  // already in them (drawn, but not shown in the window).
  void open_files(const RecordingHeader& h, const std::vector<TickRecord>& records, const std::vector<KeyEvent>& events,
                  int k) {
    RenderOptions render = o_.render;
    render.overlays = overlays_;
    if (o_.window) {
      render.on_frame = [this](const cv::Mat& f, int tick, int sub, bool final) { on_frame(f, tick, sub, final); };
    }
    files_ = std::make_unique<EpisodeFiles>(o_, scene_, h, render);
    files_->frames().set_hud_note(hud_note());
    rewinding_ = true;
    std::size_t next = 0;
    for (int t = 0; t < k; ++t) {
      for (; next < events.size() && events[next].tick <= t; ++next) {
        if (events[next].tick == t) files_->event(events[next]);
      }
      files_->tick(records[static_cast<std::size_t>(t)]);
    }
    rewinding_ = false;
  }

  // The first episode of a branch: the log's, re-simulated to tick K and checked on the way (a
  // difference throws ReproductionError before any file is opened), then planner_ from K on.
  void start_branch() {
    const Recording& src = *o_.branch;
    const int k = o_.branch_tick;
    Resimulated re = resimulate(scene_, src, k, planner_, planner_settings_, o_.window, o_.branch_log);
    episode_ = std::move(re.episode);
    ++episodes_;
    RecordingHeader h = src.header;
    h.version = program_version();
    h.command = "replay";
    if (k == 0) h.planner = planner_;
    h.branch_log = o_.branch_log;
    h.branch_tick = k;
    open_files(h, re.records, src.key_events, k);
    caught_seen_ = episode_->world().caught_at().has_value();
    catch_counted_ = false;
    manual_since_ = k;
  }

  // `b`: the episode re-simulated from its start to kStepBackTicks before the current tick, so that
  // the world is bit for bit what it was there; its files hold those ticks again, and the current
  // planner (or the person, in manual mode) goes on from there.
  void step_back(const std::string& key) {
    const int target = std::max(0, episode_->tick() - kStepBackTicks);
    const Recording history = files_->history();
    Resimulated re;
    try {
      re = resimulate(scene_, history, target, planner_, planner_settings_, o_.window, "");
    } catch (const ReproductionError& e) {
      // The same binary re-running the same ticks: a difference is a bug in the loop's determinism.
      throw std::logic_error(std::string("step back: ") + e.what());
    }
    files_->discard();
    files_.reset();
    episode_ = std::move(re.episode);
    ++rewinds_;
    open_files(history.header, re.records, history.key_events, target);
    caught_seen_ = episode_->world().caught_at().has_value();
    if (!caught_seen_ && catch_counted_) {
      --catches_;  // the manual catch undone
      catch_counted_ = false;
      catch_seconds_.reset();
    }
    manual_since_ = std::min(manual_since_, target);
    event(key, "back to tick " + std::to_string(target));
    files_->frames().set_overlays(overlays_);
    files_->frames().set_hud_note(hud_note());
  }

  // Ends the episode at the tick reached: its files complete (or, when `abandoned`, removed) and its
  // summary line printed.
  void end_episode(bool abandoned) {
    if (!files_) return;
    const TickRecord last = episode_->final_record();
    EpisodeSummary s = episode_->summary();
    s.interrupted = !episode_->done();
    if (abandoned) {
      files_->discard();
      files_.reset();
      out_ << summary_text(s, "") << " restarted=true\n";
      return;
    }
    files_->frames().set_overlays(overlays_);
    files_->frames().set_hud_note(hud_note());
    files_->commit(last, s);
    if (o_.on_tick) o_.on_tick(last);
    const FrameOutputs& f = files_->frames();
    out_ << summary_text(s, f.codec()) << "\n";
    if (!o_.quiet) {
      if (!o_.log.empty()) err_ << "wrote " << o_.log << "\n";
      if (!o_.render.video.empty()) {
        err_ << "wrote " << o_.render.video << " (" << codec_description(f.codec()) << ", " << f.video_frames()
             << " frames at " << fmt("%g", f.fps()) << " frames/s)\n";
      }
    }
    files_.reset();
  }

  // ---- keys --------------------------------------------------------------------------------------
  void event(const std::string& key, const std::string& action) {
    files_->event(KeyEvent{episode_->tick(), key, action});
  }

  Press press(const std::string& key) {
    Press p;
    const bool done = episode_->done();
    const auto motion = motion_command(key, scene_.robot);
    const bool is_motion = motion && (key != "s" || manual_);
    if (key == "q") {
      event(key, "quit");
      quit_ = true;
    } else if (key == "r") {
      const std::uint64_t seed = seed_ + 1;
      end_episode(!done);
      seed_ = seed;
      start_episode(KeyEvent{0, key, "restart seed " + std::to_string(seed)});
    } else if (key == "c" || (key == "s" && !manual_)) {
      event(key, "snapshot");
      snapshot();
    } else if (key == "b") {
      step_back(key);
    } else if (key == "h") {
      help_ = !help_;
      if (window_) window_->set_help(help_ ? key_help_lines() : std::vector<std::string>{});
      event(key, help_ ? "help on" : "help off");
    } else if (const int n = overlay_number(key)) {
      bool& flag = overlay_flag(overlays_, n);
      flag = !flag;
      event(key, std::string(overlay_name(n)) + (flag ? " on" : " off"));
    } else if (done) {
      event(key, "ignored: episode over");
    } else if (key == "space") {
      paused_ = !paused_;
      event(key, paused_ ? "pause" : "resume");
    } else if (key == "n") {
      if (paused_) {
        event(key, "step");
        p.tick = true;
      } else {
        event(key, "ignored: not paused");
      }
    } else if (key == "p") {
      planner_ = next_planner(planner_);
      episode_->set_planner(planner_);
      event(key, "planner " + planner_);
    } else if (key == "m") {
      manual_ = !manual_;
      if (manual_) manual_since_ = episode_->tick();
      event(key, manual_ ? "manual" : "auto");
    } else if (is_motion) {
      if (paused_) {
        event(key, "ignored: paused");
      } else if (!manual_) {
        event(key, "ignored: auto mode");
        p.tick = true;  // the key is held for a tick: time passes
      } else {
        event(key, motion_name(key, scene_.robot.drive));
        p.tick = true;
        p.command = *motion;
      }
    }
    if (window_ && !p.tick) redraw_ = true;
    return p;
  }

  // One tick from the current state: in manual mode with `command` (a script's key), else with the
  // live keys gathered since the last tick (zero without any); in auto mode the planner's.
  void run_tick(const std::optional<Eigen::Vector4d>& command) {
    if (episode_->done()) return;
    std::optional<Eigen::Vector4d> u;
    if (manual_) u = command ? *command : pending_;
    pending_.setZero();
    const TickRecord& r = episode_->step(u);
    const std::string mode = r.mode;
    files_->tick(r);
    if (o_.on_tick) o_.on_tick(r);
    if (!caught_seen_ && episode_->world().caught_at()) {
      caught_seen_ = true;
      if (mode == "manual") {
        ++catches_;
        catch_counted_ = true;
        catch_seconds_ = (*episode_->world().caught_at() - manual_since_) * scene_.dt;
      }
    }
    // From the next frames on, which show this tick (the stream draws a tick when the next arrives).
    files_->frames().set_overlays(overlays_);
    files_->frames().set_hud_note(hud_note());
    redraw_ = true;  // a still frame shown next must be of the new state
  }

  std::string hud_note() const {
    std::string note;
    if (manual_) {
      note = "score: catches " + std::to_string(catches_) + "  time to catch " +
             (catch_seconds_ ? fmt("%.1f s", *catch_seconds_) : std::string("-"));
    }
    if (paused_) note += std::string(note.empty() ? "" : "   ") + "PAUSED";
    return note;
  }

  // The current state (tick k, the belief of the tick before) as a frame with the current overlays.
  const cv::Mat& current_frame() {
    const TickRecord r = episode_->final_record();
    FrameInput in;
    in.a = &r;
    in.b = episode_->done() ? nullptr : &r;  // not a final frame before T: the HUD says "chasing"
    in.alpha = 0.0;
    in.caught_at = episode_->world().caught_at();
    in.hud_note = hud_note();
    if (!drawer_) {
      RenderSettings s;
      s.width = o_.render.width;
      s.height = o_.render.height;
      s.hud_height = o_.render.hud_height;
      s.overlays = o_.render.overlays;
      drawer_ = draw_api().frame_drawer(scene_, s);
    }
    return drawer_->draw(in, overlays_);
  }

  void snapshot() {
    const std::string path = snapshot_path(snapshot_dir_, seed_, episode_->tick());
    const cv::Mat& f = current_frame();
    std::error_code ec;
    fs::create_directories(snapshot_dir_, ec);
    const bool ok = write_atomically(path, [&](const std::string& tmp) { return draw_api().write_png(tmp, f); });
    if (!ok) {
      err_ << "balloon play: " << path << ": cannot write the snapshot\n";
    } else if (!o_.quiet) {
      err_ << "wrote " << path << "\n";
    }
  }

  // ---- the window --------------------------------------------------------------------------------
  // Every frame of the episode: shown, then held for its share of the tick at real time while the
  // keys pressed meanwhile are gathered (they apply from the next tick, after this one is drawn).
  void on_frame(const cv::Mat& frame, int, int, bool) {
    if (quit_) return;  // showing it again would reopen a window the user closed
    if (rewinding_) return;  // ticks drawn again after a step back are not played again
    window_->show(frame);
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(scene_.dt / sub_frames(scene_.dt)));
    const auto now = Clock::now();
    if (deadline_ < now - std::chrono::milliseconds(250)) deadline_ = now;  // fell behind: catch up
    deadline_ += period;
    gather_until(deadline_);
  }

  void gather_until(Clock::time_point deadline) {
    do {
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      const int code = window_->wait_key(static_cast<int>(std::clamp<long long>(ms, 1, 30)));
      if (const auto k = key_from_code(code)) live_.push_back(*k);
      if (window_->closed()) live_.push_back("q");
    } while (Clock::now() < deadline && !stopped());
  }

  // No tick to run (paused, or after T): shows the current state for `seconds` while taking live keys.
  void idle(double seconds) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    const bool was_paused = paused_;
    const int was = episodes_;
    const int was_rewinds = rewinds_;
    redraw_ = true;
    do {
      if (redraw_ && !quit_) {
        window_->show(current_frame());
        redraw_ = false;
      }
      gather_until(std::min(end, Clock::now() + std::chrono::milliseconds(30)));
      drain();
    } while (Clock::now() < end && !quit_ && !stopped() && paused_ == was_paused && episodes_ == was &&
             rewinds_ == was_rewinds);
    deadline_ = Clock::now();
  }

  // The live keys gathered so far. A motion key sets its axis of the next tick's command (the tick
  // runs on time anyway); `n` while paused runs its tick now.
  void drain() {
    while (!live_.empty() && !quit_) {
      const std::string key = live_.front();
      live_.pop_front();
      const Press p = press(key);
      if (!p.tick) continue;
      if (key == "n") {
        run_tick(std::nullopt);
      } else if (p.command) {
        for (int i = 0; i < 4; ++i) {
          if ((*p.command)[i] != 0.0) pending_[i] = (*p.command)[i];
        }
      }
    }
  }

  const PlayOptions& o_;
  const PlannerSettings planner_settings_;  // from o_.settings, for every episode
  const Scene& scene_;
  const KeyScript& script_;
  std::ostream& out_;
  std::ostream& err_;
  std::uint64_t seed_;
  std::string planner_;
  Overlays overlays_;
  std::string snapshot_dir_;
  std::unique_ptr<Episode> episode_;
  int episodes_ = 0;  // started so far
  int rewinds_ = 0;   // step backs so far
  bool rewinding_ = false;  // the files are given the ticks re-simulated by a step back or branch
  std::unique_ptr<EpisodeFiles> files_;
  bool paused_ = false, manual_ = false, quit_ = false;
  bool help_ = false;  // the help overlay on (drawn by the window only)
  Eigen::Vector4d pending_ = Eigen::Vector4d::Zero();
  bool caught_seen_ = false;
  bool catch_counted_ = false;  // this episode's catch is one of catches_
  int catches_ = 0;
  int manual_since_ = 0;
  std::optional<double> catch_seconds_;
  std::unique_ptr<FrameDrawer> drawer_;  // snapshots and the window's still frames, made on first use
  std::unique_ptr<Window> window_;
  std::deque<std::string> live_;
  Clock::time_point deadline_ = Clock::now();
  bool redraw_ = false;
};

}  // namespace

std::string snapshot_dir(const PlayOptions& o) {
  if (!o.render.png_dir.empty()) return o.render.png_dir;
  for (const std::string& f : {o.render.video, o.log}) {
    if (!f.empty()) {
      const fs::path parent = fs::path(f).parent_path();
      return parent.empty() ? "." : parent.string();
    }
  }
  return ".";
}

std::string snapshot_path(const std::string& dir, std::uint64_t seed, int tick) {
  char name[64];
  std::snprintf(name, sizeof name, "snapshot-seed%llu-tick-%04d", static_cast<unsigned long long>(seed), tick);
  std::error_code ec;
  std::string path = (fs::path(dir) / (std::string(name) + ".png")).string();
  for (int i = 2; fs::exists(path, ec); ++i) {
    path = (fs::path(dir) / (std::string(name) + "-" + std::to_string(i) + ".png")).string();
  }
  return path;
}

namespace {

bool known_planner(const std::string& name) {
  const std::vector<std::string>& names = planner_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The session once the scene and the planner are known good: the rest of the input checked, then
// played. `who` names the command in messages.
int play_session(const PlayOptions& options, const Scene& scene, const char* who, std::ostream& out,
                 std::ostream& err) {
  PlayOptions o = options;
  o.render.hud_height = std::max(o.render.hud_height, kHudNoteHeight);  // room for the score line
  if (const auto p = overrides_problem(o.settings)) {
    err << who << ": --set: " << *p << "\n";
    return kExitBadInput;
  }
  KeyScript script;
  if (!o.keys.empty()) {
    try {
      script = read_key_script(o.keys);
    } catch (const ScriptError& e) {
      err << one_line(e.what()) << "\n";
      return kExitBadInput;
    }
  }
  if (o.window) {
    if (auto p = display_problem()) {
      err << who << ": --window: " << *p << "\n";
      return kExitBadInput;
    }
  }
  if (auto p = FrameOutputs::check(o.render, o.log, scene.ticks(), o.force)) {
    err << who << ": " << *p << "\n";
    return kExitBadInput;
  }

  // ---- the session -------------------------------------------------------------------------------
  try {
    Play play(o, scene, script, out, err);
    return play.run();
  } catch (const ReproductionError& e) {
    // Thrown before any file is opened.
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    err << who << ": " << one_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << who << ": " << one_line(e.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace

int play_command(const PlayOptions& options, std::ostream& out, std::ostream& err) {
  InterruptGuard guard;
  // ---- bad input: all checked before anything runs or any file is created ---------------------
  Scene scene;
  try {
    scene = load_scene(options.scene);
  } catch (const SceneError& e) {
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  }
  if (!known_planner(options.planner)) {
    err << "balloon play: --planner: unknown planner '" << options.planner << "' (expected one of: "
        << join(planner_names()) << ")\n";
    return kExitBadInput;
  }
  return play_session(options, scene, "balloon play", out, err);
}

int branch_command(const ReplayOptions& r, std::ostream& out, std::ostream& err) {
  InterruptGuard guard;
  const char* who = "balloon replay";
  Recording rec;
  try {
    rec = read_log(r.log);
  } catch (const LogError& e) {
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  }
  const int k = *r.from;
  const int T = rec.header.scene.ticks();
  const int last = rec.records.back().tick;
  if (k < 0 || k > T) {
    err << who << ": --from: " << k << " is not a tick of the episode (expected 0 to " << T << ")\n";
    return kExitBadInput;
  }
  if (k > last) {
    err << who << ": --from: " << k << " is beyond the log's last tick " << last << " (it stopped there; expected 0 to "
        << last << ")\n";
    return kExitBadInput;
  }
  if (r.planner.empty() && r.keys.empty()) {
    err << who << ": --from needs --planner NAME and/or --keys SCRIPT (who takes over at tick " << k << ")\n";
    return kExitBadInput;
  }
  if (!r.planner.empty() && !known_planner(r.planner)) {
    err << who << ": --planner: unknown planner '" << r.planner << "' (expected one of: " << join(planner_names())
        << ")\n";
    return kExitBadInput;
  }
  PlayOptions o;
  // Without --planner, the planner that ran the tick before K goes on.
  o.planner = !r.planner.empty() ? r.planner
              : k == 0           ? rec.header.planner
                                 : rec.records[static_cast<std::size_t>(k - 1)].planner;
  if (!known_planner(o.planner)) {
    err << r.log << ": planner '" << o.planner << "' of the log is not one of " << join(planner_names())
        << " (give --planner)\n";
    return kExitBadInput;
  }
  if (const auto p = overrides_from_json(rec.header.planner_settings_json, o.settings)) {
    err << r.log << ":1: planner.settings: " << *p << "\n";
    return kExitBadInput;
  }
  if (!r.branch_log.empty() && same_output({r.branch_log, r.log})) {
    err << who << ": --log: " << r.branch_log << " is the log being re-simulated (give the branch another name)\n";
    return kExitBadInput;
  }
  if (auto p = same_output({r.render.video, r.branch_log, r.log})) {
    err << who << ": " << *p << "\n";
    return kExitBadInput;
  }
  o.seed = rec.header.seed;
  o.keys = r.keys;
  o.log = r.branch_log;
  o.particles = rec.header.particles;  // its lines before K are the log's
  o.quiet = r.quiet;
  o.force = r.force;
  o.render = r.render;
  o.branch = &rec;
  o.branch_log = r.log;
  o.branch_tick = k;
  return play_session(o, rec.header.scene, who, out, err);
}

}  // namespace bc
