// HttpServerState: who is asking (an API key, a session cookie, or trusted loopback) and whether
// a change may come from where it comes from (same origin, CSRF token); login and logout.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "daemon/api_key_store.hpp"
#include "daemon/http_server_state.hpp"
#include "printer/print_hash.hpp"

namespace zipfab::daemon {

namespace {

using namespace web;

// "host:port" of an Origin ("http://host:port"), or "" when it is not one.
std::string origin_authority(std::string_view origin) {
  const auto scheme = origin.find("://");
  if (scheme == std::string_view::npos) return {};
  std::string_view rest = origin.substr(scheme + 3);
  if (rest.find('/') != std::string_view::npos) rest = rest.substr(0, rest.find('/'));
  return std::string(rest);
}

// True when a Host header names this machine's loopback: "localhost", 127.x.y.z or [::1], with
// or without a port. A page of another name that resolves to 127.0.0.1 (DNS rebinding) is not
// trusted as loopback.
bool names_loopback(std::string_view host) {
  if (host.starts_with("[")) return host.substr(0, host.find(']') + 1) == "[::1]";
  host = host.substr(0, host.find(':'));
  if (host == "localhost") return true;
  boost::system::error_code error;
  const auto address = asio::ip::make_address_v4(std::string(host), error);
  return !error && address.is_loopback();
}

}  // namespace

std::variant<WebClient, Response> detail::HttpServerState::authenticate(const Header& header,
                                                                        const tcp::endpoint& peer) {
  const unsigned version = header.version();
  const bool keep = keeps_alive(header);
  WebClient client;
  boost::system::error_code ignored;
  client.address = peer.address().to_string(ignored);
  ApiKeyStore store;
  try {
    store = ApiKeyStore::load(options.api_keys);
  } catch (const std::exception& error) {
    spdlog::error("http: {}", error.what());
    return error_response(http::status::internal_server_error,
                          "the key file cannot be read; see zipfabd's log", version, false);
  }
  // Two keys, or two cookies: which one counts would depend on who reads the header.
  if (header.count("X-Api-Key") > 1 || header.count(http::field::cookie) > 1)
    return error_response(http::status::bad_request, "more than one X-Api-Key or Cookie header",
                          version, false);
  if (const auto key = header["X-Api-Key"]; !key.empty()) {
    const auto name = store.name_of(std::string(key));
    if (!name) return error_response(http::status::unauthorized, "invalid API key", version, keep);
    client.name = *name;
    return client;
  }
  if (auto token = list_value(sv(header[http::field::cookie]), ';', WebSessions::cookie_name);
      !token.empty()) {
    const auto* session = sessions.find(token, WebSessions::Clock::now());
    // A session lives only as long as the key it logged in with.
    if (session != nullptr && store.holds(session->key_name, session->key_sha256)) {
      client.name = session->key_name;
      client.csrf = session->csrf;
      client.session_token = token;
      return client;
    }
    if (session != nullptr) sessions.close(token);
    return error_response(http::status::unauthorized, "the session has ended: log in again",
                          version, keep);
  }
  if (options.trust_loopback && peer.address().is_loopback() &&
      names_loopback(sv(header[http::field::host]))) {
    client.name = "loopback";
    return client;
  }
  return error_response(http::status::unauthorized, "an API key is needed (X-Api-Key)", version,
                        keep);
}

std::optional<Response> detail::HttpServerState::refuse_change(const Header& header,
                                                               const WebClient& client,
                                                               std::string_view csrf_given) const {
  const unsigned version = header.version();
  // Browsers send Origin with every cross-site POST and WebSocket; slicers and curl send none.
  if (const auto origin = header[http::field::origin]; !origin.empty()) {
    if (origin_authority(sv(origin)) != sv(header[http::field::host]))
      return error_response(http::status::forbidden,
                            fmt::format("cross-origin request refused (Origin {})",
                                        std::string(sv(origin).substr(0, 200))),
                            version, keeps_alive(header));
  } else if (client.csrf && header[http::field::referer].empty()) {
    // A cookie alone does not prove the page sent it.
    return error_response(http::status::forbidden, "a session's change needs its Origin", version,
                          keeps_alive(header));
  }
  if (client.csrf && !ApiKeyStore::same_text(*client.csrf, csrf_given))
    return error_response(http::status::forbidden, "missing or wrong CSRF token (X-CSRF-Token)",
                          version, keeps_alive(header));
  return std::nullopt;
}

Response detail::HttpServerState::login(const Request& request, const tcp::endpoint& peer) {
  const unsigned version = request.version();
  const bool keep = request.keep_alive();
  if (request.method() != http::verb::post)
    return error_response(http::status::method_not_allowed, "POST only", version, keep);
  if (const auto origin = request[http::field::origin];
      !origin.empty() && origin_authority(sv(origin)) != sv(request[http::field::host]))
    return error_response(http::status::forbidden, "cross-origin login refused", version, false);
  const auto body = nlohmann::json::parse(request.body(), nullptr, false);
  if (!body.is_object() || !body.contains("key") || !body["key"].is_string())
    return error_response(http::status::bad_request, "expected {\"key\": \"zfk_...\"}", version,
                          keep);
  const std::string key = body["key"].get<std::string>();
  std::optional<std::string> name;
  try {
    name = ApiKeyStore::load(options.api_keys).name_of(key);
  } catch (const std::exception& error) {
    spdlog::error("http: {}", error.what());
    return error_response(http::status::internal_server_error,
                          "the key file cannot be read; see zipfabd's log", version, false);
  }
  boost::system::error_code ignored;
  if (!name) {
    spdlog::warn("http: a login from {} with an invalid key", peer.address().to_string(ignored));
    return error_response(http::status::unauthorized, "invalid API key", version, keep);
  }
  const auto token = sessions.open(*name, printer::Sha256::hex(key), WebSessions::Clock::now());
  if (!token)
    return error_response(http::status::service_unavailable,
                          fmt::format("{} sessions are open, the most allowed (http.max_sessions); "
                                      "log out elsewhere or wait for one to expire",
                                      sessions.max_sessions()),
                          version, keep);
  const auto* session = sessions.find(*token, WebSessions::Clock::now());
  spdlog::info("http: {} logged in from {}", *name, peer.address().to_string(ignored));
  auto response =
      json_response(http::status::ok, {{"name", *name}, {"csrf", session->csrf}}, version, keep);
  response.set(http::field::set_cookie,
               fmt::format("{}={}; Path=/; HttpOnly; SameSite=Strict; Max-Age={}",
                           WebSessions::cookie_name, *token, options.session_idle.count()));
  return response;
}

Response detail::HttpServerState::logout(const Request& request, const WebClient& client) {
  if (!client.session_token.empty()) sessions.close(client.session_token);
  auto response = json_response(http::status::ok, {{"logged_out", true}}, request.version(),
                                request.keep_alive());
  response.set(
      http::field::set_cookie,
      fmt::format("{}=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0", WebSessions::cookie_name));
  return response;
}

}  // namespace zipfab::daemon
