// The evaluation on real episodes: the paired design, invariance to --jobs and to sharding, the
// interrupt, the outputs and the merge's checks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/eval/eval.hpp"
#include "app/eval/paper_table.hpp"
#include "app/eval/plot.hpp"
#include "app/eval/report.hpp"
#include "app/eval/result_csv.hpp"
#include "app/eval/result_json.hpp"
#include "app/eval/runner.hpp"
#include "app/sim/episode.hpp"
#include "engine/scene.hpp"

namespace bc::eval {
namespace {
namespace fs = std::filesystem;

constexpr std::uint64_t kSeed = 100;
constexpr int kTrials = 6;

EvalOptions small_options() {
  EvalOptions o;
  o.scene = paper_scene();
  // 3 s episodes: what these tests check (pairing, invariance to jobs and shards) does not depend on
  // the length, and the sanitizer build runs them several times.
  o.scene.duration = 3.0;
  o.planners = {"naive", "ekf-pf"};
  o.trials = kTrials;
  o.seed = kSeed;
  o.jobs = 2;
  return o;
}

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("bc-eval-" + std::to_string(::getpid()) + "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(path_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }

 private:
  fs::path path_;
};

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool same_outcome(const TrialResult& a, const TrialResult& b) {
  const auto &x = a.contacts, &y = b.contacts;
  return a.trial == b.trial && a.seed == b.seed && a.planner == b.planner && a.eps == b.eps && a.success == b.success &&
         a.caught_at == b.caught_at && a.nees_mean == b.nees_mean && a.observations_rejected == b.observations_rejected &&
         a.p_catch == b.p_catch &&
         x.base_obstacle == y.base_obstacle && x.base_wall == y.base_wall && x.base_balloon == y.base_balloon &&
         x.link_balloon == y.link_balloon && x.balloon_obstacle == y.balloon_obstacle && x.balloon_wall == y.balloon_wall;
}

// The JSON without the wall-clock fields (and those that say how the run was split), which are the
// only ones allowed to differ between runs of the same evaluation.
nlohmann::json without_timing(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  for (const char* k : {"jobs", "wall_seconds", "episodes_per_second", "shard", "merged_from"}) j.erase(k);
  for (auto& [name, s] : j["planners"].items())
    for (const char* k : {"tick_ms_median", "tick_ms_p99", "episodes_per_second"}) s.erase(k);
  for (auto& t : j["trials_detail"])
    for (const char* k : {"tick_ms_median", "tick_ms_p99", "episode_ms"}) t.erase(k);
  return j;
}

void expect_same_evaluation(const EvalResult& a, const EvalResult& b) {
  ASSERT_EQ(a.detail.size(), b.detail.size());
  for (std::size_t i = 0; i < a.detail.size(); ++i)
    EXPECT_TRUE(same_outcome(a.detail[i], b.detail[i])) << "detail " << i << ": trial " << a.detail[i].trial << " "
                                                         << a.detail[i].planner;
  EXPECT_EQ(without_timing(to_json_text(a)), without_timing(to_json_text(b)));
}

TEST(Evaluation, RunsEveryPlannerOnSeedSPlusIOfEachTrial) {
  EvalOptions o = small_options();
  o.trials = 2;
  const EvalResult r = run_evaluation(o.scene, o);
  ASSERT_EQ(r.detail.size(), 4u);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.trials_completed(), 2);
  for (std::size_t k = 0; k < r.detail.size(); ++k) {
    const auto& t = r.detail[k];
    EXPECT_EQ(t.trial, static_cast<int>(k / 2));
    EXPECT_EQ(t.seed, kSeed + static_cast<std::uint64_t>(t.trial));
    EXPECT_EQ(t.planner, k % 2 == 0 ? "naive" : "ekf-pf");
    EXPECT_EQ(t.success, t.eps <= paper_scene().catch_radius);
    EXPECT_EQ(t.nees_mean.has_value(), t.planner == "ekf-pf");  // naive has no filter
  }
  // An independent episode on trial 1's seed reproduces both planners' results: same start,
  // observation noise and turbulence for each.
  for (const char* planner : {"naive", "ekf-pf"}) {
    EpisodeOptions eo;
    eo.planner = planner;
    eo.seed = kSeed + 1;
    const EpisodeSummary s = run_episode(o.scene, eo);
    const auto& t = r.detail[2 + (std::string(planner) == "naive" ? 0 : 1)];
    EXPECT_EQ(t.eps, s.epsilon) << planner;
    EXPECT_EQ(t.caught_at, s.caught_at) << planner;
    EXPECT_EQ(t.nees_mean, s.nees_mean) << planner;
  }
}

// One test, so that the unsharded two-job reference is computed once per process.
TEST(Evaluation, RunsEveryEpisodeWithTheGivenPlannerSettings) {
  EvalOptions o = small_options();
  o.trials = 2;
  const EvalResult plain = run_evaluation(o.scene, o);
  o.settings = {{"predictor.particles", 25}};
  const EvalResult few = run_evaluation(o.scene, o);
  EXPECT_EQ(few.settings.size(), 1u);
  ASSERT_EQ(few.detail.size(), plain.detail.size());
  for (std::size_t k = 0; k < few.detail.size(); ++k) {
    const TrialResult &a = plain.detail[k], &b = few.detail[k];
    if (a.planner == "naive") {
      EXPECT_EQ(a.eps, b.eps) << "naive has no predictor, trial " << a.trial;
    } else {
      EXPECT_NE(a.eps, b.eps) << "ekf-pf with 25 particles, trial " << a.trial;
    }
  }
}

TEST(Evaluation, ResultsAreTheSameForAnyJobsAndAnySharding) {
  const EvalResult ref = run_evaluation(small_options().scene, small_options());
  ASSERT_EQ(ref.detail.size(), 2u * kTrials);
  EXPECT_EQ(ref.jobs, 2);
  {
    EvalOptions o = small_options();
    o.jobs = 1;
    const EvalResult one = run_evaluation(o.scene, o);
    EXPECT_EQ(one.jobs, 1);
    SCOPED_TRACE("jobs 1 vs 2");
    expect_same_evaluation(one, ref);
    // The paper table holds no timing: the same bytes.
    EXPECT_EQ(paper_table_text(one, TableFormat::kMarkdown), paper_table_text(ref, TableFormat::kMarkdown));
    EXPECT_EQ(paper_table_text(one, TableFormat::kLatex), paper_table_text(ref, TableFormat::kLatex));
  }
  TempDir dir;
  std::vector<std::string> shards;
  for (int i = 0; i < 3; ++i) {
    EvalOptions o = small_options();
    o.shard_index = i;
    o.shard_count = 3;
    o.jobs = 1 + i % 2;
    o.json_path = dir.file("shard" + std::to_string(i) + ".json");
    std::ostringstream out, err;
    ASSERT_EQ(eval_command(o, out, err), 0) << err.str();
    EXPECT_NE(out.str().find("shard " + std::to_string(i) + "/3"), std::string::npos) << out.str();
    shards.push_back(o.json_path);
    // Round robin: shard i holds trials i and i + 3.
    const EvalResult s = parse_result(read(o.json_path), o.json_path);
    EXPECT_EQ(s.trials_completed(), 2);
    EXPECT_EQ(s.detail.front().trial, i);
    EXPECT_EQ(s.detail.back().trial, i + 3);
  }
  std::ostringstream out, err;
  const std::string merged_path = dir.file("merged.json");
  ASSERT_EQ(eval_merge_command({shards[2], shards[0], shards[1]}, merged_path, false, out, err), 0) << err.str();
  const EvalResult merged = parse_result(read(merged_path), merged_path);
  EXPECT_EQ(merged.merged_from.size(), 3u);
  EXPECT_EQ(merged.shard_count, 1);
  {
    SCOPED_TRACE("3 shards merged vs unsharded");
    expect_same_evaluation(merged, ref);
    // The calibration is recomputed from the trials' p_catch, which the shards keep: the same
    // numbers as the unsharded run's, and ekf-pf has one at every calibration tick.
    const auto a = planner_calibration(merged), b = planner_calibration(ref);
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 1u);
    for (std::size_t k = 0; k < a[0].at.size(); ++k) {
      EXPECT_EQ(a[0].at[k].n, kTrials);
      EXPECT_EQ(a[0].at[k].brier, b[0].at[k].brier) << k;
      EXPECT_EQ(a[0].at[k].ece, b[0].at[k].ece) << k;
    }
    const auto j = nlohmann::json::parse(read(merged_path));
    EXPECT_EQ(j["calibration"], nlohmann::json::parse(to_json_text(ref))["calibration"]);
  }
  {
    // The merged paper table is the unsharded run's, but for the caption's scene file (a scene built
    // in code has none).
    MergeOptions m;
    m.shard_paths = shards;
    m.table_path = dir.file("merged.tex");
    std::ostringstream mout, merr;
    ASSERT_EQ(eval_merge_command(m, mout, merr), 0) << merr.str();
    EXPECT_EQ(read(m.table_path), paper_table_text(ref, TableFormat::kLatex));
  }
  // Only the final files remain: no partial file is left behind.
  EXPECT_EQ(dir.names(),
            (std::vector<std::string>{"merged.json", "merged.tex", "shard0.json", "shard1.json", "shard2.json"}));
}

