// ControlServer over real Unix sockets: framing, JSON-RPC errors, limits and subscribers.
#include <gtest/gtest.h>

#include "tests/daemon/control_server_fixture.hpp"

namespace zipfab::daemon::test {
namespace {

TEST_F(ControlServerTest, RoundTripAndHandlerErrors) {
  start_server();
  ControlClient client(socket_path_);
  EXPECT_EQ(client.call("echo", {{"a", 1}, {"b", "two"}}), (json{{"a", 1}, {"b", "two"}}));
  try {
    client.call("fail");
    FAIL() << "no error";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), -32001);
    EXPECT_STREQ(e.what(), "wrong state");
  }
  try {
    client.call("boom");
    FAIL() << "no error";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), -32603);
    EXPECT_STREQ(e.what(), "internal error: boom");
  }
  try {
    client.call("no.such.method");
    FAIL() << "no error";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), -32601);
  }
  // The connection survives handler errors.
  EXPECT_EQ(client.call("echo", {{"after", true}}), (json{{"after", true}}));
  EXPECT_EQ(on_io([this] { return server_->client_count(); }), 1u);
}

TEST_F(ControlServerTest, EchoesNumberStringAndNullIds) {
  start_server();
  ControlClient client(socket_path_);
  for (const json& id : {json(42), json("req-7"), json(nullptr), json(-3), json(1.5)}) {
    client.send_raw(request(id, "echo", {{"x", 1}}));
    json reply = raw_reply(client);
    EXPECT_EQ(reply, (json{{"jsonrpc", "2.0"}, {"id", id}, {"result", {{"x", 1}}}}));
  }
}

TEST_F(ControlServerTest, AbsentParamsAreAnEmptyObject) {
  start_server();
  ControlClient client(socket_path_);
  client.send_raw(R"({"jsonrpc":"2.0","id":1,"method":"echo"})"
                  "\n");
  EXPECT_EQ(raw_reply(client)["result"], json::object());
  client.send_raw(R"({"jsonrpc":"2.0","id":2,"method":"echo","params":null})"
                  "\n");
  EXPECT_EQ(raw_reply(client)["result"], json::object());
}

TEST_F(ControlServerTest, MalformedRequestsGetTheirCodeAndTheConnectionSurvives) {
  start_server();
  ControlClient client(socket_path_);
  struct Case {
    std::string line;
    int code;
    json id;
  };
  const std::vector<Case> cases = {
      {"{bad json", -32700, nullptr},
      {"{\"jsonrpc\":\"2.0\",\"id\":12,\"method\":\"echo\",\"params\":{\"s\":\"\xff\"}}", -32700,
       nullptr},
      {"[1,2]", -32600, nullptr},
      {"\"just a string\"", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":5})", -32600, 5},
      {R"({"jsonrpc":"2.0","id":6,"method":7})", -32600, 6},
      {R"({"jsonrpc":"1.0","id":7,"method":"echo"})", -32600, 7},
      {R"({"id":8,"method":"echo"})", -32600, 8},
      {R"({"jsonrpc":"2.0","id":{"a":1},"method":"echo"})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":[1],"method":"echo"})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":true,"method":"echo"})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","id":9,"method":"echo","params":[1]})", -32602, 9},
      {R"({"jsonrpc":"2.0","id":10,"method":"echo","params":3})", -32602, 10},
      {R"({"jsonrpc":"2.0","id":11,"method":"nope"})", -32601, 11},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.line);
    client.send_raw(c.line + "\n");
    json reply = raw_reply(client);
    EXPECT_EQ(reply["jsonrpc"], "2.0");
    EXPECT_EQ(reply["id"], c.id);
    EXPECT_EQ(reply["error"]["code"], c.code);
    EXPECT_TRUE(reply["error"]["message"].is_string());
    EXPECT_FALSE(reply.contains("result"));
    EXPECT_EQ(client.call("echo", {{"ok", 1}}), (json{{"ok", 1}}));
  }
  // Deep nesting is refused before parsing (copying such a value would exhaust the stack).
  client.send_raw(std::string(300000, '[') + std::string(300000, ']') + "\n");
  EXPECT_EQ(
      raw_reply(client)["error"],
      (json{{"code", -32700}, {"message", "parse error: JSON nested deeper than 64 levels"}}));
  // Brackets inside strings (with escaped quotes) do not count.
  const std::string brackets = std::string(70, '[') + "\\\"{";
  client.send_raw(request(1, "echo", {{"s", brackets}}));
  EXPECT_EQ(raw_reply(client)["result"]["s"], brackets);
  client.send_raw("{bad json\n");
  EXPECT_EQ(raw_reply(client)["error"]["message"].get<std::string>().rfind("parse error", 0), 0u);
  client.send_raw(R"({"jsonrpc":"2.0","id":9,"method":"echo","params":[1]})"
                  "\n");
  EXPECT_EQ(raw_reply(client)["error"]["message"], "params must be an object");
}

