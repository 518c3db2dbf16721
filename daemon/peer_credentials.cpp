#include "daemon/peer_credentials.hpp"

#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace zipfab::daemon {

namespace {

std::string user_name(uid_t uid) {
  std::vector<char> buffer(16384);
  passwd entry{};
  passwd* found = nullptr;
  if (getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) == 0 && found != nullptr) {
    return found->pw_name;
  }
  return "uid " + std::to_string(uid);
}

// The supplementary groups of a live process; empty when it is gone or unreadable.
std::vector<gid_t> supplementary_groups(pid_t pid) {
  std::vector<gid_t> groups;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Groups:", 0) != 0) continue;
    std::istringstream fields(line.substr(7));
    unsigned long group = 0;
    while (fields >> group) groups.push_back(static_cast<gid_t>(group));
    break;
  }
  return groups;
}

}  // namespace

PeerCredentials PeerCredentials::of_socket(int fd) {
  ucred credentials{};
  socklen_t length = sizeof(credentials);
  if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &credentials, &length) != 0) {
    throw std::system_error(errno, std::generic_category(), "getsockopt(SO_PEERCRED)");
  }
  PeerCredentials peer;
  peer.pid = credentials.pid;
  peer.uid = credentials.uid;
  peer.gid = credentials.gid;
  peer.user = user_name(credentials.uid);
  return peer;
}

bool PeerCredentials::allowed(gid_t group) const {
  if (uid == 0 || uid == geteuid() || gid == group) return true;
  for (gid_t member_of : supplementary_groups(pid)) {
    if (member_of == group) return true;
  }
  return false;
}

PeerCredentials PeerCredentials::web(std::string key_name, std::string address) {
  PeerCredentials peer;
  peer.user = std::move(key_name);
  peer.web_address = std::move(address);
  return peer;
}

nlohmann::json PeerCredentials::to_json() const {
  if (!web_address.empty()) return {{"name", user}, {"via", "web"}, {"address", web_address}};
  return {{"pid", pid}, {"uid", uid}, {"gid", gid}, {"name", user}};
}

}  // namespace zipfab::daemon
