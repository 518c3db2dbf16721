// zipfabd's web page server against a real daemon and the simulated printer: a login with a key,
// the WebSocket's JSON-RPC (the socket's methods, its notifications), an upload from the page that
// pauses for the mesh and is confirmed over the WebSocket, and the journal naming the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"
#include "tests/daemon_e2e/web_client.hpp"
#include "tests/daemon_e2e/web_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
namespace http = web_client::http;

TEST(WebPage, LoginWebSocketMeshPauseConfirmedOnceAndTheJournalNamesTheKey) {
  DaemonFixture daemon("web-page");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n");
  const std::string key = make_web_key(daemon, "phone");
  daemon.start();
  const std::string at = web_address(daemon);

  const WebLogin login = web_login(at, key);
  EXPECT_EQ(login.name, "phone");
  EXPECT_THAT(login.set_cookie, HasSubstr("HttpOnly"));
  EXPECT_THAT(login.set_cookie, HasSubstr("SameSite=Strict"));
  EXPECT_EQ(login.csrf.size(), 64u);
  HttpTestClient page(at);
  const auto session = page.get("/api/session", {{"Cookie", login.cookie}});
  ASSERT_EQ(session.result_int(), 200) << session.body();
  EXPECT_EQ(json::parse(session.body())["name"], "phone");
  // The page itself needs no key, and may load only its own files.
  const auto index = page.get("/");
  ASSERT_EQ(index.result_int(), 200);
  EXPECT_THAT(index.body(), HasSubstr("<html"));
  EXPECT_THAT(std::string(index["Content-Security-Policy"]), HasSubstr("default-src 'self'"));

  WebSocketTestClient ws(at, login);
  // The same method table as the Unix socket.
  const auto info = ws.call("daemon.info");
  EXPECT_EQ(info["result"]["methods"], daemon.call("daemon.info")["methods"]);
  EXPECT_EQ(ws.call("events.subscribe")["result"]["subscribed"], true);
  const auto meshes = ws.call("profiles.list", {{"kind", "mesh"}});
  EXPECT_THAT(meshes["result"]["profiles"].dump(), HasSubstr("fiberglass window screen 0.3 mm"));
  EXPECT_EQ(ws.call("job.get", {{"job", 99}})["error"]["code"], -32000);

  // The page uploads the table leg: multipart with the session's cookie and CSRF token.
  const auto design = read_text(source_path("examples/table-leg.yaml"));
  const auto uploaded =
      page.post("/api/files/local",
                multipart_body({{"print", "true"}, {"printer", "sim1"}}, "table-leg.yaml", design),
                {{"Content-Type", std::string("multipart/form-data; boundary=") + kBoundary},
                 {"Cookie", login.cookie},
                 {"Origin", "http://" + at},
                 {"X-CSRF-Token", login.csrf}});
  ASSERT_EQ(uploaded.result_int(), 201) << uploaded.body();
  const auto reply = json::parse(uploaded.body());
  EXPECT_EQ(reply["files"]["local"]["name"], "table-leg.yaml");
  const long long id = reply["zipfab"]["job"]["id"];

  // Progress and the pause arrive as notifications.
  int layers_seen = 0;
  json paused;
  while (paused.is_null()) {
    const auto note = ws.next_notification();
    if (note["method"] == "notify.event" && note["params"]["event"] == "layer") ++layers_seen;
    if (note["method"] == "notify.event" && note["params"]["event"] == "paused")
      paused = note["params"];
    ASSERT_NE(note["params"].value("state", ""), "failed") << note.dump();
  }
  EXPECT_GE(layers_seen, 1);
  EXPECT_EQ(paused["reason"], "mesh");
  const auto status = ws.call("printer.status", {{"printer", "sim1"}})["result"];
  EXPECT_EQ(status["job"]["confirm"], "mesh-placed");
  EXPECT_EQ(status["job"]["mesh"], "fiberglass window screen 0.3 mm");
  // The banner's layout is one of the job's files.
  const auto job = ws.call("job.get", {{"job", id}})["result"];
  std::string layout;
  for (const auto& artifact : job["artifacts"])
    if (artifact["role"] == "layout") layout = artifact["file"];
  ASSERT_FALSE(layout.empty()) << job.dump();
  const auto svg =
      page.get("/api/jobs/" + std::to_string(id) + "/files/" + layout, {{"Cookie", login.cookie}});
  EXPECT_EQ(svg.result_int(), 200);
  EXPECT_EQ(std::string(svg[http::field::content_type]), "image/svg+xml");
  EXPECT_THAT(svg.body(), HasSubstr("<svg"));

  EXPECT_EQ(ws.call("job.resume", {{"job", id}, {"confirm", "bed-cleared"}})["error"]["code"],
            -32001);
  EXPECT_EQ(ws.call("job.resume", {{"job", id}, {"confirm", "mesh-placed"}})["result"]["job"]["id"],
            id);
  daemon.wait_status(id, "done", std::chrono::seconds(300));
  int confirmations = 0;
  for (const auto& event : daemon.journal(id)) {
    if (event["event"] != "confirmed") continue;
    ++confirmations;
    EXPECT_EQ(event["user"], (json{{"name", "phone"}, {"via", "web"}, {"address", "127.0.0.1"}}));
  }
  EXPECT_EQ(confirmations, 1);
  // Submitted by the same key.
  EXPECT_EQ(daemon.journal(id).front()["user"]["name"], "phone");
}

TEST(WebPage, LogoutEndsTheSessionAndARevokedKeyEndsItsSessions) {
  DaemonFixture daemon("web-logout");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n  max_sessions: 2\n");
  const std::string key = make_web_key(daemon, "phone");
  daemon.start();
  const std::string at = web_address(daemon);
  const auto first = web_login(at, key);
  const auto second = web_login(at, key);
  // The third is one too many.
  HttpTestClient client(at);
  const auto third =
      client.post("/api/login", json{{"key", key}}.dump(), {{"Content-Type", "application/json"}});
  EXPECT_EQ(third.result_int(), 503) << third.body();
  EXPECT_THAT(third.body(), HasSubstr("http.max_sessions"));
  // Logging out needs the token too.
  EXPECT_EQ(client.post("/api/logout", "", {{"Cookie", first.cookie}, {"Origin", "http://" + at}})
                .result_int(),
            403);
  EXPECT_EQ(
      client
          .post(
              "/api/logout", "",
              {{"Cookie", first.cookie}, {"Origin", "http://" + at}, {"X-CSRF-Token", first.csrf}})
          .result_int(),
      200);
  EXPECT_EQ(client.get("/api/session", {{"Cookie", first.cookie}}).result_int(), 401);
  EXPECT_EQ(client.get("/api/session", {{"Cookie", second.cookie}}).result_int(), 200);
  ASSERT_EQ(run_zipfab("api-key revoke phone --config " + daemon.config().string()).exit_code, 0);
  EXPECT_EQ(client.get("/api/session", {{"Cookie", second.cookie}}).result_int(), 401);
}

}  // namespace
}  // namespace zipfab::test
