// WebSessions: the browsers logged in to zipfabd's web page. A login with an API key opens a
// session: a random token for the cookie (HttpOnly, SameSite=Strict) and a CSRF token the page
// sends back with every change. At most `max_sessions` at once; an idle one expires.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <optional>
#include <string>

namespace zipfab::daemon {

struct WebSession {
  std::string key_name;    // who: journalled with what the session does
  std::string key_sha256;  // of the key it logged in with: the session ends with the key
  std::string csrf;        // X-CSRF-Token (and ?csrf= on the WebSocket) must equal it
  std::chrono::steady_clock::time_point last_used;
};

class WebSessions {
 public:
  using Clock = std::chrono::steady_clock;

  WebSessions(std::size_t max_sessions, std::chrono::seconds idle_limit);

  // A new session; its cookie token is `token`. Nothing when `max_sessions` are open (idle ones
  // are expired first).
  std::optional<std::string> open(std::string key_name, std::string key_sha256,
                                  Clock::time_point now);
  // The session of a cookie token, its idle time restarted; nullptr when there is none.
  WebSession* find(const std::string& token, Clock::time_point now);
  void close(const std::string& token);

  std::size_t size() const { return sessions_.size(); }
  std::size_t max_sessions() const { return max_sessions_; }

  static constexpr const char* cookie_name = "zipfab_session";

 private:
  void expire(Clock::time_point now);

  std::size_t max_sessions_;
  std::chrono::seconds idle_limit_;
  std::map<std::string, WebSession> sessions_;  // by SHA-256 of the token: no timing on the token
};

}  // namespace zipfab::daemon
