// PeerCredentials: who is on the other end of a control-socket connection (SO_PEERCRED).
#pragma once

#include <sys/types.h>

#include <nlohmann/json.hpp>
#include <string>

namespace zipfab::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::string user;  // from getpwuid_r, "uid <n>" when unknown

  // Reads SO_PEERCRED of a connected Unix socket. Throws std::system_error.
  static PeerCredentials of_socket(int fd);
  // True when the peer may talk to the daemon: root, the daemon's own uid, or a member of `gid`
  // (primary group or the supplementary groups in /proc/<pid>/status).
  bool allowed(gid_t group) const;
  // {"pid":..,"uid":..,"gid":..,"name":".."}
  nlohmann::json to_json() const;
};

}  // namespace zipfab::daemon
