// EventSubscription: what one client of a transport (the Unix socket, the web server's
// WebSocket) asked for with events.subscribe: every job's events, or one job's; notify.status
// goes to every subscriber either way (docs/control-protocol.md, "Notifications").
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace zipfab::daemon {

class EventSubscription {
 public:
  // events.subscribe with `params` ({job?}): the reply. RpcError -32602 for a job that is not
  // an integer job id.
  nlohmann::json subscribe(const nlohmann::json& params);
  bool active() const { return active_; }
  // Whether a notification of `method` about `job` (job_of its params) goes to this client.
  bool wants(const std::string& method, std::optional<long long> job) const;

  // The "job" of a notification's params, when it has one.
  static std::optional<long long> job_of(const nlohmann::json& params);

 private:
  bool active_ = false;
  std::optional<long long> job_;
};

}  // namespace zipfab::daemon