// The format tests share a small real result: 3 trials of naive and ekf-pf on small_options()'s
// 3 s paper scene (each test is its own process under ctest, and only the format matters here).
class Formats : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    EvalOptions o = small_options();
    o.trials = kFormatTrials;
    reference_ = new EvalResult(run_evaluation(o.scene, o));
  }
  static void TearDownTestSuite() {
    delete reference_;
    reference_ = nullptr;
  }
  static const EvalResult& ref() { return *reference_; }
  static constexpr int kFormatTrials = 3;
  static EvalResult* reference_;
};
EvalResult* Formats::reference_ = nullptr;

TEST_F(Formats, JsonRoundTripKeepsEveryField) {
  EvalResult r = ref();
  r.scene_file = "assets/scenes/paper.yaml";
  const EvalResult back = parse_result(to_json_text(r), "test");
  EXPECT_EQ(back.scene, r.scene);
  EXPECT_EQ(back.scene_file, r.scene_file);
  EXPECT_EQ(back.scene_yaml, r.scene_yaml);
  EXPECT_EQ(back.dt, r.dt);
  EXPECT_EQ(back.ticks, r.ticks);
  EXPECT_EQ(back.catch_radius, r.catch_radius);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.trials, r.trials);
  EXPECT_EQ(back.planners, r.planners);
  EXPECT_TRUE(back.settings.empty());
  EXPECT_EQ(back.jobs, r.jobs);
  EXPECT_EQ(back.wall_seconds, r.wall_seconds);
  ASSERT_EQ(back.detail.size(), r.detail.size());
  for (std::size_t i = 0; i < r.detail.size(); ++i) {
    EXPECT_TRUE(same_outcome(back.detail[i], r.detail[i])) << i;
    EXPECT_EQ(back.detail[i].tick_ms_median, r.detail[i].tick_ms_median);  // doubles are written exactly
    EXPECT_EQ(back.detail[i].episode_ms, r.detail[i].episode_ms);
  }
  EXPECT_EQ(to_json_text(back), to_json_text(r));
}

