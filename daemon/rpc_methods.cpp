#include "daemon/rpc_methods.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "core/excerpt.hpp"
#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

void RpcMethods::add(std::string name, RpcHandler handler, bool refused_while_stopping) {
  if (std::any_of(methods_.begin(), methods_.end(),
                  [&](const Method& m) { return m.name == name; }))
    throw std::logic_error("RpcMethods: " + name + " registered twice");
  methods_.push_back({std::move(name), std::move(handler), refused_while_stopping});
}

void RpcMethods::add_transport(std::string name) {
  add(std::move(name), {}, false);
}

nlohmann::json RpcMethods::dispatch(const RpcCall& call, bool stopping) const {
  const auto it = std::find_if(methods_.begin(), methods_.end(),
                               [&](const Method& m) { return m.name == call.method; });
  if (it == methods_.end() || !it->handler) {
    std::string list;
    for (const auto& name : names()) list += (list.empty() ? "" : ", ") + name;
    throw RpcError(rpc_code::method_not_found,
                   fmt::format("method not found: '{}' (methods: {})", excerpt(call.method), list));
  }
  if (stopping && it->refused_while_stopping)
    throw RpcError(rpc_code::wrong_state, "zipfabd is stopping");
  return it->handler(call);
}

std::vector<std::string> RpcMethods::names() const {
  std::vector<std::string> out;
  for (const auto& m : methods_) out.push_back(m.name);
  return out;
}

}  // namespace zipfab::daemon
