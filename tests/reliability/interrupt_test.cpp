// Interruption (docs/reliability.md), on the real `balloon` binary: SIGINT during run, eval and play
// ends with exit 130 and complete, valid outputs; SIGKILL leaves nothing under the final names, only
// temporary files named as such, which the next run removes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/recorder.hpp"

#ifndef BC_BALLOON_EXE
#error "BC_BALLOON_EXE (the balloon binary's path) must be defined by the build"
#endif

namespace bc {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Generous: the sanitizer build is several times slower, and CI machines are shared.
constexpr double kTimeout = 120.0;  // s

class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("bc-rel-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  fs::path path_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The paper scene lasting `duration` s, written to `path`.
void write_scene(const std::string& path, double duration) {
  std::string text = read_file(std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml");
  const std::size_t at = text.find("\nduration: ");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, "duration: " + std::to_string(duration));
  std::ofstream(path) << text;
}

// The balloon binary with `args`, stdout and stderr to files.
pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  std::vector<std::string> argv_s = {BC_BALLOON_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) ::_exit(127);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

bool wait_until(const std::function<bool()>& ready, double seconds = kTimeout) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The exit code, 128 + N for a death by signal N (as a shell reports it), -1 on a timeout (killed).
int wait_exit(pid_t pid) {
  int status = 0;
  const bool done = wait_until([&] { return ::waitpid(pid, &status, WNOHANG) == pid; });
  if (!done) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -2;
}

// Whether the process has a handler installed for `sig` (Linux: SigCgt in /proc/PID/status), so that
// a test signals it only once the command can act on the signal.
bool catches(pid_t pid, int sig) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("SigCgt:", 0) == 0) {
      const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
      return (mask >> (sig - 1)) & 1ULL;
    }
  }
  return false;
}

// Lines in the first file of `dir` whose name starts with `prefix` (0 if none).
int lines_of_partial(const Scratch& dir, const std::string& prefix) {
  for (const std::string& f : dir.files()) {
    if (f.rfind(prefix, 0) == 0) {
      const std::string text = read_file(dir / f);
      return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    }
  }
  return 0;
}

int decoded_frames(const std::string& path) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return 0;
  cv::Mat frame;
  int n = 0;
  while (cap.read(frame) && !frame.empty()) ++n;
  return n;
}

// The log is complete and valid: it parses (the reader checks every line and the summary's ticks),
// ends with a summary marked interrupted, and stopped before T.
void expect_interrupted_log(const std::string& path, const std::string& command, int full_ticks) {
  Recording rec;
  ASSERT_NO_THROW(rec = read_log(path)) << read_file(path).substr(0, 300);
  EXPECT_EQ(rec.header.command, command);
  EXPECT_TRUE(rec.summary.interrupted);
  ASSERT_FALSE(rec.records.empty());
  EXPECT_EQ(rec.summary.ticks, rec.records.back().tick);
  EXPECT_LT(rec.summary.ticks, full_ticks);
  EXPECT_GE(rec.summary.ticks, 5);  // the signal came after five tick lines
  const std::string text = read_file(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
}

TEST(Interrupt, SigintDuringRunLeavesACompleteLogAndAPlayableVideo) {
  Scratch dir;
  write_scene(dir / "long.yaml", 60.0);  // 600 ticks: minutes of rendering, far more than the test waits
  const pid_t pid = spawn({"run", "--scene", dir / "long.yaml", "--seed", "4", "--log", dir / "run.jsonl", "--video",
                           dir / "run.mp4", "--width", "320", "--height", "320"},
                          dir / "out.txt", dir / "err.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_until([&] { return lines_of_partial(dir, "run.partial-") >= 6; })) << read_file(dir / "err.txt");
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130) << read_file(dir / "err.txt");
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"err.txt", "long.yaml", "out.txt", "run.jsonl", "run.mp4"}));
  expect_interrupted_log(dir / "run.jsonl", "run", 600);
  EXPECT_GT(decoded_frames(dir / "run.mp4"), 0);
  EXPECT_NE(read_file(dir / "out.txt").find("interrupted=true"), std::string::npos) << read_file(dir / "out.txt");
}

TEST(Interrupt, SigtermDuringRunIsHandledLikeSigint) {
  Scratch dir;
  write_scene(dir / "long.yaml", 60.0);
  const pid_t pid = spawn({"run", "--scene", dir / "long.yaml", "--planner", "naive", "--log", dir / "run.jsonl"},
                          dir / "out.txt", dir / "err.txt");
  ASSERT_TRUE(wait_until([&] { return lines_of_partial(dir, "run.partial-") >= 6; })) << read_file(dir / "err.txt");
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 130) << read_file(dir / "err.txt");
  expect_interrupted_log(dir / "run.jsonl", "run", 600);
}

