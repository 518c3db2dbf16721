// rpc_line: answers one JSON-RPC 2.0 request line for any transport (the Unix socket today),
// with every failure — bad JSON, a bad envelope, a handler's error or a bug — as an error reply.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/peer_credentials.hpp"

namespace zipfab::daemon {

// What a method handler sees of the client that called it.
struct RpcCall {
  std::string method;
  nlohmann::json params;  // object (an absent params is {}); arrays are refused as -32602
  PeerCredentials peer;
  std::uint64_t client_id = 0;
};

// Throws RpcError for an error reply; any other exception becomes -32603 "internal error".
using RpcHandler = std::function<nlohmann::json(const RpcCall& call)>;

// Deeper requests are refused before parsing (copying or dumping a json value recurses once
// per level).
inline constexpr std::size_t kMaxRpcNestingDepth = 64;

// The reply line (with its "\n") to `line`, or nullopt when it is a notification (no "id").
// Never throws: an exception from `handler` or from parsing is logged and answered.
std::optional<std::string> answer_rpc_line(std::string_view line, const PeerCredentials& peer,
                                           std::uint64_t client_id, const RpcHandler& handler);

// {"jsonrpc":"2.0","id":id,"error":{"code":code,"message":message}}\n
std::string rpc_error_line(const nlohmann::json& id, int code, const std::string& message);

// A JSON text of a notification: {"jsonrpc":"2.0","method":..,"params":..}\n
std::string rpc_notification_line(const std::string& method, const nlohmann::json& params);

}  // namespace zipfab::daemon
