// RpcError: a JSON-RPC 2.0 error (code and message) a method handler throws or a client receives.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace zipfab::daemon {

// The codes of docs/control-protocol.md.
namespace rpc_code {
inline constexpr int parse_error = -32700;
inline constexpr int invalid_request = -32600;
inline constexpr int method_not_found = -32601;
inline constexpr int invalid_params = -32602;
inline constexpr int internal_error = -32603;
inline constexpr int not_found = -32000;
inline constexpr int wrong_state = -32001;
inline constexpr int request_too_large = -32002;
inline constexpr int permission_denied = -32003;
}  // namespace rpc_code

class RpcError : public std::runtime_error {
 public:
  RpcError(int code, const std::string& message, nlohmann::json data = nullptr)
      : std::runtime_error(message), code_(code), data_(std::move(data)) {}
  int code() const { return code_; }
  const nlohmann::json& data() const { return data_; }
  // {"code":..,"message":..[,"data":..]}
  nlohmann::json to_json() const;

 private:
  int code_;
  nlohmann::json data_;
};

}  // namespace zipfab::daemon
