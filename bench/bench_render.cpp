// Benchmarks of the video path (docs/benchmarks.md): drawing one 800x800 frame, encoding it, and
// drawing plus encoding a whole episode's video as `balloon run` does. Kept apart from bc_bench so
// that the planning benchmarks do not load OpenCV.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app/renderer.hpp"
#include "app/sim/episode.hpp"
#include "app/video.hpp"

namespace bc::bench {
namespace {

// The records of an ekf-pf episode of the paper scene, seed 1, with particles (all overlays drawn).
const std::vector<TickRecord>& episode_records() {
  static const std::vector<TickRecord> records = [] {
    std::vector<TickRecord> r;
    EpisodeOptions o;
    o.planner = "ekf-pf";
    o.seed = 1;
    o.keep_particles = true;
    o.measure_time = false;
    run_episode(paper_scene(), o, [&](const TickRecord& rec) { r.push_back(rec); });
    return r;
  }();
  return records;
}

std::string temp_video(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("bc-bench-" + name + ".mp4")).string();
}

// Renderer::draw of one frame (800x800, every overlay, HUD text), cycling through the episode's
// sub-frames between ticks.
void BM_RenderFrame(benchmark::State& state) {
  const std::vector<TickRecord>& rec = episode_records();
  const Renderer renderer(paper_scene());
  const int S = sub_frames(paper_scene().dt);
  cv::Mat frame;
  std::size_t t = 0;
  int s = 0;
  for (auto _ : state) {
    FrameInput in;
    in.a = &rec[t];
    in.b = &rec[t + 1];
    in.alpha = static_cast<double>(s) / S;
    renderer.draw(in, frame);
    benchmark::DoNotOptimize(frame.data);
    if (++s == S) {
      s = 0;
      if (++t + 1 == rec.size()) t = 0;
    }
  }
  state.SetLabel(std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

const char* const kCodecs[] = {"avc1", "mp4v"};

// The video of a whole episode as `balloon run --video` makes it: FrameStream over the episode's
// records (T * S + 1 = 241 frames at 30 fps), each frame drawn and written through VideoOut, from
// opening the file to releasing it (the encoder's buffered frames are flushed inside the timing).
// per_frame = time / frames. Arg: 0 = H.264 (avc1), 1 = MPEG-4 part 2 (mp4v).
void BM_RenderEncodeFrame(benchmark::State& state) {
  const std::string codec = kCodecs[state.range(0)];
  const std::vector<TickRecord>& rec = episode_records();
  const Scene scene = paper_scene();
  const Renderer renderer(scene);
  const std::string path = temp_video(codec);
  VideoSettings vs;
  vs.codecs = {codec};
  int frames = 0;
  for (auto _ : state) {
    VideoOut video;
    if (!video.open(path, video_fps(scene.dt), renderer.size(), vs)) {
      state.SkipWithError(("this OpenCV cannot encode " + codec).c_str());
      break;
    }
    FrameStream stream(renderer, scene.dt, [&](const cv::Mat& f, int, int, bool) { video.write(f); });
    for (const TickRecord& r : rec) stream.push(r);
    stream.finish();
    video.release();
    frames = stream.frames();
  }
  std::filesystem::remove(path);
  state.SetLabel(codec_description(codec) + ", " + std::to_string(frames) + " frames 800x800");
  state.counters["per_frame"] = benchmark::Counter(
      frames, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsIterationInvariantRate);
}
// Wall time: the encoder runs threads of its own, which the main thread's CPU time would miss.
BENCHMARK(BM_RenderEncodeFrame)->ArgName("mp4v")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// VideoOut::write alone, one pre-drawn frame after another into an open H.264 stream (steady
// state; the frames buffered in the encoder at the end are not timed).
void BM_EncodeFrame(benchmark::State& state) {
  const std::vector<TickRecord>& rec = episode_records();
  const Scene scene = paper_scene();
  const Renderer renderer(scene);
  std::vector<cv::Mat> frames;
  for (std::size_t t = 0; t + 1 < rec.size(); t += 8) {
    FrameInput in;
    in.a = &rec[t];
    in.b = &rec[t + 1];
    cv::Mat f;
    renderer.draw(in, f);
    frames.push_back(f);
  }
  const std::string path = temp_video("encode");
  VideoSettings vs;
  vs.codecs = {"avc1"};
  VideoOut video;
  if (!video.open(path, video_fps(scene.dt), renderer.size(), vs)) {
    state.SkipWithError("this OpenCV cannot encode avc1");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    video.write(frames[i]);
    if (++i == frames.size()) i = 0;
  }
  video.release();  // after the loop: untimed
  std::filesystem::remove(path);
  state.SetLabel("H.264 (avc1) 800x800");
}
BENCHMARK(BM_EncodeFrame)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bc::bench

BENCHMARK_MAIN();
