// WebSessions: tokens that open a session once, at most N at once, idle ones expiring.
#include "daemon/web_sessions.hpp"

#include <gtest/gtest.h>

namespace zipfab::daemon {
namespace {

using namespace std::chrono_literals;

TEST(WebSessions, OpensFindsClosesAndExpires) {
  WebSessions sessions(2, 3600s);
  const auto t0 = WebSessions::Clock::time_point{} + 100000s;
  const auto a = sessions.open("phone", "hash-a", t0);
  const auto b = sessions.open("tablet", "hash-b", t0);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->size(), 64u);
  EXPECT_NE(*a, *b);
  EXPECT_FALSE(sessions.open("third", "hash-c", t0)) << "the limit is 2";
  const auto* found = sessions.find(*a, t0 + 10s);
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->key_name, "phone");
  EXPECT_EQ(found->key_sha256, "hash-a");
  EXPECT_EQ(found->csrf.size(), 64u);
  EXPECT_NE(found->csrf, *a);
  EXPECT_EQ(sessions.find(*a + "0", t0), nullptr);
  EXPECT_EQ(sessions.find("", t0), nullptr);
  sessions.close(*b);
  EXPECT_EQ(sessions.find(*b, t0), nullptr);
  EXPECT_TRUE(sessions.open("third", "hash-c", t0));
  // a was used at t0 + 10 s: it lives until an hour after that, and not longer.
  EXPECT_NE(sessions.find(*a, t0 + 3600s), nullptr);
  EXPECT_EQ(sessions.find(*a, t0 + 7201s), nullptr);
  EXPECT_EQ(sessions.size(), 0u);
}

}  // namespace
}  // namespace zipfab::daemon