// The line that used to end zipfabd, and its neighbours: numbers beyond a double, integers
// beyond 64 bits, nesting at the limit, long and odd strings, handlers that throw anything.
TEST_F(ControlServerTest, EdgeNumbersStringsAndNestingGetErrorsAndTheServerGoesOn) {
  start_server();
  ControlClient client(socket_path_);
  struct Case {
    std::string line;
    int code;  // 0: a result
    json id;
    std::string message;  // exact when given
  };
  const std::string zeros(400, '0');
  const std::vector<Case> cases = {
      {R"({"jsonrpc":"2.0","id":1e400,"method":"echo"})", -32700, nullptr,
       "number overflow parsing '1e400'"},
      {R"({"jsonrpc":"2.0","id":-1e400,"method":"echo"})", -32700, nullptr,
       "number overflow parsing '-1e400'"},
      {R"({"jsonrpc":"2.0","id":1,"method":"echo","params":{"job":1e309}})", -32700, nullptr,
       "number overflow parsing '1e309'"},
      {R"({"jsonrpc":"2.0","id":1)" + zeros + R"(,"method":"echo"})", -32700, nullptr, ""},
      {R"({"jsonrpc":"2.0","id":1e-400,"method":"echo"})", 0, 0.0, ""},
      {R"({"jsonrpc":"2.0","id":18446744073709551615,"method":"echo"})", 0,
       json(18446744073709551615ull), ""},
      {R"({"jsonrpc":"2.0","id":-9223372036854775808,"method":"echo"})", 0,
       json(std::numeric_limits<long long>::min()), ""},
      {R"({"jsonrpc":"2.0","id":NaN,"method":"echo"})", -32700, nullptr, ""},
      {R"({"jsonrpc":"2.0","id":Infinity,"method":"echo"})", -32700, nullptr, ""},
      {R"({"jsonrpc":"2.0","id":"\ud800","method":"echo"})", -32700, nullptr, ""},
      {R"({"jsonrpc":"2.0","id":"a\u0000b","method":"echo"})", 0, std::string("a\0b", 3), ""},
      {R"({"jsonrpc":"2.0","id":3,"method":"throw.int"})", -32603, 3,
       "internal error: unknown exception"},
      {R"({"jsonrpc":"2.0","id":4,"method":"throw.json"})", -32603, 4, ""},
      {R"({"jsonrpc":2.0,"id":5,"method":"echo"})", -32600, 5,
       "invalid request: \"jsonrpc\" must be \"2.0\""},
      {R"({"jsonrpc":"2.0","id":6,"id":7,"method":"echo"})", 0, 7, ""},
      {std::string(64, '[') + std::string(64, ']'), -32600, nullptr,
       "invalid request: not a JSON object"},
      {R"({"jsonrpc":"2.0","id":8,"method":"echo","params":{"a":)" + std::string(62, '[') +
           std::string(62, ']') + "}}",
       0, 8, ""},
      {R"({"jsonrpc":"2.0","id":9,"method":"echo","params":{"a":)" + std::string(64, '[') +
           std::string(64, ']') + "}}",
       -32700, nullptr, "parse error: JSON nested deeper than 64 levels"},
      {"\"" + std::string(100000, 'x'), -32700, nullptr, ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.line.substr(0, 120));
    client.send_raw(c.line + "\n");
    json reply = raw_reply(client);
    EXPECT_EQ(reply["jsonrpc"], "2.0");
    EXPECT_EQ(reply["id"], c.id);
    if (c.code == 0) {
      EXPECT_TRUE(reply.contains("result")) << reply.dump();
    } else {
      EXPECT_EQ(reply["error"]["code"], c.code) << reply.dump();
      const auto message = reply["error"]["message"].get<std::string>();
      if (!c.message.empty()) {
        EXPECT_EQ(message, c.message);
      }
      // Whatever the request held, the message echoes a bounded part of it.
      EXPECT_LE(message.size(), 320u) << message;
    }
    EXPECT_EQ(client.call("echo", {{"ok", 1}}), (json{{"ok", 1}}));
  }
  EXPECT_EQ(on_io([this] { return server_->client_count(); }), 1u);
}

