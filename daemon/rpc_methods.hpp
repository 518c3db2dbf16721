// RpcMethods: the control protocol's method table. Every method is registered once, by the file
// of its area (daemon/rpc_jobs.cpp, daemon/rpc_printers.cpp); the Unix socket and any other
// transport dispatch through the same table, and "method not found" and daemon.info list it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/rpc_line.hpp"

namespace zipfab::daemon {

class RpcMethods {
 public:
  struct Method {
    std::string name;
    RpcHandler handler;                   // empty: answered by the transport itself
    bool refused_while_stopping = false;  // starts work: refused once zipfabd is stopping
  };

  void add(std::string name, RpcHandler handler, bool refused_while_stopping = false);
  // A method the transport answers before dispatch (events.subscribe): listed, never run here.
  void add_transport(std::string name);

  // Runs the method of `call`. Throws RpcError: method not found (listing every method), or
  // wrong state while stopping for a method that starts work.
  nlohmann::json dispatch(const RpcCall& call, bool stopping) const;

  std::vector<std::string> names() const;  // in the order registered

 private:
  std::vector<Method> methods_;
};

}  // namespace zipfab::daemon