TEST_F(Formats, JsonKeepsThePlannerSettingsItRanWith) {
  EvalResult r = ref();
  r.settings = {{"solver.iterations", 7}, {"cost.reach_max", 0.55}};
  const std::string text = to_json_text(r);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["settings"]["solver.iterations"], 7);
  EXPECT_TRUE(j["settings"]["solver.iterations"].is_number_integer());
  EXPECT_EQ(j["settings"]["cost.reach_max"].get<double>(), 0.55);
  const EvalResult back = parse_result(text, "test");
  ASSERT_EQ(back.settings.size(), 2u);
  // Read back in name order (a JSON object has none of its own).
  EXPECT_EQ(back.settings[0].name, "cost.reach_max");
  EXPECT_EQ(back.settings[0].value, 0.55);
  EXPECT_EQ(back.settings[1].name, "solver.iterations");
  EXPECT_EQ(back.settings[1].value, 7);
  EXPECT_NE(table_text(r).find("planner settings: solver.iterations=7 cost.reach_max=0.55"), std::string::npos)
      << table_text(r);
  // A file whose settings the planners would refuse is refused with the field.
  nlohmann::json bad = j;
  bad["settings"]["solver.iterations"] = 0;
  try {
    parse_result(bad.dump(), "bad.json");
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("settings"), std::string::npos) << e.what();
  }
}