TEST(Interrupt, SigintDuringPlayLeavesACompleteLogAndAPlayableVideo) {
  Scratch dir;
  write_scene(dir / "long.yaml", 60.0);
  std::ofstream(dir / "k.keys") << "wait 3\nm\nleft x2\nm\n";
  const pid_t pid = spawn({"play", "--scene", dir / "long.yaml", "--keys", dir / "k.keys", "--log", dir / "play.jsonl",
                           "--video", dir / "play.mp4", "--width", "320", "--height", "320"},
                          dir / "out.txt", dir / "err.txt");
  ASSERT_TRUE(wait_until([&] { return lines_of_partial(dir, "play.partial-") >= 12; })) << read_file(dir / "err.txt");
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130) << read_file(dir / "err.txt");
  EXPECT_EQ(dir.files(),
            (std::vector<std::string>{"err.txt", "k.keys", "long.yaml", "out.txt", "play.jsonl", "play.mp4"}));
  expect_interrupted_log(dir / "play.jsonl", "play", 600);
  EXPECT_GT(decoded_frames(dir / "play.mp4"), 0);
}

TEST(Interrupt, SigintDuringEvalWritesTheCompletedTrialsMarkedInterrupted) {
  Scratch dir;
  const std::string scene = std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml";
  const pid_t pid = spawn({"eval", "--scene", scene, "--planners", "naive", "--trials", "100000", "--jobs", "1",
                           "--json", dir / "eval.json", "--csv", dir / "eval.csv"},
                          dir / "out.txt", dir / "err.txt");
  ASSERT_TRUE(wait_until([&] { return catches(pid, SIGINT); })) << read_file(dir / "err.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // some episodes (tens of ms each)
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 130) << read_file(dir / "err.txt");
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"err.txt", "eval.csv", "eval.json", "out.txt"}));
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(read_file(dir / "eval.json")));
  EXPECT_EQ(j.at("interrupted"), true);
  // The CSV has a header and one row per completed trial: as many as the JSON's detail.
  const std::string csv = read_file(dir / "eval.csv");
  const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_GT(rows, 0);
  if (j.contains("detail")) {
    EXPECT_EQ(static_cast<std::size_t>(rows), j.at("detail").size());
  }
  EXPECT_NE(read_file(dir / "err.txt").find("interrupted"), std::string::npos);
}

TEST(Interrupt, SigkillLeavesOnlyNamedTemporaryFilesWhichTheNextRunRemoves) {
  Scratch dir;
  write_scene(dir / "long.yaml", 60.0);
  const std::vector<std::string> outputs = {"--log", dir / "run.jsonl", "--video", dir / "run.mp4",
                                            "--width", "320", "--height", "320"};
  std::vector<std::string> args = {"run", "--scene", dir / "long.yaml", "--planner", "naive"};
  args.insert(args.end(), outputs.begin(), outputs.end());
  const pid_t pid = spawn(args, dir / "out.txt", dir / "err.txt");
  ASSERT_TRUE(wait_until([&] { return lines_of_partial(dir, "run.partial-") >= 6; })) << read_file(dir / "err.txt");
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
  const std::string p = std::to_string(pid);
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"err.txt", "long.yaml", "out.txt", "run.partial-" + p + ".jsonl",
                                                   "run.partial-" + p + ".mp4"}));
  // The partial log is what it says: a log without its summary, which the reader refuses.
  EXPECT_THROW(read_log(dir / ("run.partial-" + p + ".jsonl")), LogError);

  // The next run writing the same outputs removes them and writes its own.
  write_scene(dir / "short.yaml", 0.5);
  args = {"run", "--scene", dir / "short.yaml", "--planner", "naive"};
  args.insert(args.end(), outputs.begin(), outputs.end());
  const pid_t again = spawn(args, dir / "out.txt", dir / "err.txt");
  EXPECT_EQ(wait_exit(again), 0) << read_file(dir / "err.txt");
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"err.txt", "long.yaml", "out.txt", "run.jsonl", "run.mp4",
                                                   "short.yaml"}));
  const Recording rec = read_log(dir / "run.jsonl");
  EXPECT_FALSE(rec.summary.interrupted);
  EXPECT_EQ(rec.summary.ticks, 5);
}

TEST(Interrupt, SigkillDuringEvalLeavesNoOutputUnderItsFinalName) {
  Scratch dir;
  const std::string scene = std::string(BC_SOURCE_DIR) + "/assets/scenes/paper.yaml";
  const pid_t pid = spawn({"eval", "--scene", scene, "--planners", "naive", "--trials", "100000", "--jobs", "1",
                           "--json", dir / "eval.json"},
                          dir / "out.txt", dir / "err.txt");
  ASSERT_TRUE(wait_until([&] { return catches(pid, SIGINT); })) << read_file(dir / "err.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"err.txt", "out.txt"}));
}

}  // namespace
}  // namespace bc
