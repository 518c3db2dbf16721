// Helpers of the web server's end-to-end tests: a key made with `zipfab api-key create`, the
// daemon's web address, and multipart bodies as the page and the slicers send them.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tests/daemon_e2e/daemon_fixture.hpp"

namespace zipfab::test {

inline constexpr const char* kBoundary = "------------------------zipfabtestboundary";

inline std::string make_web_key(const DaemonFixture& daemon, const std::string& name) {
  const auto made = run_zipfab("api-key create " + name + " --config " + daemon.config().string());
  EXPECT_EQ(made.exit_code, 0) << made.err;
  return made.out.substr(0, made.out.find('\n'));
}

// The daemon's first web address, as daemon.info gives it: "HOST:PORT".
inline std::string web_address(const DaemonFixture& daemon) {
  return daemon.call("daemon.info")["http"].at(0).get<std::string>();
}

// A multipart/form-data body with `fields` and one file part "file" (boundary kBoundary).
inline std::string multipart_body(const std::vector<std::pair<std::string, std::string>>& fields,
                                  const std::string& file_name, const std::string& content) {
  std::string body;
  for (const auto& [name, value] : fields)
    body += std::string("--") + kBoundary + "\r\nContent-Disposition: form-data; name=\"" + name +
            "\"\r\n\r\n" + value + "\r\n";
  body += std::string("--") + kBoundary +
          "\r\nContent-Disposition: form-data; name=\"file\"; filename=\"" + file_name +
          "\"\r\nContent-Type: application/octet-stream\r\n\r\n" + content + "\r\n--" + kBoundary +
          "--\r\n";
  return body;
}

}  // namespace zipfab::test
