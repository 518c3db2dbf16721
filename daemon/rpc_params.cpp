#include "daemon/rpc_params.hpp"

#include <fmt/format.h>

#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

std::string param_string(const RpcCall& call, const char* key, bool required) {
  auto it = call.params.find(key);
  if (it == call.params.end() || it->is_null()) {
    if (required) throw RpcError(rpc_code::invalid_params, fmt::format("{}: required", key));
    return {};
  }
  if (!it->is_string())
    throw RpcError(rpc_code::invalid_params, fmt::format("{}: expected a string", key));
  return it->get<std::string>();
}

std::string base64_decode(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned value = 0;
  int bits = -8;
  for (char c : text) {
    if (c == '=' || c == '\n' || c == '\r') continue;
    auto index = alphabet.find(c);
    if (index == std::string::npos)
      throw RpcError(rpc_code::invalid_params, "content_base64: not base64");
    value = (value << 6) | static_cast<unsigned>(index);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((value >> bits) & 0xff));
      bits -= 8;
    }
  }
  return out;
}

}  // namespace zipfab::daemon
