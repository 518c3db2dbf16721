#include "daemon/event_subscription.hpp"

#include <climits>
#include <cstdint>

#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

nlohmann::json EventSubscription::subscribe(const nlohmann::json& params) {
  std::optional<long long> job;
  if (auto given = params.find("job"); given != params.end() && !given->is_null()) {
    if (!given->is_number_integer() ||
        (given->is_number_unsigned() &&
         given->get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX)))
      throw RpcError(rpc_code::invalid_params, "job must be an integer job id");
    job = given->get<long long>();
  }
  active_ = true;
  job_ = job;
  return {{"subscribed", true}};
}

bool EventSubscription::wants(const std::string& method, std::optional<long long> job) const {
  if (!active_) return false;
  return method == "notify.status" || !job_ || job_ == job;
}

std::optional<long long> EventSubscription::job_of(const nlohmann::json& params) {
  if (auto given = params.find("job"); given != params.end() && given->is_number_integer())
    return given->get<long long>();
  return std::nullopt;
}

}  // namespace zipfab::daemon
