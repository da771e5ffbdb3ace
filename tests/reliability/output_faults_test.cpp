// Output faults (docs/reliability.md): a write that fails is an error, never a silently short file.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "app/recorder.hpp"
#include "engine/scene.hpp"

namespace bc {
namespace {

TEST(OutputFaults, ALogWriteToAFullDiskThrowsInsteadOfLeavingAShortLog) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  RecordingHeader h;
  h.scene = paper_scene();
  TickRecord r;
  r.planner = "naive";
  // /dev/full accepts the open and fails every write with ENOSPC: the header's line, a tick line or,
  // once the stream's buffer is flushed, close() must report it.
  EXPECT_THROW(
      {
        LogWriter w("/dev/full", h);
        for (int i = 0; i < 100; ++i) w.write(r);
        w.close();
      },
      std::runtime_error);
}

}  // namespace
}  // namespace bc