TEST_F(Formats, JsonHasTheDocumentedKeys) {
  const nlohmann::json j = nlohmann::json::parse(to_json_text(ref()));
  for (const char* k : {"scene", "scene_yaml", "trials", "seed", "planners", "mcnemar", "episodes_per_second", "shard",
                        "trials_detail", "interrupted", "trials_completed"})
    EXPECT_TRUE(j.contains(k)) << k;
  const auto& p = j["planners"]["ekf-pf"];
  for (const char* k : {"success_rate", "success_ci95", "eps_mean", "eps_std", "eps_median", "reach_rate",
                        "reach_time_median", "collisions_mean", "tick_ms_median", "tick_ms_p99", "nees_mean"})
    EXPECT_TRUE(p.contains(k)) << k;
  EXPECT_EQ(p["success_ci95"].size(), 2u);
  EXPECT_TRUE(j["planners"]["naive"]["nees_mean"].is_null());
  const auto& t = j["trials_detail"][0];
  for (const char* k : {"trial", "seed", "planner", "eps", "success", "caught_at", "collisions", "nees_mean",
                        "tick_ms_median", "tick_ms_p99", "contacts"})
    EXPECT_TRUE(t.contains(k)) << k;
  EXPECT_TRUE(t["nees_mean"].is_null());  // trial 0, naive
  // The aggregate's success rate equals a count over the detail.
  int ok = 0;
  for (const auto& d : j["trials_detail"])
    if (d["planner"] == "ekf-pf" && d["success"].get<bool>()) ++ok;
  EXPECT_NEAR(p["success_rate"].get<double>(), ok / double(kFormatTrials), 1e-15);
  ASSERT_EQ(j["mcnemar"].size(), 1u);
  EXPECT_EQ(j["mcnemar"][0]["a"], "ekf-pf");
  EXPECT_EQ(j["mcnemar"][0]["b"], "naive");
}

TEST_F(Formats, JsonHasTheCalibrationOfThePlannersThatForecast) {
  const nlohmann::json j = nlohmann::json::parse(to_json_text(ref()));
  ASSERT_TRUE(j.contains("calibration"));
  EXPECT_FALSE(j["calibration"].contains("naive"));  // no predictor
  const auto& c = j["calibration"]["ekf-pf"];
  EXPECT_EQ(c["bins"], 10);
  ASSERT_EQ(c["ticks"].size(), 3u);
  // small_options()'s 3 s scene: T = 30 ticks, so the ticks 0, T/2 = 15 and T - 10 = 20.
  const int expected_ticks[] = {0, 15, 20};
  const char* names[] = {"0", "T/2", "T-10"};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& t = c["ticks"][k];
    EXPECT_EQ(t["name"], names[k]);
    EXPECT_EQ(t["tick"], expected_ticks[k]);
    EXPECT_EQ(t["n"], kFormatTrials);
    EXPECT_EQ(t["bins"].size(), 10u);
    // The Brier score, recomputed from the trials' p_catch.
    double sq = 0.0;
    for (const auto& d : j["trials_detail"]) {
      if (d["planner"] != "ekf-pf") continue;
      const double p = d["p_catch"][k].get<double>();
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0);
      sq += std::pow(p - (d["success"].get<bool>() ? 1.0 : 0.0), 2);
    }
    EXPECT_NEAR(t["brier"].get<double>(), sq / kFormatTrials, 1e-12);
  }
  for (const auto& d : j["trials_detail"]) {
    if (d["planner"] == "naive") {
      EXPECT_TRUE(d["p_catch"].is_null());
    }
  }
  // The tables show it.
  EXPECT_NE(table_text(ref()).find("Calibration of the planners' p_catch"), std::string::npos);
  EXPECT_NE(paper_table_text(ref(), TableFormat::kMarkdown).find("| ekf-pf | T/2 = 15 | 3 |"), std::string::npos)
      << paper_table_text(ref(), TableFormat::kMarkdown);
  // A JSON written before p_catch existed reads, with none; a forecast outside [0, 1] is refused by name.
  nlohmann::json old = j;
  for (auto& d : old["trials_detail"]) d.erase("p_catch");
  const EvalResult back = parse_result(old.dump(), "old.json");
  for (const auto& t : back.detail) EXPECT_FALSE(t.p_catch[1].has_value());
  EXPECT_TRUE(planner_calibration(back).empty());
  nlohmann::json bad = j;
  bad["trials_detail"][1]["p_catch"][2] = 1.5;
  try {
    parse_result(bad.dump(), "bad.json");
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("trials_detail[1].p_catch[2]"), std::string::npos) << e.what();
  }
}