TEST_F(ControlServerTest, EmptyLinesAndCarriageReturnsAreFramingOnly) {
  start_server();
  ControlClient client(socket_path_);
  // Split across sends, with CRLF and blank lines: exactly two replies, in order.
  client.send_raw("\n\r\n{\"jsonrpc\":\"2.0\",\"id\":1,\"meth");
  client.send_raw("od\":\"echo\",\"params\":{\"n\":1}}\r\n\n{\"jsonrpc\":\"2.0\",\"id\":2,");
  client.send_raw("\"method\":\"echo\"}\n");
  EXPECT_EQ(raw_reply(client)["id"], 1);
  EXPECT_EQ(raw_reply(client)["id"], 2);
  EXPECT_EQ(client.call("echo", {{"n", 3}}), (json{{"n", 3}}));
  EXPECT_EQ(calls_.load(), 3);
}

TEST_F(ControlServerTest, NotificationRequestsRunButGetNoReply) {
  start_server();
  ControlClient client(socket_path_);
  client.send_raw(R"({"jsonrpc":"2.0","method":"echo","params":{}})"
                  "\n");
  client.send_raw(R"({"jsonrpc":"2.0","method":"fail"})"
                  "\n");
  client.send_raw(R"({"jsonrpc":"2.0","method":"echo","params":[1]})"
                  "\n");
  client.send_raw(request(77, "echo"));
  EXPECT_EQ(raw_reply(client)["id"], 77);
  EXPECT_EQ(calls_.load(), 3);  // echo, fail, echo(77); the bad-params one never reaches it
}

TEST_F(ControlServerTest, TooLargeLineIsRefusedThenClosedOthersCarryOn) {
  start_server();
  ControlClient other(socket_path_);
  const std::string expected =
      R"({"jsonrpc":"2.0","id":null,"error":{"code":-32002,"message":"request too large: more than 1048576 bytes without a newline"}})";
  {
    ControlClient big(socket_path_);
    big.send_raw(std::string((1 << 20) + 1, 'x') + "\n");
    EXPECT_EQ(big.read_raw_line(kTimeout), expected);
    EXPECT_EQ(big.read_raw_line(kTimeout), std::nullopt);  // closed by the server
  }
  {
    // Detected before any newline arrives.
    ControlClient big(socket_path_);
    big.send_raw(std::string((1 << 20) + 1, '{'));
    EXPECT_EQ(big.read_raw_line(kTimeout), expected);
    EXPECT_EQ(big.read_raw_line(kTimeout), std::nullopt);
  }
  {
    // A line of exactly the limit is fine.
    ControlClient exact(socket_path_);
    std::string line = request(1, "echo", {{"s", ""}});
    line.pop_back();
    const std::size_t padding = (1 << 20) - line.size();
    line = request(1, "echo", {{"s", std::string(padding, 'p')}});
    ASSERT_EQ(line.size(), (1u << 20) + 1);
    exact.send_raw(line);
    EXPECT_EQ(raw_reply(exact)["result"]["s"].get<std::string>().size(), padding);
  }
  EXPECT_EQ(other.call("echo", {{"still", "here"}}), (json{{"still", "here"}}));
  ControlClient fresh(socket_path_);
  EXPECT_EQ(fresh.call("echo"), json::object());
  EXPECT_TRUE(eventually([this] { return server_->client_count() == 2; }));
}

TEST_F(ControlServerTest, ClientsThatVanishMidRequestOrMidReplyAreRemoved) {
  start_server();
  ControlClient survivor(socket_path_);
  int half = raw_connect(socket_path_);
  raw_send(half, R"({"jsonrpc":"2.0","id":1,"met)");
  close(half);
  // Asks for a big reply and leaves before reading it: the server's write fails (EPIPE).
  for (int i = 0; i < 5; ++i) {
    int leaver = raw_connect(socket_path_);
    raw_send(leaver, request(i, "echo", {{"s", std::string(512 * 1024, 'z')}}));
    close(leaver);
  }
  EXPECT_TRUE(eventually([this] { return server_->client_count() == 1; }));
  EXPECT_EQ(survivor.call("echo", {{"n", 1}}), (json{{"n", 1}}));
}

