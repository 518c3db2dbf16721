// LineProtocol: framing, checksums, stripping, limits and numbering.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "printer/line_protocol.hpp"

namespace zipfab::printer {
namespace {

// An independent checksum: the definition from the RepRap wiki, written differently (sum of
// bits per position, parity) so that a shared mistake with LineProtocol::checksum is unlikely.
int reference_checksum(const std::string& s) {
  int result = 0;
  for (int bit = 0; bit < 8; ++bit) {
    int ones = 0;
    for (unsigned char c : s) ones += (c >> bit) & 1;
    if (ones % 2) result |= 1 << bit;
  }
  return result;
}

TEST(LineProtocolChecksum, KnownExamples) {
  // "N0 M110 N0*125" is the reset line quoted by OctoPrint and the RepRap wiki.
  EXPECT_EQ(LineProtocol::checksum("N0 M110 N0"), 125);
  EXPECT_EQ(LineProtocol::checksum("N1 G28"), 18);
  EXPECT_EQ(LineProtocol::checksum("N-1 M110"), 15);  // what Printrun sends before a print
  EXPECT_EQ(LineProtocol::checksum("N12 G1 X5"), 86);
  EXPECT_EQ(LineProtocol::checksum(""), 0);
  EXPECT_EQ(LineProtocol::checksum("A"), 'A');
}

TEST(LineProtocolChecksum, MatchesIndependentImplementation) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> len(0, 90), ch(32, 126);
  for (int i = 0; i < 2000; ++i) {
    std::string s;
    const int n = len(rng);
    for (int k = 0; k < n; ++k) s += static_cast<char>(ch(rng));
    ASSERT_EQ(LineProtocol::checksum(s), reference_checksum(s)) << s;
  }
}

TEST(LineProtocolFrame, FramesAsMarlinExpects) {
  EXPECT_EQ(LineProtocol::frame(1, "G28"), "N1 G28*18");
  EXPECT_EQ(LineProtocol::frame(0, "M110 N0"), "N0 M110 N0*125");
  EXPECT_EQ(LineProtocol::frame(-1, "M110"), "N-1 M110*15");
  const std::string framed = LineProtocol::frame(2, "G1 X10 Y5 F3000");
  EXPECT_EQ(framed, "N2 G1 X10 Y5 F3000*122");
  EXPECT_EQ(LineProtocol::framed_bytes(2, "G1 X10 Y5 F3000"), framed.size() + 1);
}

TEST(LineProtocolFrame, ChecksumCoversEveryByteBeforeStar) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> n(0, 2000000), ch(33, 126);
  for (int i = 0; i < 500; ++i) {
    std::string cmd = "G1";
    for (int k = 0; k < 10; ++k) {
      char c = static_cast<char>(ch(rng));
      if (c == '*' || c == ';') c = 'X';
      cmd += c;
    }
    const std::int64_t number = n(rng);
    const std::string framed = LineProtocol::frame(number, cmd);
    const auto star = framed.rfind('*');
    ASSERT_NE(star, std::string::npos);
    EXPECT_EQ(std::stoi(framed.substr(star + 1)), reference_checksum(framed.substr(0, star)));
    EXPECT_EQ(framed.substr(0, framed.find(' ')), "N" + std::to_string(number));
  }
}

TEST(LineProtocolStrip, CommentsWhitespaceAndLineEnds) {
  EXPECT_EQ(LineProtocol::strip("G1 X5 ; move"), "G1 X5");
  EXPECT_EQ(LineProtocol::strip("  G1 X5\t\r\n"), "G1 X5");
  EXPECT_EQ(LineProtocol::strip("; only a comment"), "");
  EXPECT_EQ(LineProtocol::strip(";LAYER:3"), "");
  EXPECT_EQ(LineProtocol::strip(""), "");
  EXPECT_EQ(LineProtocol::strip("   \t  "), "");
  EXPECT_EQ(LineProtocol::strip("M117 hello ; world ; again"), "M117 hello");
  EXPECT_EQ(LineProtocol::strip("G1 X1;no space"), "G1 X1");
  // Interior spacing is the author's; we do not rewrite commands.
  EXPECT_EQ(LineProtocol::strip("G1  X1   Y2"), "G1  X1   Y2");
}

TEST(LineProtocolPrepare, Kinds) {
  EXPECT_EQ(LineProtocol::prepare("").kind, LineKind::empty);
  EXPECT_EQ(LineProtocol::prepare(";TYPE:outer_wall").kind, LineKind::empty);
  EXPECT_EQ(LineProtocol::prepare("  \r\n").kind, LineKind::empty);

  const auto cmd = LineProtocol::prepare("G1 X1 Y2 E0.5 ; wall");
  EXPECT_EQ(cmd.kind, LineKind::command);
  EXPECT_EQ(cmd.text, "G1 X1 Y2 E0.5");

  const auto host = LineProtocol::prepare("@pause mesh layer=3 ; mesh placement");
  EXPECT_EQ(host.kind, LineKind::host);
  EXPECT_EQ(host.text, "@pause mesh layer=3");
  EXPECT_EQ(LineProtocol::prepare("   @pause mesh").kind, LineKind::host);
  EXPECT_TRUE(LineProtocol::is_host_line("@pause mesh"));
  EXPECT_FALSE(LineProtocol::is_host_line("M117 @home"));
  EXPECT_FALSE(LineProtocol::is_host_line(";@pause"));  // a comment, not a host line
}

