#include "daemon/rpc_line.hpp"

#include <spdlog/spdlog.h>

#include "core/excerpt.hpp"
#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

namespace {

using Json = nlohmann::json;

// Replies may carry strings from files (names, messages); never let bad UTF-8 throw here.
std::string dump(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// The envelope is written by hand to keep the field order of the protocol document
// (nlohmann::json sorts keys): {"jsonrpc":"2.0","id":..,"result"|"error":..}.
std::string reply_line(const Json& id, const char* kind, const Json& body) {
  return "{\"jsonrpc\":\"2.0\",\"id\":" + dump(id) + ",\"" + kind + "\":" + dump(body) + "}\n";
}

// Nesting depth of a JSON text (brackets outside strings).
std::size_t nesting_depth(std::string_view text) {
  std::size_t depth = 0;
  std::size_t deepest = 0;
  bool in_string = false;
  bool escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

// nlohmann's message without its "[json.exception.parse_error.101] " prefix, and bounded: a
// parse error quotes the token it stopped in, which may be the whole line.
std::string parse_failure(const Json::exception& error) {
  std::string message = error.what();
  if (auto end = message.find("] ");
      message.rfind("[json.exception", 0) == 0 && end != std::string::npos) {
    message.erase(0, end + 2);
  }
  return excerpt(message, 200);
}

// The envelope checks of JSON-RPC 2.0; the reply, or the call to make.
struct Envelope {
  Json id = nullptr;
  bool is_notification = false;
  std::optional<std::string> refusal;  // the error reply when the envelope is bad
  bool silent = false;                 // a notification's bad params get no reply
  RpcCall call;
};

Envelope read_envelope(std::string_view line) {
  Envelope out;
  if (nesting_depth(line) > kMaxRpcNestingDepth) {
    out.refusal = rpc_error_line(
        nullptr, rpc_code::parse_error,
        "parse error: JSON nested deeper than " + std::to_string(kMaxRpcNestingDepth) + " levels");
    return out;
  }
  Json request;
  try {
    request = Json::parse(line);
  } catch (const Json::exception& error) {
    // parse_error, and also out_of_range for a number beyond a double (1e400).
    out.refusal = rpc_error_line(nullptr, rpc_code::parse_error, parse_failure(error));
    return out;
  }
  if (!request.is_object()) {
    out.refusal =
        rpc_error_line(nullptr, rpc_code::invalid_request, "invalid request: not a JSON object");
    return out;
  }
  out.is_notification = !request.contains("id");
  if (!out.is_notification) {
    const Json& given = request["id"];
    if (!given.is_number() && !given.is_string() && !given.is_null()) {
      out.refusal = rpc_error_line(nullptr, rpc_code::invalid_request,
                                   "invalid request: id must be a number, a string or null");
      return out;
    }
    // A long string id is echoed whole by the protocol; it is bounded by the line limit.
    out.id = given;
  }
  auto jsonrpc = request.find("jsonrpc");
  if (jsonrpc == request.end() || *jsonrpc != "2.0") {
    out.refusal = rpc_error_line(out.id, rpc_code::invalid_request,
                                 "invalid request: \"jsonrpc\" must be \"2.0\"");
    return out;
  }
  auto method = request.find("method");
  if (method == request.end() || !method->is_string()) {
    out.refusal = rpc_error_line(out.id, rpc_code::invalid_request,
                                 "invalid request: \"method\" must be a string");
    return out;
  }
  out.call.method = method->get<std::string>();
  out.call.params = Json::object();
  if (auto given = request.find("params"); given != request.end() && !given->is_null()) {
    if (!given->is_object()) {
      out.refusal = rpc_error_line(out.id, rpc_code::invalid_params, "params must be an object");
      out.silent = out.is_notification;
      return out;
    }
    out.call.params = std::move(*given);
  }
  return out;
}

Json internal_error(const char* what, const RpcCall& call) {
  spdlog::error("control: {} in {} (client {}, pid {}): {}", "internal error",
                excerpt(call.method, 64), call.client_id, call.peer.pid, what);
  return RpcError(rpc_code::internal_error, excerpt(std::string("internal error: ") + what, 300))
      .to_json();
}

}  // namespace

std::string rpc_error_line(const Json& id, int code, const std::string& message) {
  return reply_line(id, "error", RpcError(code, message).to_json());
}

std::string rpc_notification_line(const std::string& method, const Json& params) {
  return "{\"jsonrpc\":\"2.0\",\"method\":" + dump(method) + ",\"params\":" + dump(params) + "}\n";
}

std::optional<std::string> answer_rpc_line(std::string_view line, const PeerCredentials& peer,
                                           std::uint64_t client_id, const RpcHandler& handler) {
  try {
    Envelope envelope = read_envelope(line);
    // A bad envelope is answered even without an id: the client may be waiting for a reply.
    if (envelope.refusal) {
      if (envelope.silent) return std::nullopt;
      return envelope.refusal;
    }
    envelope.call.peer = peer;
    envelope.call.client_id = client_id;
    Json body;
    const char* kind = "result";
    try {
      body = handler(envelope.call);
    } catch (const RpcError& error) {
      kind = "error";
      body = error.to_json();
    } catch (const std::exception& error) {
      kind = "error";
      body = internal_error(error.what(), envelope.call);
    } catch (...) {
      kind = "error";
      body = internal_error("unknown exception", envelope.call);
    }
    if (envelope.is_notification) return std::nullopt;
    return reply_line(envelope.id, kind, body);
  } catch (...) {
    // Out of memory while building a reply, or a bug in the envelope code: still one answer.
    spdlog::error("control: internal error while answering a request of {} bytes from client {}",
                  line.size(), client_id);
    return std::string(
        "{\"jsonrpc\":\"2.0\",\"id\":null,\"error\":{\"code\":-32603,\"message\":\"internal "
        "error\"}}\n");
  }
}

}  // namespace zipfab::daemon