TEST_F(Formats, CsvHasAHeaderAndOneRowPerTrialAndPlanner) {
  const std::string csv = csv_text(ref());
  std::istringstream in(csv);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 1u + 2u * kFormatTrials);
  const auto commas = std::count(lines[0].begin(), lines[0].end(), ',');
  for (const auto& l : lines) EXPECT_EQ(std::count(l.begin(), l.end(), ','), commas) << l;
  EXPECT_EQ(lines[0].rfind("trial,seed,planner,eps,success,", 0), 0u);
  // Line 4 is trial 1, ekf-pf; its eps reads back exactly.
  std::istringstream row(lines[4]);
  std::string trial, seed, planner, eps;
  std::getline(row, trial, ',');
  std::getline(row, seed, ',');
  std::getline(row, planner, ',');
  std::getline(row, eps, ',');
  EXPECT_EQ(trial, "1");
  EXPECT_EQ(seed, std::to_string(kSeed + 1));
  EXPECT_EQ(planner, "ekf-pf");
  EXPECT_EQ(std::stod(eps), ref().detail[3].eps);
}

TEST_F(Formats, TableShowsEveryPlannerAndTheMcNemarLine) {
  const std::string t = table_text(ref());
  EXPECT_NE(t.find("naive "), std::string::npos) << t;
  EXPECT_NE(t.find("ekf-pf "), std::string::npos) << t;
  EXPECT_NE(t.find("ekf-pf vs naive"), std::string::npos) << t;
  EXPECT_NE(t.find("95% Wilson"), std::string::npos) << t;
}

TEST_F(Formats, PlotIsAReadablePngOfTheRequestedSize) {
  TempDir dir;
  const std::string png = dir.file("eval.png");
  ASSERT_TRUE(write_plot(ref(), png));
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1200);
  // 600 px, and the reliability diagrams below them since ekf-pf forecast p_catch.
  EXPECT_EQ(img.rows, 1000);
  // The catch-radius line is the only saturated red: some of it must be there.
  int red = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[2] > 180 && p[1] < 80 && p[0] < 80) ++red;
    }
  EXPECT_GT(red, 200);
  EXPECT_EQ(dir.names(), (std::vector<std::string>{"eval.png"}));
}

TEST(EvalCommand, InterruptWritesTheCompletedTrialsMarkedInterrupted) {
  TempDir dir;
  EvalOptions o = small_options();
  o.jobs = 1;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  // Raised after the third episode: trial 0 is complete, trial 1 has only naive and is dropped.
  o.on_episode = [&](int done, int) {
    if (done == 3) stop = true;
  };
  o.json_path = dir.file("eval.json");
  o.csv_path = dir.file("eval.csv");
  o.table_path = dir.file("eval.md");
  std::ostringstream out, err;
  EXPECT_EQ(eval_command(o, out, err), 130);
  // The paper table is the completed trial's and says so.
  const std::string table = read(o.table_path);
  EXPECT_NE(table.find("INTERRUPTED, trials completed: 1"), std::string::npos) << table;
  EXPECT_NE(table.find("| naive | 1 |"), std::string::npos) << table;
  const nlohmann::json j = nlohmann::json::parse(read(o.json_path));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_EQ(j["trials_completed"], 1);
  EXPECT_EQ(j["trials"], kTrials);
  EXPECT_EQ(j["trials_detail"].size(), 2u);
  EXPECT_NE(err.str().find("interrupted"), std::string::npos);
  EXPECT_NE(out.str().find("INTERRUPTED"), std::string::npos);
  // An interrupted shard is refused by merge.
  std::ostringstream mout, merr;
  EXPECT_EQ(eval_merge_command({o.json_path}, "", false, mout, merr), 2);
  EXPECT_NE(merr.str().find("interrupted"), std::string::npos) << merr.str();
}

