#include "daemon/web_sessions.hpp"

#include "daemon/api_key_store.hpp"
#include "printer/print_hash.hpp"

namespace zipfab::daemon {

WebSessions::WebSessions(std::size_t max_sessions, std::chrono::seconds idle_limit)
    : max_sessions_(max_sessions), idle_limit_(idle_limit) {}

std::optional<std::string> WebSessions::open(std::string key_name, std::string key_sha256,
                                             Clock::time_point now) {
  expire(now);
  if (sessions_.size() >= max_sessions_) return std::nullopt;
  std::string token = ApiKeyStore::random_hex(32);
  sessions_[printer::Sha256::hex(token)] = {std::move(key_name), std::move(key_sha256),
                                            ApiKeyStore::random_hex(32), now};
  return token;
}

WebSession* WebSessions::find(const std::string& token, Clock::time_point now) {
  expire(now);
  // Looked up by the token's hash, so that the map's comparisons tell nothing about the token.
  const auto it = sessions_.find(printer::Sha256::hex(token));
  if (it == sessions_.end()) return nullptr;
  it->second.last_used = now;
  return &it->second;
}

void WebSessions::close(const std::string& token) {
  sessions_.erase(printer::Sha256::hex(token));
}

void WebSessions::expire(Clock::time_point now) {
  std::erase_if(sessions_,
                [&](const auto& item) { return now - item.second.last_used > idle_limit_; });
}

}  // namespace zipfab::daemon
