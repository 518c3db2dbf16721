// WindowPolicy: when the credit window is on, and which oks are stray (exact cases, with the
// reply parser's reading of Marlin's own lines).
#include "printer/window_policy.hpp"

#include <gtest/gtest.h>

#include "printer/reply_parser.hpp"

namespace zipfab::printer {
namespace {

using Kind = WindowPolicy::OkKind;

TEST(WindowPolicy, AutoStartsInCreditOnlyWithAdvancedOk) {
  WindowPolicy with(WindowMode::automatic, 1000);
  EXPECT_TRUE(with.start(true).credit);
  EXPECT_TRUE(with.credit());
  WindowPolicy without(WindowMode::automatic, 1000);
  EXPECT_FALSE(without.start(false).credit);
  WindowPolicy forced(WindowMode::credit, 1000);
  EXPECT_TRUE(forced.start(false).credit);
  WindowPolicy pong(WindowMode::ping_pong, 1000);
  EXPECT_FALSE(pong.start(true).credit);
}

TEST(WindowPolicy, ALineErrorEndsCreditAndACleanStretchBringsItBack) {
  WindowPolicy policy(WindowMode::automatic, 3);
  policy.start(true);
  auto change = policy.line_error("the printer refused a line (Resend: 12)");
  ASSERT_TRUE(change);
  EXPECT_FALSE(change->credit);
  EXPECT_EQ(change->reason,
            "the printer refused a line (Resend: 12): one line at a time, credit again after 3 "
            "lines without an error");
  EXPECT_FALSE(policy.line_error("again"));  // already ping-pong: no second change
  EXPECT_FALSE(policy.acknowledged());
  EXPECT_FALSE(policy.acknowledged());
  EXPECT_FALSE(policy.line_error("an error in ping-pong starts the count again"));
  EXPECT_FALSE(policy.acknowledged());
  EXPECT_FALSE(policy.acknowledged());
  change = policy.acknowledged();
  ASSERT_TRUE(change);
  EXPECT_TRUE(change->credit);
  EXPECT_EQ(change->reason, "3 lines without a line error");
  EXPECT_TRUE(policy.credit());
}

TEST(WindowPolicy, ZeroCleanLinesNeverComesBackAndForcedModesNeverSwitch) {
  WindowPolicy never(WindowMode::automatic, 0);
  never.start(true);
  ASSERT_TRUE(never.line_error("x"));
  for (int i = 0; i < 10000; ++i) ASSERT_FALSE(never.acknowledged());
  EXPECT_FALSE(never.credit());
  WindowPolicy forced(WindowMode::credit, 1);
  forced.start(true);
  EXPECT_FALSE(forced.line_error("x"));
  EXPECT_TRUE(forced.credit());
}

TEST(WindowPolicy, PlainOksEndCreditForGood) {
  WindowPolicy policy(WindowMode::automatic, 1);
  policy.start(true);
  ASSERT_TRUE(policy.plain_oks());
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(policy.acknowledged());
  EXPECT_FALSE(policy.credit());
}

TEST(WindowPolicy, AnOkWithPlannerAndBufferButNoLineIsStray) {
  WindowPolicy policy(WindowMode::automatic, 1000);
  policy.start(true);
  const auto tail_ok = ReplyParser::parse("ok P15 B3");
  EXPECT_EQ(policy.classify(tail_ok, false, false), Kind::stray_unnumbered);
  // The host's own unnumbered M108 accounts for it.
  EXPECT_EQ(policy.classify(tail_ok, true, false), Kind::normal);
  // The ok after a refused line is bare; M105's carries temperatures.
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok"), false, false), Kind::normal);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok T:210.00 /210.00 B:60.00 /60.00 @:0 B@:0"),
                            false, false),
            Kind::normal);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N12 P15 B3"), false, false), Kind::normal);
}

TEST(WindowPolicy, AnOkWhoseLineDoesNotAdvanceIsStrayUnlessAnM110IsInFlight) {
  WindowPolicy policy(WindowMode::automatic, 1000);
  policy.start(true);
  policy.note_ok_line(40);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N41 P15 B3"), false, false), Kind::normal);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N40 P15 B3"), false, false),
            Kind::stray_repeated);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N7 P15 B3"), false, false),
            Kind::stray_repeated);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N0 P15 B3"), false, true), Kind::normal);
  policy.numbering_reset();
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok N1 P15 B3"), false, false), Kind::normal);
}

TEST(WindowPolicy, WithoutAdvancedOkNothingIsStray) {
  WindowPolicy policy(WindowMode::automatic, 1000);
  policy.start(false);
  EXPECT_EQ(policy.classify(ReplyParser::parse("ok P15 B3"), false, false), Kind::normal);
  WindowPolicy plain(WindowMode::automatic, 1000);
  plain.start(true);
  plain.plain_oks();
  EXPECT_EQ(plain.classify(ReplyParser::parse("ok P15 B3"), false, false), Kind::normal);
}

TEST(WindowPolicy, NamesOfModes) {
  EXPECT_EQ(to_string(WindowMode::automatic), "auto");
  EXPECT_EQ(to_string(WindowMode::ping_pong), "ping-pong");
  EXPECT_EQ(to_string(WindowMode::credit), "credit");
  EXPECT_EQ(to_string(StrayPolicy::warn), "warn");
}

}  // namespace
}  // namespace zipfab::printer