TEST_F(ControlServerTest, SubscriberThatStopsReadingIsDroppedOthersGetEverything) {
  start_server();
  int stalled = raw_connect(socket_path_, 4096);
  raw_send(stalled, request(1, "events.subscribe"));
  EXPECT_EQ(json::parse(raw_read_line(stalled))["result"], (json{{"subscribed", true}}));

  ControlClient reader(socket_path_);
  reader.subscribe();
  ASSERT_EQ(on_io([this] { return server_->subscriber_count(); }), 2u);

  // 20 batches of 1000 notifications of ~1 KB: 20 MB in all. Each batch waits for the reading
  // subscriber, so only the stalled one falls behind.
  const std::string padding(1000, 'n');
  constexpr int kBatches = 20;
  constexpr int kPerBatch = 1000;
  long long expected_seq = 0;
  for (int batch = 0; batch < kBatches; ++batch) {
    on_io([&] {
      for (int i = 0; i < kPerBatch; ++i) {
        server_->notify("notify.event",
                        {{"job", 1}, {"seq", batch * kPerBatch + i}, {"pad", padding}});
      }
      return 0;
    });
    for (int i = 0; i < kPerBatch; ++i) {
      auto notification = reader.next_notification(kTimeout);
      ASSERT_TRUE(notification.has_value());
      ASSERT_EQ((*notification)["params"]["seq"], expected_seq);
      ++expected_seq;
    }
  }
  EXPECT_EQ(on_io([this] { return server_->subscriber_count(); }), 1u);
  EXPECT_EQ(on_io([this] { return server_->client_count(); }), 1u);

  // The stalled client gets a prefix of the stream and then the end of it.
  std::size_t received = 0;
  char buffer[65536];
  for (;;) {
    ssize_t n = recv(stalled, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    received += static_cast<std::size_t>(n);
  }
  close(stalled);
  EXPECT_LT(received, 20u * 1000 * 1000);
  EXPECT_EQ(reader.call("echo", {{"alive", true}}), (json{{"alive", true}}));
}

TEST_F(ControlServerTest, TenSubscribersEachGetAThousandNotificationsInOrder) {
  start_server();
  std::vector<std::unique_ptr<ControlClient>> clients;
  for (int i = 0; i < 10; ++i) {
    clients.push_back(std::make_unique<ControlClient>(socket_path_));
    clients.back()->subscribe();
  }
  ASSERT_EQ(on_io([this] { return server_->subscriber_count(); }), 10u);
  on_io([this] {
    for (int seq = 1; seq <= 1000; ++seq)
      server_->notify("notify.event", {{"job", 3}, {"seq", seq}});
    return 0;
  });
  for (auto& client : clients) {
    for (int seq = 1; seq <= 1000; ++seq) {
      auto notification = client->next_notification(kTimeout);
      ASSERT_TRUE(notification.has_value());
      ASSERT_EQ(*notification,
                (json{{"method", "notify.event"}, {"params", {{"job", 3}, {"seq", seq}}}}));
    }
    EXPECT_EQ(client->next_notification(0ms), std::nullopt);
  }
}

TEST_F(ControlServerTest, JobFilterPassesItsJobAndAllStatus) {
  start_server();
  ControlClient all(socket_path_);
  all.subscribe();
  ControlClient job2(socket_path_);
  job2.subscribe(2);
  ControlClient none(socket_path_);
  on_io([this] {
    server_->notify("notify.event", {{"job", 1}, {"seq", 1}});
    server_->notify("notify.event", {{"job", 2}, {"seq", 2}});
    server_->notify("notify.status", {{"name", "mk3"}});
    server_->notify("notify.event", {{"job", 2}, {"seq", 3}});
    return 0;
  });
  // Each call's reply comes after the notifications queued before it; call() keeps them.
  for (auto* client : {&all, &job2, &none}) client->call("echo");
  auto drain = [](ControlClient& client) {
    std::vector<json> params;
    while (auto n = client.next_notification(0ms)) params.push_back((*n)["params"]);
    return params;
  };
  EXPECT_EQ(drain(all), (std::vector<json>{{{"job", 1}, {"seq", 1}},
                                           {{"job", 2}, {"seq", 2}},
                                           {{"name", "mk3"}},
                                           {{"job", 2}, {"seq", 3}}}));
  EXPECT_EQ(
      drain(job2),
      (std::vector<json>{{{"job", 2}, {"seq", 2}}, {{"name", "mk3"}}, {{"job", 2}, {"seq", 3}}}));
  EXPECT_TRUE(drain(none).empty());
  try {
    none.call("events.subscribe", {{"job", "seven"}});
    FAIL() << "no error";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), -32602);
  }
}

}  // namespace
}  // namespace zipfab::daemon::test
