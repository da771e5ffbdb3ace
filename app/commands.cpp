#include "app/commands.hpp"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "app/io/json_writer.hpp"
#include "app/io/text.hpp"
#include "app/play.hpp"
#include "app/recorder.hpp"
#include "app/sim/episode.hpp"
#include "app/sim/planner_overrides.hpp"
#include "engine/scene_loader.hpp"
#include "planning/planners/planner.hpp"

namespace bc {
namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_interrupt(int) { g_interrupt.store(true); }

void print_video_note(const FrameOutputs& frames, const RenderOptions& o, std::ostream& err) {
  if (!o.video.empty()) {
    err << "wrote " << o.video << " (" << codec_description(frames.codec()) << ", " << frames.video_frames()
        << " frames at " << fmt("%g", frames.fps()) << " frames/s)\n";
  }
  if (!o.png_dir.empty()) err << "wrote " << frames.pngs() << " PNG snapshots to " << o.png_dir << "\n";
  if (frames.frames() > 0) err << frames.speed_line() << "\n";
}

}  // namespace

std::atomic<bool>& interrupt_flag() { return g_interrupt; }

struct InterruptGuard::Saved {
  struct sigaction old_int {};
  struct sigaction old_term {};
};

InterruptGuard::InterruptGuard() : saved_(new Saved) {
  g_interrupt.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: a second Ctrl-C ends the process at once (leaving only temporary files);
  // SA_RESTART: file writes are not cut short by the first.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &sa, &saved_->old_int);
  sigaction(SIGTERM, &sa, &saved_->old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &saved_->old_int, nullptr);
  sigaction(SIGTERM, &saved_->old_term, nullptr);
  delete saved_;
}

std::string summary_text(const EpisodeSummary& s, const std::string& codec) {
  std::string out = "scene=" + s.scene + " planner=" + s.planner + " seed=" + std::to_string(s.seed) +
                    " epsilon=" + fmt("%.4f", s.epsilon) + " success=" + (s.success ? "true" : "false") +
                    " caught_at=" + (s.caught_at ? std::to_string(*s.caught_at) : std::string("none")) +
                    " contacts=" + std::to_string(s.contacts.total()) + " tick_ms_median=" + fmt("%.3f", s.tick_ms_median);
  if (!codec.empty()) out += " video=" + codec;
  // Numerical faults (docs/reliability.md), each only when it happened: all were handled. Solves that
  // stopped at their iteration limit are routine and stay in the log and the JSON.
  const FaultCounts& f = s.faults;
  if (f.observations_rejected > 0) out += " observations_rejected=" + std::to_string(f.observations_rejected);
  if (f.covariance_repairs > 0) out += " covariance_repairs=" + std::to_string(f.covariance_repairs);
  if (f.solver_failures > 0) out += " solver_failures=" + std::to_string(f.solver_failures);
  if (s.interrupted) out += " interrupted=true ticks=" + std::to_string(s.ticks);
  return out;
}

int scene_check_command(const std::string& path, std::ostream& out, std::ostream& err) {
  try {
    const Scene s = load_scene(path);
    out << "OK " << path << ": scene '" << s.name << "', world " << fmt("%g", s.world_size.x()) << "x"
        << fmt("%g", s.world_size.y()) << " m, " << s.obstacles.size() << " obstacles, dt " << fmt("%g", s.dt)
        << " s, " << s.ticks() << " ticks, phi " << fmt("%g", s.wind.phi) << ", balloon start "
        << (s.balloon.start ? "fixed" : "random") << "\n";
    return kExitOk;
  } catch (const SceneError& e) {
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << path << ": " << one_line(e.what()) << "\n";
    return kExitFailure;
  }
}

