// The keyboard scripts of `balloon play`: what a well-formed script parses to, the FILE:LINE:COL of
// every class of malformed entry, the commands of the motion keys, and the window's key codes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/keys.hpp"
#include "app/window.hpp"

namespace bc {
namespace {

TEST(KeyScript, ParsesKeysCountsWaitsAndCommentsWithTheirPositions) {
  const std::string text =
      "# a tour\n"
      "space\n"
      "  n x10   # ten steps\n"
      "\n"
      "wait 3\r\n"
      "\tleft x2\n"
      "q";
  const KeyScript s = parse_key_script(text, "t.keys");
  ASSERT_EQ(s.entries.size(), 5u);
  const std::vector<std::string> keys = {"space", "n", "", "left", "q"};
  const std::vector<int> counts = {1, 10, 3, 2, 1};
  const std::vector<int> lines = {2, 3, 5, 6, 7};
  const std::vector<int> columns = {1, 3, 1, 2, 1};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(s.entries[i].key, keys[i]) << i;
    EXPECT_EQ(s.entries[i].count, counts[i]) << i;
    EXPECT_EQ(s.entries[i].line, lines[i]) << i;
    EXPECT_EQ(s.entries[i].column, columns[i]) << i;
  }
  EXPECT_TRUE(parse_key_script("", "empty.keys").entries.empty());
  EXPECT_TRUE(parse_key_script("# only a comment\n\n   \n", "c.keys").entries.empty());
}

TEST(KeyScript, EveryKeyOfTheMapIsAcceptedAndTheLargestCountToo) {
  for (const KeyInfo& k : key_map()) {
    const KeyScript s = parse_key_script(std::string(k.name) + " x10000000\n", "k.keys");
    ASSERT_EQ(s.entries.size(), 1u) << k.name;
    EXPECT_EQ(s.entries[0].count, 10'000'000) << k.name;
  }
  EXPECT_EQ(key_map().size(), 23u);  // space n p m, 4 arrows, a d w s, 1-6, b r c h q
}

struct BadCase {
  std::string text;
  int line, column;
  std::string words;  // a part of the message
};

TEST(KeyScript, MalformedEntriesNameTheirFileLineAndColumn) {
  const std::vector<BadCase> cases = {
      {"space\nfly\n", 2, 1, "unknown key 'fly'"},
      {"n x0\n", 1, 3, "malformed count 'x0'"},
      {"n x\n", 1, 3, "malformed count 'x'"},
      {"n 10\n", 1, 3, "malformed count '10'"},
      {"n x-2\n", 1, 3, "malformed count 'x-2'"},
      {"n x1.5\n", 1, 3, "malformed count 'x1.5'"},
      {"n x10000001\n", 1, 3, "malformed count"},
      {"n x99999999999999999999\n", 1, 3, "malformed count"},
      {"# c\n\nwait\n", 3, 5, "wait needs a tick count"},
      {"wait abc\n", 1, 6, "malformed count 'abc'"},
      {"wait x3\n", 1, 6, "malformed count 'x3'"},
      {"wait 0\n", 1, 6, "malformed count '0'"},
      {"   left x2 x3\n", 1, 12, "unexpected 'x3'"},
      {"Q\n", 1, 1, "key names are lower case: 'q'"},
      {"7\n", 1, 1, "unknown key '7'"},
      {"space\n\tz x2\n", 2, 2, "unknown key 'z'"},
      {"p\xff\n", 1, 1, "unknown key 'p\\xff'"},
  };
  for (const BadCase& c : cases) {
    try {
      parse_key_script(c.text, "bad.keys");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const ScriptError& e) {
      const std::string where = "bad.keys:" + std::to_string(c.line) + ":" + std::to_string(c.column) + ": ";
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(where, 0), 0u) << what << " (expected " << where << ")";
      EXPECT_NE(what.find(c.words), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(e.line, c.line);
      EXPECT_EQ(e.column, c.column);
    }
  }
  try {
    read_key_script("no/such/dir/x.keys");
    ADD_FAILURE() << "read a missing file";
  } catch (const ScriptError& e) {
    EXPECT_EQ(std::string(e.what()), "no/such/dir/x.keys: cannot open for reading");
  }
}

TEST(Keys, MotionKeysCommandOneAxisAtItsLimit) {
  RobotParams p;
  p.max_base_accel = 1.5;
  p.max_joint_accel = 4.0;
  const std::vector<std::pair<std::string, Eigen::Vector4d>> expected = {
      {"left", {-1.5, 0, 0, 0}}, {"right", {1.5, 0, 0, 0}}, {"up", {0, 1.5, 0, 0}}, {"down", {0, -1.5, 0, 0}},
      {"a", {0, 0, 4.0, 0}},     {"d", {0, 0, -4.0, 0}},    {"w", {0, 0, 0, 4.0}}, {"s", {0, 0, 0, -4.0}}};
  for (const auto& [key, u] : expected) {
    const auto c = motion_command(key, p);
    ASSERT_TRUE(c.has_value()) << key;
    EXPECT_EQ(*c, u) << key;
  }
  for (const char* k : {"space", "n", "p", "m", "1", "r", "c", "q"}) EXPECT_FALSE(motion_command(k, p)) << k;
  EXPECT_EQ(overlay_number("1"), 1);
  EXPECT_EQ(overlay_number("6"), 6);
  EXPECT_EQ(overlay_number("7"), 0);
  EXPECT_STREQ(overlay_name(4), "particles");
}

TEST(Keys, WindowKeyCodesMapToKeyNames) {
  // X11 keysyms (GTK and Qt), with modifier bits above 16, and the Windows codes.
  EXPECT_EQ(key_from_code(0xff51), "left");
  EXPECT_EQ(key_from_code(0xff52), "up");
  EXPECT_EQ(key_from_code(0xff53), "right");
  EXPECT_EQ(key_from_code(0xff54), "down");
  EXPECT_EQ(key_from_code(0x10ff53), "right");
  EXPECT_EQ(key_from_code(0x250000), "left");
  EXPECT_EQ(key_from_code(0x280000), "down");
  EXPECT_EQ(key_from_code(' '), "space");
  EXPECT_EQ(key_from_code('p'), "p");
  EXPECT_EQ(key_from_code('P'), "p");
  EXPECT_EQ(key_from_code('4'), "4");
  EXPECT_EQ(key_from_code(27), "q");  // Esc
  EXPECT_FALSE(key_from_code(-1));
  EXPECT_FALSE(key_from_code('x'));
  EXPECT_FALSE(key_from_code('9'));
  EXPECT_FALSE(key_from_code(0xffbe));  // F1
}

}  // namespace
}  // namespace bc