TEST(EvalCommand, BadInputIsRefusedBeforeAnyEpisodeRuns) {
  TempDir dir;
  std::ofstream(dir.file("exists.json")) << "{}";
  int episodes = 0;
  auto expect_refused = [&](EvalOptions o, const std::string& needle) {
    o.on_episode = [&](int, int) { ++episodes; };
    std::ostringstream out, err;
    EXPECT_EQ(eval_command(o, out, err), 2) << needle;
    const std::string e = err.str();
    EXPECT_NE(e.find(needle), std::string::npos) << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  };
  EvalOptions o = small_options();
  o.json_path = dir.file("exists.json");
  expect_refused(o, "exists");
  o.json_path = dir.file("no-such-dir/eval.json");
  expect_refused(o, "does not exist");
  o = small_options();
  o.plot_path = dir.file("eval.jpg");
  expect_refused(o, ".png");
  o = small_options();
  o.table_path = dir.file("eval.txt");
  expect_refused(o, ".md (Markdown) or .tex (LaTeX)");
  o = small_options();
  o.json_path = dir.file("eval.md");
  o.table_path = dir.file("eval.md");
  expect_refused(o, "given for two outputs");
  o = small_options();
  o.planners = {"naive", "bogus"};
  expect_refused(o, "bogus");
  o = small_options();
  o.trials = 0;
  expect_refused(o, "--trials");
  o = small_options();
  o.shard_index = 3;
  o.shard_count = 3;
  expect_refused(o, "--shard");
  o = small_options();
  o.scene_path = dir.file("missing.yaml");
  expect_refused(o, "missing.yaml");
  o = small_options();
  o.settings = {{"solver.iterations", 0}};
  expect_refused(o, "--set: solver.iterations: 0 is out of range");
  o = small_options();
  o.redraw = NoiseRedraw{30, 1};  // small_options' scene has 30 ticks, 0..29
  expect_refused(o, "--redraw: tick 30 is not within the scene's ticks 0..29");
  EXPECT_EQ(episodes, 0);
  // The existing file was not touched.
  EXPECT_EQ(read(dir.file("exists.json")), "{}");
}

TEST(EvalCommand, RedrawIsParsedAsATickAndADrawOfOneOrMore) {
  NoiseRedraw d;
  EXPECT_FALSE(parse_redraw("40:3", d).has_value());
  EXPECT_EQ(d.tick, 40);
  EXPECT_EQ(d.draw, 3u);
  EXPECT_FALSE(parse_redraw("0:18446744073709551", d).has_value());
  EXPECT_EQ(d.draw, 18446744073709551u);
  for (const char* bad : {"40", "40:0", ":1", "40:", "-1:2", "4.5:1", "40:1:2", "a:b", ""}) {
    NoiseRedraw e;
    const auto p = parse_redraw(bad, e);
    ASSERT_TRUE(p.has_value()) << bad;
    EXPECT_NE(p->find("is not K:D, a tick K >= 0 and a draw D >= 1"), std::string::npos) << *p;
  }
}

// A redrawn evaluation is paired with the seeds' own: every trial the same up to the tick (here the
// calibration tick 0's forecast), its outcome from another future; and its JSON says so.
TEST(Evaluation, RedrawKeepsEachTrialsPastAndRecordsItsNoise) {
  EvalOptions o = small_options();
  o.planners = {"ekf-pf"};
  o.scene.wind.turbulence = 0.8;
  const EvalResult own = run_evaluation(o.scene, o);
  o.redraw = NoiseRedraw{5, 1};
  const EvalResult other = run_evaluation(o.scene, o);
  ASSERT_EQ(own.detail.size(), other.detail.size());
  int eps_differ = 0;
  for (std::size_t k = 0; k < own.detail.size(); ++k) {
    EXPECT_EQ(other.detail[k].p_catch[0], own.detail[k].p_catch[0]) << k;
    eps_differ += other.detail[k].eps != own.detail[k].eps;
  }
  EXPECT_EQ(eps_differ, static_cast<int>(own.detail.size()));
  const EvalResult back = parse_result(to_json_text(other), "other");
  ASSERT_TRUE(back.redraw.has_value());
  EXPECT_EQ(*back.redraw, (NoiseRedraw{5, 1}));
  EXPECT_FALSE(parse_result(to_json_text(own), "own").redraw.has_value());
  EXPECT_NE(table_text(other).find("noise redrawn from tick 5 on (draw 1)"), std::string::npos);
}