int run_command(const RunOptions& o, std::ostream& out, std::ostream& err) {
  InterruptGuard guard;
  // ---- bad input: all checked before any file is created -------------------------------------
  Scene scene;
  try {
    scene = load_scene(o.scene);
  } catch (const SceneError& e) {
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  }
  const std::vector<std::string>& names = planner_names();
  if (std::find(names.begin(), names.end(), o.planner) == names.end()) {
    err << "balloon run: --planner: unknown planner '" << o.planner << "' (expected one of: " << join(names) << ")\n";
    return kExitBadInput;
  }
  std::unique_ptr<Episode> episode;
  try {
    EpisodeOptions eo;
    eo.planner = o.planner;
    eo.seed = o.seed;
    eo.planner_settings = planner_settings(o.settings);
    eo.keep_particles = true;  // drawn even when the log leaves them out
    eo.measure_time = o.measure_time;
    episode = std::make_unique<Episode>(scene, eo);
  } catch (const std::invalid_argument& e) {
    err << "balloon run: " << one_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "balloon run: " << one_line(e.what()) << "\n";
    return kExitFailure;
  }
  if (auto p = FrameOutputs::check(o.render, o.log, scene.ticks(), o.force)) {
    err << "balloon run: " << *p << "\n";
    return kExitBadInput;
  }

  // ---- the run ---------------------------------------------------------------------------------
  std::unique_ptr<PendingFile> log_file;
  std::unique_ptr<LogWriter> log;
  std::unique_ptr<FrameOutputs> frames;
  try {
    if (!o.log.empty()) {
      remove_stale_partials(o.log);
      log_file = std::make_unique<PendingFile>(o.log);
      RecordingHeader h;
      h.command = "run";
      h.scene = scene;
      h.planner = o.planner;
      h.planner_settings_json = overrides_json(o.settings);
      h.seed = o.seed;
      h.phi_told = episode->world().phi_told();
      h.phi_true = episode->world().phi_true();
      h.particles = o.particles;
      log = std::make_unique<LogWriter>(log_file->temp_path(), h);
    }
    frames = std::make_unique<FrameOutputs>(scene, o.render);

    bool interrupted = false;
    while (!episode->done()) {
      const TickRecord& r = episode->step();
      if (log) log->write(r);
      frames->push(r);
      if (o.on_tick) o.on_tick(r);
      if (g_interrupt.load()) {
        interrupted = true;
        break;
      }
    }
    const TickRecord last = episode->final_record();
    if (log) log->write(last);
    frames->push(last);
    if (o.on_tick) o.on_tick(last);
    EpisodeSummary summary = episode->summary();
    summary.interrupted = interrupted;
    if (log) {
      log->write_summary(summary);
      log->close();
    }
    frames->finish();
    frames->commit();
    if (log_file) log_file->commit();

    if (o.json) {
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(summary_json(summary));
      j["video"] = o.render.video.empty()
                       ? nlohmann::ordered_json(nullptr)
                       : nlohmann::ordered_json{{"path", o.render.video}, {"codec", frames->codec()},
                                                {"frames", frames->video_frames()}, {"fps", frames->fps()}};
      j["log"] = o.log.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.log);
      out << json_text(j) << "\n";
    } else {
      out << summary_text(summary, frames->codec()) << "\n";
    }
    if (!o.quiet) {
      if (!o.settings.empty()) err << settings_note(o.settings) << "\n";
      if (!o.log.empty()) err << "wrote " << o.log << "\n";
      print_video_note(*frames, o.render, err);
    }
    return interrupted ? kExitInterrupted : kExitOk;
  } catch (const std::exception& e) {
    if (frames) frames->discard();
    if (log_file) log_file->discard();
    err << "balloon run: " << one_line(e.what()) << "\n";
    return kExitFailure;
  }
}

int replay_command(const ReplayOptions& o, std::ostream& out, std::ostream& err) {
  if (o.from) return branch_command(o, out, err);
  if (!o.planner.empty() || !o.keys.empty() || !o.branch_log.empty()) {
    err << "balloon replay: --planner, --keys and --log take over a re-simulation: they need --from K\n";
    return kExitBadInput;
  }
  InterruptGuard guard;
  if (o.render.video.empty() && o.render.png_dir.empty()) {
    err << "balloon replay: nothing to write (give --video FILE.mp4 and/or --png DIR)\n";
    return kExitBadInput;
  }
  Recording rec;
  try {
    rec = read_log(o.log);
  } catch (const LogError& e) {
    err << one_line(e.what()) << "\n";
    return kExitBadInput;
  }
  if (auto p = same_output({o.render.video, o.log})) {
    err << "balloon replay: " << *p << "\n";
    return kExitBadInput;
  }
  if (auto p = FrameOutputs::check(o.render, rec.header.scene.ticks(), o.force)) {
    err << "balloon replay: " << *p << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<FrameOutputs> frames;
  try {
    frames = std::make_unique<FrameOutputs>(rec.header.scene, o.render);
    bool interrupted = false;
    for (const TickRecord& r : rec.records) {
      frames->push(r);
      if (g_interrupt.load()) {
        interrupted = true;
        break;
      }
    }
    frames->finish();
    frames->commit();
    out << summary_text(rec.summary, frames->codec()) << "\n";
    if (!o.quiet) print_video_note(*frames, o.render, err);
    return interrupted ? kExitInterrupted : kExitOk;
  } catch (const std::exception& e) {
    if (frames) frames->discard();
    err << "balloon replay: " << one_line(e.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace bc
