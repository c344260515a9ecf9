// How messages echo values: CapEcho's cut, count and character boundary; FormatNumber's
// integers, FormatNumbers' joined ones.
#include "base/message_text.h"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "base/problems.h"

namespace mpm {
namespace {

TEST(MessageTextTest, CapEchoKeepsShortValuesAndCutsLongOnes) {
  EXPECT_EQ(CapEcho("cube.obj"), "cube.obj");
  EXPECT_EQ(CapEcho(std::string(64, 'a')), std::string(64, 'a'));
  EXPECT_EQ(CapEcho(std::string(65, 'a')), std::string(64, 'a') + "... (65 characters)");
  EXPECT_EQ(CapEcho(std::string(100000, 'a')), std::string(64, 'a') + "... (100000 characters)");
}

TEST(MessageTextTest, CapEchoNeverSplitsACharacterNorKeepsControlCharacters) {
  // 63 ASCII bytes, then "é" (2 bytes) straddling the cut: the whole "é" goes.
  const std::string value = std::string(63, 'a') + "\xC3\xA9" + std::string(10, 'b');
  EXPECT_EQ(CapEcho(value), std::string(63, 'a') + "... (75 characters)");
  EXPECT_EQ(CapEcho("two\nlines\t"), "two?lines?");
}

TEST(MessageTextTest, FormatNumberPrintsIntegersAsIntegers) {
  EXPECT_EQ(FormatNumber(4294967295.0), "4294967295");
  EXPECT_EQ(FormatNumber(268435456.0), "268435456");
  EXPECT_EQ(FormatNumber(-3.0), "-3");
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(0.0083333333), "0.00833333");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");  // beyond 2^53: not an exact integer any more
  EXPECT_EQ(FormatNumber(1.0 / 0.0), "inf");
}

TEST(MessageTextTest, FormatNumbersJoinsWithSpacesUnpadded) {
  const double corner[] = {-0.1, 0.5, 4294967295.0};
  EXPECT_EQ(FormatNumbers(corner), "-0.1 0.5 4294967295");  // Eigen's << pads and says 4.29497e+09
  EXPECT_EQ(FormatNumbers({}), "");
}

TEST(MessageTextTest, ProblemsEchoThroughTheseRules) {
  Problems p;
  p.Check(false, "a", 4294967295.0, "is too big");
  p.Check(false, "b", std::uint8_t(7), "is no material");
  p.Check(false, "c", std::string(70, 'x'), "is too long");
  EXPECT_EQ(p.lines()[0], "a: 4294967295 is too big");
  EXPECT_EQ(p.lines()[1], "b: 7 is no material");
  EXPECT_EQ(p.lines()[2], "c: " + std::string(64, 'x') + "... (70 characters) is too long");
}

}  // namespace
}  // namespace mpm
