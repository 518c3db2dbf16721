// HttpServerState::route: the web server's requests once the client is known: the session, the
// page's files, a job's files, and OctoPrint's version, job and printer (docs/web.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "core/excerpt.hpp"
#include "daemon/http_server_state.hpp"
#include "daemon/job_journal.hpp"
#include "daemon/octoprint_api.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/web_assets.hpp"

namespace zipfab::daemon {

namespace web {

Response json_response(http::status status, const nlohmann::json& body, unsigned version,
                       bool keep_alive) {
  Response response{status, version};
  response.set(http::field::server, "zipfabd");
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(keep_alive);
  response.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  response.prepare_payload();
  return response;
}

Response error_response(http::status status, const std::string& why, unsigned version,
                        bool keep_alive) {
  return json_response(status, {{"error", why}}, version, keep_alive);
}

bool keeps_alive(const Header& header) {
  std::string connection(sv(header[http::field::connection]));
  for (auto& c : connection) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (header.version() >= 11) return connection.find("close") == std::string::npos;
  return connection.find("keep-alive") != std::string::npos;
}

std::string target_path(std::string_view target) {
  return std::string(target.substr(0, target.find('?')));
}

std::string list_value(std::string_view list, char separator, std::string_view name) {
  while (!list.empty()) {
    const auto end = list.find(separator);
    std::string_view item = list.substr(0, end);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item.size() > name.size() && item.substr(0, name.size()) == name &&
        item[name.size()] == '=')
      return std::string(item.substr(name.size() + 1));
    if (end == std::string_view::npos) break;
    list.remove_prefix(end + 1);
  }
  return {};
}

std::string query_parameter(std::string_view target, std::string_view name) {
  const auto question = target.find('?');
  if (question == std::string_view::npos) return {};
  return list_value(target.substr(question + 1), '&', name);
}

}  // namespace web

namespace {

using namespace web;

// OctoPrint's version whose API subset this answers: PrusaSlicer's connection test wants the
// version text to start with "OctoPrint".
constexpr const char* kOctoPrintApi = "0.1";
constexpr const char* kOctoPrintServer = "1.10.0";

// The page may load only its own files; a design's SVG may not run scripts.
constexpr const char* kPagePolicy =
    "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; frame-ancestors 'none'";
constexpr const char* kFilePolicy = "default-src 'none'; style-src 'unsafe-inline'; img-src data:";

std::string content_type_of(const std::string& file) {
  const auto dot = file.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot + 1);
  if (ext == "svg") return "image/svg+xml";
  if (ext == "json") return "application/json";
  if (ext == "csv") return "text/csv; charset=utf-8";
  if (ext == "md") return "text/markdown; charset=utf-8";
  if (ext == "gcode" || ext == "txt") return "text/plain; charset=utf-8";
  if (ext == "stl") return "model/stl";
  if (ext == "3mf") return "model/3mf";
  if (ext == "dxf") return "image/vnd.dxf";
  if (ext == "pdf") return "application/pdf";
  return "application/octet-stream";
}

// "/printers/NAME/api/..." (a slicer's host URL naming the printer) -> {"NAME", "/api/..."}.
std::pair<std::string, std::string> printer_prefix(const std::string& path) {
  if (!path.starts_with("/printers/")) return {"", path};
  const auto slash = path.find('/', 10);
  if (slash == std::string::npos) return {"", path};
  return {path.substr(10, slash - 10), path.substr(slash)};
}

http::status status_of(const RpcError& error) {
  switch (error.code()) {
    case rpc_code::not_found:
      return http::status::not_found;
    case rpc_code::wrong_state:
      return http::status::conflict;
    case rpc_code::invalid_params:
      return http::status::bad_request;
    default:
      return http::status::internal_server_error;
  }
}

}  // namespace

nlohmann::json detail::HttpServerState::call(const WebClient& client, const std::string& method,
                                             nlohmann::json params) {
  RpcCall rpc;
  rpc.method = method;
  rpc.params = std::move(params);
  rpc.peer = PeerCredentials::web(client.name, client.address);
  return options.dispatch(rpc);
}

std::optional<Reply> detail::HttpServerState::route_public(const Request& request,
                                                           const tcp::endpoint& peer) {
  const std::string path = target_path(sv(request.target()));
  if (path == "/api/login") return login(request, peer);
  // Browsers ask for it on their own; a 401 for it would only fill the console.
  if (path == "/favicon.ico")
    return error_response(http::status::not_found, "no icon", request.version(),
                          request.keep_alive());
  if (request.method() != http::verb::get && request.method() != http::verb::head) return {};
  const std::string file = path == "/" ? "/index.html" : path;
  for (const auto& asset : web_assets()) {
    if (asset.path != file) continue;
    Response response{http::status::ok, request.version()};
    response.set(http::field::server, "zipfabd");
    response.set(http::field::content_type, std::string(asset.content_type));
    response.set(http::field::cache_control, "no-cache");
    response.set("Content-Security-Policy", kPagePolicy);
    response.set("X-Content-Type-Options", "nosniff");
    response.set("Referrer-Policy", "same-origin");
    response.keep_alive(request.keep_alive());
    std::string body(asset.body);
    if (!options.web_dir.empty()) {
      std::ifstream in(options.web_dir / file.substr(1), std::ios::binary);
      if (in) body.assign(std::istreambuf_iterator<char>(in), {});
    }
    if (request.method() == http::verb::get) response.body() = std::move(body);
    response.prepare_payload();
    return response;
  }
  return {};
}

