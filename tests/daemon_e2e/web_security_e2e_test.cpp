// The web server's refusals against a real daemon: no key, a wrong key and a revoked key get 401
// and change nothing; a cross-origin change, a missing CSRF token, an upload over the limit and a
// file name that climbs out are refused; job files are only the job's own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/web_client.hpp"
#include "tests/daemon_e2e/web_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kGcode = "G28\nG1 Z0.3 F600\nG1 X10 Y10 E1 F1200\nG1 X20 Y10 E2\n";

std::map<std::string, std::string> form_headers(std::map<std::string, std::string> more = {}) {
  more["Content-Type"] = std::string("multipart/form-data; boundary=") + kBoundary;
  return more;
}

std::size_t files_in(const fs::path& dir) {
  std::error_code error;
  std::size_t count = 0;
  for (const auto& item : fs::directory_iterator(dir, error))
    count += item.is_regular_file() ? 1 : 0;
  return count;
}

TEST(WebSecurity, NoKeyAWrongKeyAndARevokedKeyGet401AndChangeNothing) {
  DaemonFixture daemon("web-refused");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n");
  const std::string key = make_web_key(daemon, "slicer");
  const std::string revoked = make_web_key(daemon, "old");
  ASSERT_EQ(run_zipfab("api-key revoke old --config " + daemon.config().string()).exit_code, 0);
  daemon.start();
  const std::string at = web_address(daemon);
  const std::string upload = multipart_body({{"print", "true"}}, "part.gcode", kGcode);
  for (const std::string& bad : {std::string(), key + "0", revoked}) {
    SCOPED_TRACE(bad.empty() ? "no key" : bad);
    HttpTestClient client(at);
    const std::map<std::string, std::string> with =
        bad.empty() ? std::map<std::string, std::string>{}
                    : std::map<std::string, std::string>{{"X-Api-Key", bad}};
    auto headers = form_headers(with);
    EXPECT_EQ(HttpTestClient(at).post("/api/files/local", upload, headers).result_int(), 401);
    EXPECT_EQ(client.get("/api/job", with).result_int(), 401);
    EXPECT_EQ(client.get("/api/printer", with).result_int(), 401);
    EXPECT_EQ(client.get("/api/version", with).result_int(), 401);
    EXPECT_EQ(client.get("/api/jobs/1/files/plates/plate-1.gcode", with).result_int(), 401);
    EXPECT_ANY_THROW(WebSocketTestClient(at, std::nullopt, bad));
  }
  EXPECT_EQ(daemon.call("job.list")["jobs"].size(), 0u);
  EXPECT_EQ(files_in(daemon.state_dir() / "uploads"), 0u);
  // The right key does it.
  const auto ok =
      HttpTestClient(at).post("/api/files/local", upload, form_headers({{"X-Api-Key", key}}));
  EXPECT_EQ(ok.result_int(), 201) << ok.body();
  EXPECT_EQ(daemon.call("job.list")["jobs"].size(), 1u);
}