TEST(LineProtocolLimits, BoundaryIsMaxLineBytesIncludingNewline) {
  LineProtocol p(96);
  EXPECT_EQ(p.max_line_bytes(), 96u);
  EXPECT_EQ(LineProtocol().max_line_bytes(), LineProtocol::kMarlinMaxCmdSize);
  // Build a command whose framed line (with '\n') is exactly 96 bytes at N100.
  std::string cmd = "M117 ";
  while (LineProtocol::framed_bytes(100, cmd) < 96) cmd += 'a';
  ASSERT_EQ(LineProtocol::framed_bytes(100, cmd), 96u);
  EXPECT_TRUE(p.fits(100, cmd));
  EXPECT_NO_THROW(p.check_fits(100, cmd, 7));
  // The same command at a longer line number no longer fits.
  EXPECT_FALSE(p.fits(100000, cmd));
  // Three more bytes: the checksum may lose up to two digits, the line still grows.
  cmd += "aaa";
  EXPECT_FALSE(p.fits(100, cmd));
}

TEST(LineProtocolLimits, TooLongNamesTheSourceLine) {
  LineProtocol p(96);
  const std::string cmd = "M117 " + std::string(100, 'x');
  try {
    p.check_fits(5, cmd, 42);
    FAIL() << "expected LineTooLongError";
  } catch (const LineTooLongError& e) {
    EXPECT_EQ(e.source_line(), 42u);
    EXPECT_EQ(e.framed_bytes(), LineProtocol::framed_bytes(5, cmd));
    const std::string what = e.what();
    EXPECT_NE(what.find("line 42"), std::string::npos) << what;
    EXPECT_NE(what.find("96"), std::string::npos) << what;
  }
  // It is an input error (CLI exit code 2).
  EXPECT_THROW(p.check_fits(5, cmd, 1), InputError);
  EXPECT_THROW(p.frame_next(cmd), LineTooLongError);
  EXPECT_EQ(p.next_line_number(), 1);  // a refused line does not use up a number
}

TEST(LineProtocolNumbering, StartsAtOneAndCounts) {
  LineProtocol p;
  EXPECT_EQ(p.next_line_number(), 1);
  EXPECT_EQ(p.frame_next("G28"), "N1 G28*18");
  EXPECT_EQ(p.last_line_number(), 1);
  const std::string second = p.frame_next("G1 X5");
  EXPECT_EQ(second.substr(0, 3), "N2 ");
  EXPECT_EQ(p.next_line_number(), 3);
}

TEST(LineProtocolNumbering, ResetAndM110) {
  LineProtocol p;
  p.frame_next("G28");
  p.frame_next("G28");
  EXPECT_EQ(p.reset(), "N0 M110 N0*125");
  EXPECT_EQ(p.next_line_number(), 1);  // Marlin's last_N is 0 after it, so N1 follows
  EXPECT_EQ(p.frame_next("G28"), "N1 G28*18");

  const std::string r = p.reset(500);
  EXPECT_EQ(r, LineProtocol::frame(500, "M110 N500"));
  EXPECT_EQ(p.next_line_number(), 501);

  // An M110 from the file itself takes its own number.
  const std::string m = p.frame_next("M110 N7");
  EXPECT_EQ(m, LineProtocol::frame(7, "M110 N7"));
  EXPECT_EQ(p.next_line_number(), 8);
  // Without N it is numbered like any other line.
  EXPECT_EQ(p.frame_next("M110"), LineProtocol::frame(8, "M110"));
  EXPECT_EQ(p.next_line_number(), 9);
}

TEST(LineProtocolM110, Recognition) {
  std::optional<std::int64_t> n;
  EXPECT_TRUE(LineProtocol::is_m110("M110", &n));
  EXPECT_FALSE(n.has_value());
  EXPECT_TRUE(LineProtocol::is_m110("M110 N42", &n));
  EXPECT_EQ(n, 42);
  EXPECT_TRUE(LineProtocol::is_m110("m110 n3", &n));
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(LineProtocol::is_m110("M110 N-1", &n));
  EXPECT_EQ(n, -1);
  EXPECT_FALSE(LineProtocol::is_m110("M1100"));
  EXPECT_FALSE(LineProtocol::is_m110("M11"));
  EXPECT_FALSE(LineProtocol::is_m110("G110"));
}

TEST(LineProtocolUnframe, RoundTripAndErrors) {
  const std::string framed = LineProtocol::frame(123, "G1 X5 Y3");
  const auto u = LineProtocol::unframe(framed);
  EXPECT_EQ(u.line_number, 123);
  EXPECT_TRUE(u.has_checksum());
  EXPECT_TRUE(u.checksum_ok());
  EXPECT_EQ(u.command, "G1 X5 Y3");

  auto bad = framed;
  bad[5] = 'Q';  // corrupt one byte of the command
  EXPECT_FALSE(LineProtocol::unframe(bad).checksum_ok());

  const auto none = LineProtocol::unframe("N5 G28");
  EXPECT_EQ(none.line_number, 5);
  EXPECT_FALSE(none.has_checksum());
  EXPECT_FALSE(none.checksum_ok());
  EXPECT_EQ(none.command, "G28");

  const auto plain = LineProtocol::unframe("  G28 X");
  EXPECT_FALSE(plain.line_number.has_value());
  EXPECT_EQ(plain.command, "G28 X");

  const auto negative = LineProtocol::unframe("N-1 M110*15");
  EXPECT_EQ(negative.line_number, -1);
  EXPECT_TRUE(negative.checksum_ok());
  EXPECT_EQ(negative.command, "M110");

  // The checksum follows the LAST '*', as in Marlin (strrchr), so '*' may appear in text.
  const std::string star = LineProtocol::frame(9, "M117 a*b");
  const auto s = LineProtocol::unframe(star);
  EXPECT_TRUE(s.checksum_ok());
  EXPECT_EQ(s.command, "M117 a*b");
}

}  // namespace
}  // namespace zipfab::printer