namespace {

// GET /api/jobs/ID/files/REL: one of the job's plates or artifacts, nothing else.
Reply job_file(detail::HttpServerState& server, const Request& request, const WebClient& client,
               const std::string& path) {
  const unsigned version = request.version();
  const bool keep = request.keep_alive();
  const std::string rest = path.substr(std::string("/api/jobs/").size());
  const auto slash = rest.find("/files/");
  if (slash == std::string::npos || slash == 0 || slash > 18)
    return error_response(http::status::not_found, "no such resource: " + excerpt(path), version,
                          keep);
  const std::string id = rest.substr(0, slash);
  const std::string file = rest.substr(slash + 7);
  const auto job = server.call(client, "job.get", {{"job", id}});
  // Only the files the job lists: no path from the request reaches the file system.
  bool listed = false;
  for (const auto& plate : job.value("plates", nlohmann::json::array()))
    listed |= plate.value("gcode", "") == file || plate.value("manifest", "") == file;
  for (const auto& artifact : job.value("artifacts", nlohmann::json::array()))
    listed |= artifact.value("file", "") == file;
  if (!listed || file.empty())
    return error_response(http::status::not_found,
                          fmt::format("job {} has no file '{}'", id, excerpt(file)), version, keep);
  const auto on_disk =
      JobJournal::dir_of(server.options.state_dir / "jobs", job["id"].get<long long>()) / file;
  FileResponse response{http::status::ok, version};
  beast::error_code error;
  response.body().open(on_disk.c_str(), beast::file_mode::scan, error);
  if (error)
    return error_response(http::status::not_found,
                          fmt::format("job {}: {} cannot be read: {}", id, file, error.message()),
                          version, keep);
  response.set(http::field::server, "zipfabd");
  response.set(http::field::content_type, content_type_of(file));
  response.set("Content-Security-Policy", kFilePolicy);
  response.set("X-Content-Type-Options", "nosniff");
  if (query_parameter(sv(request.target()), "download") == "1")
    response.set(http::field::content_disposition,
                 fmt::format("attachment; filename=\"{}\"", on_disk.filename().string()));
  response.keep_alive(keep);
  response.prepare_payload();
  return response;
}

}  // namespace

Reply detail::HttpServerState::route(const Request& request, const WebClient& client) {
  const unsigned version = request.version();
  const bool keep = request.keep_alive();
  const auto [printer, path] = printer_prefix(target_path(sv(request.target())));
  const bool get = request.method() == http::verb::get;
  const auto needs_get = [&]() {
    return error_response(http::status::method_not_allowed, "GET only", version, keep);
  };
  try {
    if (path == "/api/version") {
      if (!get) return needs_get();
      return json_response(
          http::status::ok,
          {{"api", kOctoPrintApi},
           {"server", kOctoPrintServer},
           {"text", fmt::format("OctoPrint {} (zipfab {})", kOctoPrintServer, options.version)}},
          version, keep);
    }
    if (path == "/api/session") {
      if (!get) return needs_get();
      return json_response(http::status::ok,
                           {{"name", client.name}, {"csrf", client.csrf.value_or("")}}, version,
                           keep);
    }
    if (path == "/api/logout") {
      if (request.method() != http::verb::post)
        return error_response(http::status::method_not_allowed, "POST only", version, keep);
      return logout(request, client);
    }
    if (path == "/api/job" || path == "/api/printer") {
      if (!get) return needs_get();
      nlohmann::json params = nlohmann::json::object();
      if (!printer.empty()) params["printer"] = printer;
      const auto status = call(client, "printer.status", params);
      if (path == "/api/job")
        return json_response(http::status::ok, OctoPrintApi::job(status), version, keep);
      if (OctoPrintApi::state_text(status) == "Offline")
        return error_response(http::status::conflict, "Printer is not operational", version, keep);
      return json_response(http::status::ok, OctoPrintApi::printer(status), version, keep);
    }
    if (path.starts_with("/api/jobs/")) {
      if (!get) return needs_get();
      return job_file(*this, request, client, path);
    }
  } catch (const RpcError& error) {
    return error_response(status_of(error), error.what(), version, keep);
  }
  return error_response(http::status::not_found, "no such resource: " + excerpt(path), version,
                        keep);
}

}  // namespace zipfab::daemon