TEST(EvalCommand, ProgressBarOnlyWhenAsked) {
  EvalOptions o = small_options();
  o.trials = 1;
  o.planners = {"naive"};
  std::ostringstream out, err;
  ASSERT_EQ(eval_command(o, out, err), 0);
  EXPECT_EQ(err.str(), "");
  o.progress = true;
  std::ostringstream out2, err2;
  ASSERT_EQ(eval_command(o, out2, err2), 0);
  EXPECT_NE(err2.str().find("1/1 episodes"), std::string::npos) << err2.str();
  EXPECT_NE(err2.str().find('\r'), std::string::npos);
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

// ---- merge's refusals, on synthetic shards (no episodes) -------------------------------------------

EvalResult fake_shard(int index, int count) {
  EvalResult r;
  r.scene = "paper";
  r.scene_yaml = "name: paper\n";
  r.dt = 0.1;
  r.ticks = 80;
  r.seed = 7;
  r.trials = 4;
  r.planners = {"naive", "oracle"};
  r.shard_index = index;
  r.shard_count = count;
  for (int t : shard_trials(4, index, count))
    for (const auto& p : r.planners) {
      TrialResult d;
      d.trial = t;
      d.seed = 7 + static_cast<std::uint64_t>(t);
      d.planner = p;
      d.eps = 0.1 * (t + 1);
      d.success = d.eps <= 0.3;
      r.detail.push_back(d);
    }
  return r;
}

// The eval JSON's reader names the broken field by its place and says what it expected.
TEST(EvalJson, ABrokenFieldIsNamedWithWhatWasExpected) {
  const nlohmann::json good = nlohmann::json::parse(to_json_text(fake_shard(0, 2)));
  auto error_of = [&](const std::function<void(nlohmann::json&)>& edit) -> std::string {
    nlohmann::json j = good;
    edit(j);
    try {
      parse_result(j.dump(), "s.json");
      return "";
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error_of([](nlohmann::json&) {}), "");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["trials_detail"][1]["eps"] = "far"; }),
            "s.json: trials_detail[1].eps: expected a number");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["trials_detail"][2]["nees_mean"] = true; }),
            "s.json: trials_detail[2].nees_mean: expected a number or null");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["trials_detail"][0]["contacts"].erase("base_wall"); }),
            "s.json: trials_detail[0].contacts.base_wall: missing (not an evaluation JSON of docs/eval-format.md?)");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["trials_detail"][3]["trial"] = 4; }),
            "s.json: trials_detail[3].trial: out of range");  // trials 0..3
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["shard"]["count"] = 0; }),
            "s.json: shard.count: out of range [1, 10000000]");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["shard"] = 3; }), "s.json: shard: expected an object");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["seed"] = -7; }), "s.json: seed: expected a whole number >= 0");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["interrupted"] = "no"; }), "s.json: interrupted: expected true or false");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["redraw"] = {{"tick", 80}, {"draw", 1}}; }),
            "s.json: redraw.tick: expected a tick within the scene's ticks 0..79");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["redraw"] = {{"tick", 40}, {"draw", 0}}; }),
            "s.json: redraw.draw: expected a draw of 1 or more (0 is the seeds' own noise)");
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["redraw"] = {{"tick", 40}, {"draw", 1}}; }), "");
  // Keys beside the six contact counts are passed over (a later version may count more pairs).
  EXPECT_EQ(error_of([](nlohmann::json& j) { j["trials_detail"][0]["contacts"]["link_wall"] = 1; }), "");
}

class Merge : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const EvalResult& r) {
    const std::string p = dir_.file(name);
    std::ofstream(p) << to_json_text(r);
    return p;
  }
  // Exit 2 and a one-line message containing `needle`; nothing written.
  void expect_refused(const std::vector<std::string>& files, const std::string& needle) {
    std::ostringstream out, err;
    EXPECT_EQ(eval_merge_command(files, dir_.file("merged.json"), false, out, err), 2) << needle;
    const std::string e = err.str();
    EXPECT_NE(e.find(needle), std::string::npos) << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
    EXPECT_FALSE(fs::exists(dir_.file("merged.json")));
  }
  TempDir dir_;
};

