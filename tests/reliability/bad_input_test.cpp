// Bad input files beyond their parsers' own tests (docs/reliability.md): an oversized file and a
// directory given where a file is expected. Each is one error line of the reader's own type.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/keys.hpp"
#include "app/recorder.hpp"
#include "engine/scene_loader.hpp"

namespace bc {
namespace {
namespace fs = std::filesystem;

class Dir {
 public:
  Dir() : path_(fs::temp_directory_path() / ("bc-bad-input-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

TEST(BadInput, AnOversizedSceneFileIsRefusedWithItsSize) {
  Dir dir;
  // 2 MiB of comment lines: valid YAML, but no scene is a megabyte.
  {
    std::ofstream out(dir / "big.yaml");
    const std::string line = "# " + std::string(1022, 'x') + "\n";
    for (int i = 0; i < 2048; ++i) out << line;
  }
  try {
    load_scene(dir / "big.yaml");
    FAIL() << "accepted a 2 MiB scene";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field, "(file)");
    EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

template <class Error, class Read>
std::string message_of(const Read& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// Regression: a directory given to `balloon play --keys` read as an empty script, and the episode
// ran without the keys.
TEST(BadInput, ADirectoryWhereAFileIsExpectedIsOneErrorOfTheReadersType) {
  Dir dir;
  const std::string d = dir.str();
  EXPECT_EQ(message_of<SceneError>([&] { load_scene(d); }), d + ": (file): is a directory (expected a scene file)");
  EXPECT_EQ(message_of<LogError>([&] { read_log(d); }), d + ": (file): is a directory (expected a log file)");
  EXPECT_EQ(message_of<ScriptError>([&] { read_key_script(d); }), d + ": is a directory (expected a key script)");
  EXPECT_THROW(load_scene(dir / "missing.yaml"), SceneError);
  EXPECT_THROW(read_log(dir / "missing.jsonl"), LogError);
  EXPECT_THROW(read_key_script(dir / "missing.keys"), ScriptError);
}

}  // namespace
}  // namespace bc
