#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

nlohmann::json RpcError::to_json() const {
  nlohmann::json error = {{"code", code_}, {"message", what()}};
  if (!data_.is_null()) error["data"] = data_;
  return error;
}

}  // namespace zipfab::daemon