TEST_F(Merge, AcceptsShardsThatCoverEveryTrialOnce) {
  const std::string a = write("a.json", fake_shard(0, 2)), b = write("b.json", fake_shard(1, 2));
  std::ostringstream out, err;
  ASSERT_EQ(eval_merge_command({a, b}, dir_.file("merged.json"), false, out, err), 0) << err.str();
  const EvalResult m = parse_result(read(dir_.file("merged.json")), "merged");
  ASSERT_EQ(m.detail.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(m.detail[k].trial, static_cast<int>(k / 2));
  // The output now exists: a second merge needs force.
  std::ostringstream out2, err2;
  EXPECT_EQ(eval_merge_command({a, b}, dir_.file("merged.json"), false, out2, err2), 2);
  EXPECT_EQ(eval_merge_command({a, b}, dir_.file("merged.json"), true, out2, err2), 0);
}

TEST_F(Merge, RejectsShardsOfOtherNoiseAndKeepsTheRedrawOfMatchingOnes) {
  EvalResult a = fake_shard(0, 2), b = fake_shard(1, 2);
  a.redraw = b.redraw = NoiseRedraw{40, 2};
  std::ostringstream out, err;
  ASSERT_EQ(eval_merge_command({write("a.json", a), write("b.json", b)}, dir_.file("same.json"), false, out, err), 0)
      << err.str();
  const EvalResult m = parse_result(read(dir_.file("same.json")), "same");
  ASSERT_TRUE(m.redraw.has_value());
  EXPECT_EQ(m.redraw->tick, 40);
  EXPECT_EQ(m.redraw->draw, 2u);
  b.redraw = NoiseRedraw{40, 3};
  expect_refused({write("a.json", a), write("b.json", b)}, "noise (redrawn from tick 40, draw 3) differs");
  b.redraw.reset();
  expect_refused({write("a.json", a), write("b.json", b)}, "noise (the seeds' own) differs");
}

TEST_F(Merge, RejectsAMissingShard) { expect_refused({write("a.json", fake_shard(0, 2))}, "in no shard"); }

TEST_F(Merge, RejectsOverlappingShards) {
  const std::string a = write("a.json", fake_shard(0, 2)), b = write("b.json", fake_shard(1, 2));
  expect_refused({a, b, a}, "appears in both");
}

TEST_F(Merge, RejectsADifferentSeed) {
  EvalResult s = fake_shard(1, 2);
  s.seed = 8;
  for (auto& d : s.detail) d.seed = 8 + static_cast<std::uint64_t>(d.trial);
  expect_refused({write("a.json", fake_shard(0, 2)), write("b.json", s)}, "seed");
}

TEST_F(Merge, RejectsADifferentScene) {
  EvalResult s = fake_shard(1, 2);
  s.scene_yaml = "name: gusty\n";
  expect_refused({write("a.json", fake_shard(0, 2)), write("b.json", s)}, "scene differs");
}

TEST_F(Merge, RejectsDifferentPlannerSettingsAndAcceptsTheSameInAnyOrder) {
  EvalResult a = fake_shard(0, 2), b = fake_shard(1, 2);
  a.settings = {{"solver.iterations", 7}, {"predictor.particles", 100}};
  b.settings = {{"predictor.particles", 100}, {"solver.iterations", 7}};
  std::ostringstream out, err;
  ASSERT_EQ(eval_merge_command({write("a.json", a), write("b.json", b)}, dir_.file("same.json"), false, out, err), 0)
      << err.str();
  EXPECT_EQ(parse_result(read(dir_.file("same.json")), "same").settings.size(), 2u);
  b.settings = {{"solver.iterations", 7}};
  expect_refused({write("a.json", a), write("b.json", b)}, "planner settings 'solver.iterations=7' differ");
  b.settings.clear();
  expect_refused({write("a.json", a), write("b.json", b)}, "planner settings (the defaults) differ");
}

TEST_F(Merge, RejectsDifferentPlannersOrTrialCounts) {
  EvalResult s = fake_shard(1, 2);
  s.planners = {"naive", "ekf"};
  for (auto& d : s.detail)
    if (d.planner == "oracle") d.planner = "ekf";
  expect_refused({write("a.json", fake_shard(0, 2)), write("b.json", s)}, "planners");
  EvalResult t = fake_shard(1, 2);
  t.trials = 5;
  expect_refused({write("a.json", fake_shard(0, 2)), write("c.json", t)}, "trials");
}

TEST_F(Merge, RejectsAFileThatIsNotAnEvaluation) {
  const std::string p = dir_.file("junk.json");
  std::ofstream(p) << "{\"format\": \"something-else\"}";
  expect_refused({p}, "junk.json");
  std::ofstream(p) << "not json at all";
  expect_refused({p}, "not valid JSON");
  expect_refused({dir_.file("absent.json")}, "cannot read");
}

}  // namespace
}  // namespace bc::eval