TEST(WebSecurity, CrossOriginChangesMissingTokensBigUploadsAndClimbingNamesAreRefused) {
  DaemonFixture daemon("web-origin");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n  upload_max_mb: 1\n");
  const std::string key = make_web_key(daemon, "phone");
  daemon.start();
  const std::string at = web_address(daemon);
  const auto login = web_login(at, key);
  const std::string upload = multipart_body({{"print", "true"}}, "part.gcode", kGcode);
  const auto as_page = [&](std::map<std::string, std::string> more) {
    more["Cookie"] = login.cookie;
    return form_headers(std::move(more));
  };
  // Another site's page, with the browser's cookie and even the right token.
  const auto cross = HttpTestClient(at).post(
      "/api/files/local", upload,
      as_page({{"Origin", "http://evil.example"}, {"X-CSRF-Token", login.csrf}}));
  EXPECT_EQ(cross.result_int(), 403);
  EXPECT_THAT(cross.body(), HasSubstr("cross-origin"));
  // The page's origin without the token, or with a wrong one.
  EXPECT_EQ(HttpTestClient(at)
                .post("/api/files/local", upload, as_page({{"Origin", "http://" + at}}))
                .result_int(),
            403);
  EXPECT_EQ(HttpTestClient(at)
                .post("/api/files/local", upload,
                      as_page({{"Origin", "http://" + at}, {"X-CSRF-Token", login.csrf + "x"}}))
                .result_int(),
            403);
  // A WebSocket from another origin, or without the token.
  EXPECT_ANY_THROW(WebSocketTestClient(at, login, "", "http://evil.example"));
  WebLogin no_token = login;
  no_token.csrf = "0";
  EXPECT_ANY_THROW(WebSocketTestClient(at, no_token));
  EXPECT_EQ(daemon.call("job.list")["jobs"].size(), 0u);

  // Over the upload limit (1 MB here).
  const auto big = HttpTestClient(at).post(
      "/api/files/local",
      multipart_body({{"print", "true"}}, "big.gcode", std::string(1536 << 10, ';')),
      form_headers({{"X-Api-Key", key}}));
  EXPECT_EQ(big.result_int(), 413);
  // Names that climb out of the upload folder, or hide, or are not prints.
  for (const char* name :
       {"../x.gcode", "..", "a/b.gcode", "..\\x.gcode", ".hidden.gcode", "x.sh", "/etc/passwd"}) {
    SCOPED_TRACE(name);
    const auto refused = HttpTestClient(at).post(
        "/api/files/local", multipart_body({{"print", "true"}}, std::string(name), kGcode),
        form_headers({{"X-Api-Key", key}}));
    EXPECT_EQ(refused.result_int(), 400) << refused.body();
  }
  EXPECT_EQ(
      HttpTestClient(at)
          .post("/api/files/local",
                multipart_body({{"print", "false"}, {"path", "../../etc"}}, "ok.gcode", kGcode),
                form_headers({{"X-Api-Key", key}}))
          .result_int(),
      400);
  // A body that is not multipart, or is cut off.
  EXPECT_EQ(HttpTestClient(at)
                .post("/api/files/local", "just text",
                      {{"X-Api-Key", key}, {"Content-Type", "text/plain"}})
                .result_int(),
            400);
  EXPECT_EQ(HttpTestClient(at)
                .post("/api/files/local", upload.substr(0, upload.size() - 30),
                      form_headers({{"X-Api-Key", key}}))
                .result_int(),
            400);
  EXPECT_EQ(daemon.call("job.list")["jobs"].size(), 0u);
  EXPECT_EQ(files_in(daemon.state_dir() / "uploads"), 0u);
  EXPECT_FALSE(fs::exists(daemon.state_dir() / "x.gcode"));
  EXPECT_EQ(files_in(daemon.state_dir() / "uploads" / ".incoming"), 0u) << "an upload left behind";

  // A stored upload (print=false) starts nothing; a job's files are only its own.
  const auto stored = HttpTestClient(at).post(
      "/api/files/local", multipart_body({{"print", "false"}}, "keep.gcode", kGcode),
      form_headers({{"X-Api-Key", key}}));
  EXPECT_EQ(stored.result_int(), 201);
  EXPECT_FALSE(json::parse(stored.body()).contains("zipfab"));
  EXPECT_EQ(read_text(daemon.state_dir() / "uploads" / "keep.gcode"), kGcode);
  EXPECT_EQ(daemon.call("job.list")["jobs"].size(), 0u);
  const auto printed =
      HttpTestClient(at).post("/api/files/local", upload, form_headers({{"X-Api-Key", key}}));
  ASSERT_EQ(printed.result_int(), 201) << printed.body();
  const auto id =
      std::to_string(json::parse(printed.body())["zipfab"]["job"]["id"].get<long long>());
  daemon.wait_status(std::stoll(id), "done", std::chrono::seconds(120));
  HttpTestClient client(at);
  EXPECT_EQ(
      client.get("/api/jobs/" + id + "/files/plates/plate-1.gcode", {{"X-Api-Key", key}}).body(),
      kGcode);
  for (const char* path : {"/files/../events.jsonl", "/files/../../../api-keys",
                           "/files/events.jsonl", "/files/input/part.gcode", "/files/"}) {
    SCOPED_TRACE(path);
    EXPECT_EQ(client.get("/api/jobs/" + id + std::string(path), {{"X-Api-Key", key}}).result_int(),
              404);
  }
  EXPECT_EQ(
      client.get("/api/jobs/999/files/plates/plate-1.gcode", {{"X-Api-Key", key}}).result_int(),
      404);
}

}  // namespace
}  // namespace zipfab::test
