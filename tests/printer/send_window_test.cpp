// SendWindow without a link: what may be sent with the lines in flight, what an ok covers, what
// ADVANCED_OK's B says of the ring, and the resend cursor over the history.
#include "printer/send_window.hpp"

#include <gtest/gtest.h>

#include <string>

using zipfab::printer::SendWindow;

namespace {

SendWindow::Line line(std::int64_t n, std::size_t bytes) {
  SendWindow::Line out;
  out.n = n;
  out.bytes = bytes;
  out.command = "G1 X" + std::to_string(n);
  return out;
}

SendWindow::Sent sent(std::int64_t n) {
  return {n, "N" + std::to_string(n) + " G1*0", "G1", {}, std::nullopt};
}

}  // namespace

TEST(SendWindow, PingPongSendsOneLineAndCreditFillsTheRingAndTheSlots) {
  SendWindow window({128, 4, 512});
  EXPECT_TRUE(window.allows(100, false)) << "nothing in flight: any line goes";
  window.sent(line(1, 30));
  EXPECT_FALSE(window.allows(10, false)) << "ping-pong: one line at a time";
  EXPECT_TRUE(window.allows(30, true));
  window.sent(line(2, 30));
  window.sent(line(3, 30));
  // 90 bytes in the 128-byte ring, of which 127 are usable (one slot tells full from empty):
  // a line of 37 bytes fits, one of 38 does not.
  EXPECT_TRUE(window.allows(37, true));
  EXPECT_FALSE(window.allows(38, true));
  EXPECT_TRUE(window.fits_ring(37));
  EXPECT_FALSE(window.fits_ring(38));
  window.sent(line(4, 10));
  // Four lines before any B: BUFSIZE 4 slots are all taken.
  EXPECT_FALSE(window.allows(1, true));
  EXPECT_EQ(window.bytes_in_flight(), 100U);
}

TEST(SendWindow, AnOkCoversEveryLineBeforeItsOwn) {
  SendWindow window({128, 4, 512});
  for (int n = 1; n <= 4; ++n) window.sent(line(n, 20));
  EXPECT_EQ(window.count_through(3), 3U);
  EXPECT_EQ(window.count_through(9), 0U) << "a stale ok covers nothing";
  EXPECT_EQ(window.take_front().n, 1);
  EXPECT_EQ(window.count_through(3), 2U);
  EXPECT_EQ(window.bytes_in_flight(), 60U);
  EXPECT_EQ(window.count_through_first([](const SendWindow::Line& l) { return l.n == 4; }), 3U);
  EXPECT_TRUE(window.any([](const SendWindow::Line& l) { return l.n == 2; }));
  window.clear_in_flight();
  EXPECT_TRUE(window.empty());
  EXPECT_EQ(window.bytes_in_flight(), 0U);
}

TEST(SendWindow, TheQueueAnOkReportsHasLeftTheRing) {
  SendWindow window({64, 8, 512});
  for (int n = 1; n <= 5; ++n) window.sent(line(n, 20));
  // The idle queue had 7 free (BUFSIZE 8). The ok of line 1 (acknowledged first, as the
  // streamer does) says 4 free: line 1 and the next 3 sat in the queue when it was sent.
  window.note_queue(0, false, 7);
  EXPECT_EQ(window.queued_known(), 0U);
  window.take_front();
  window.note_queue(1, true, 4);
  EXPECT_EQ(window.free_slots(), 4);
  EXPECT_EQ(window.queued_known(), 3U);
  // Lines 2-4 are in the queue, not the ring: only line 5 (20 bytes) is in the ring.
  EXPECT_TRUE(window.allows(43, true));
  EXPECT_FALSE(window.allows(44, true));
  // An ok for a line not in flight proves nothing about the ones that follow.
  window.note_queue(9, false, 4);
  EXPECT_EQ(window.queued_known(), 0U);
  EXPECT_FALSE(window.allows(4, true)) << "all 80 bytes may be in the ring again";
  // Line 2's ok with 6 free: it and line 3 were in the queue.
  window.take_front();
  window.note_queue(2, true, 6);
  EXPECT_EQ(window.queued_known(), 1U);
  window.sent(line(7, 20));  // a gap in the numbers: the count stops before it
  window.take_front();
  window.note_queue(3, true, 3);
  EXPECT_EQ(window.queued_known(), 2U) << "lines 4 and 5, not 7";
}

TEST(SendWindow, ResendsRunOverTheHistoryAndStopWhereItEnds) {
  SendWindow window({128, 4, 3});
  for (int n = 1; n <= 5; ++n) window.remember(sent(n));
  EXPECT_EQ(window.find_sent(2), nullptr) << "history_lines 3 keeps lines 3 to 5";
  ASSERT_NE(window.find_sent(4), nullptr);
  EXPECT_EQ(window.find_sent(4)->n, 4);
  EXPECT_FALSE(window.resending());
  window.resend(4, 5);
  ASSERT_TRUE(window.resending());
  EXPECT_EQ(window.next_resend()->n, 4);
  window.resent();
  EXPECT_EQ(window.next_resend()->n, 5);
  window.resent();
  EXPECT_FALSE(window.resending());
  window.resend(1, 5);
  EXPECT_TRUE(window.resending());
  EXPECT_EQ(window.next_resend(), nullptr) << "line 1 is no longer in the history";
  EXPECT_EQ(window.resend_next(), 1);
}
