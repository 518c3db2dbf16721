// PeerCredentials: who is on the other end of a control connection: a Unix user on the socket
// (SO_PEERCRED), or an API key's name on the web server.
#pragma once

#include <sys/types.h>

#include <nlohmann/json.hpp>
#include <string>

namespace zipfab::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::string user;         // from getpwuid_r, "uid <n>" when unknown; the key's name on the web
  std::string web_address;  // the web client's IP address; "" on the Unix socket

  // Reads SO_PEERCRED of a connected Unix socket. Throws std::system_error.
  static PeerCredentials of_socket(int fd);
  // True when the peer may talk to the daemon: root, the daemon's own uid, or a member of `gid`
  // (primary group or the supplementary groups in /proc/<pid>/status).
  bool allowed(gid_t group) const;
  // A client of the web server, known by the name of its API key (or "loopback" when trusted).
  static PeerCredentials web(std::string key_name, std::string address);
  // {"pid":..,"uid":..,"gid":..,"name":".."}; on the web {"name":..,"via":"web","address":..}
  nlohmann::json to_json() const;
};

}  // namespace zipfab::daemon
