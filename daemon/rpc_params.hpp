// The parameter checks the control protocol's methods share.
#pragma once

#include <string>

#include "daemon/rpc_line.hpp"

namespace zipfab::daemon {

// params[key] as a string: "" when absent or null (RpcError -32602 "<key>: required" when
// `required`), RpcError "<key>: expected a string" for any other type.
std::string param_string(const RpcCall& call, const char* key, bool required);

// Standard base64 (line breaks and padding skipped); RpcError "content_base64: not base64".
std::string base64_decode(const std::string& text);

}  // namespace zipfab::daemon
