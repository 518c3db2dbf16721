// Fuzz target: the control socket of a real zipfabd (its own thread, one offline printer, state
// on tmpfs). Each input is the byte stream of one client connection: framing, JSON-RPC parsing
// and the params of every method. The daemon must answer and go on; a crash, a hang or a
// connection it never closes is a finding.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include "daemon/control_client.hpp"
#include "daemon/daemon.hpp"
#include "daemon/daemon_config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;

fs::path socket_path;

int connect_to_daemon() {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) std::abort();
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, socket_path.c_str(), sizeof(address.sun_path) - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd);
    return -1;
  }
  timeval timeout{10, 0};  // the daemon answers within milliseconds; 10 s is a hang
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  zipfab::fuzz::quiet_logs();
  const fs::path state =
      fs::path("/dev/shm") / ("zipfab-fuzz-daemon-" + std::to_string(::getpid()));
  fs::remove_all(state);
  fs::create_directories(state);
  socket_path = state / "zipfabd.sock";
  auto config = zipfab::daemon::DaemonConfig::parse(
      "state_dir: " + (state / "state").string() + "\nsocket: " + socket_path.string() +
          "\ngroup: \"\"\nlog_level: off\nprinters:\n"
          "  - name: mk4\n    port: /dev/zipfab-fuzz-offline\n    profile: prusa-mk4\n"
          "    material: pla\n",
      "fuzz.yaml");
  // Never destroyed: the event loop runs until the process ends.
  auto* daemon = new zipfab::daemon::Daemon(std::move(config));
  std::thread([daemon] { daemon->run(); }).detach();
  for (int attempt = 0; attempt < 500; ++attempt) {
    const int fd = connect_to_daemon();
    if (fd >= 0) {
      ::close(fd);
      // A normal exit must not unwind the daemon under its running thread; the state goes.
      std::atexit([] {
        std::error_code ignored;
        fs::remove_all(socket_path.parent_path(), ignored);
        std::_Exit(0);
      });
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::abort();  // zipfabd did not start
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = connect_to_daemon();
  if (fd < 0) __builtin_trap();  // the daemon is gone
  std::size_t sent = 0;
  while (sent < size) {
    const ssize_t n = ::send(fd, data + sent, size - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // closed on us: a line over the limit
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  // Every reply, then the end of the stream: the daemon closes after its last reply.
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) __builtin_trap();  // no answer in 10 s
      break;
    }
  }
  ::close(fd);
  return 0;
}
