// ControlClient against plain POSIX listeners that misbehave (no server, silence, hang-up).
#include "daemon/control_client.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace zipfab::daemon {
namespace {

using namespace std::chrono_literals;

class ControlClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "zipfab-cli-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    socket_path_ = dir_ / "zipfabd.sock";
  }
  void TearDown() override {
    if (listener_ >= 0) close(listener_);
    std::filesystem::remove_all(dir_);
  }

  // A listener that never accepts: connect() succeeds through the backlog, nobody answers.
  void listen_silently() {
    listener_ = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, socket_path_.c_str(), sizeof(address.sun_path) - 1);
    ASSERT_EQ(bind(listener_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
    ASSERT_EQ(listen(listener_, 4), 0);
  }

  std::filesystem::path dir_;
  std::filesystem::path socket_path_;
  int listener_ = -1;
};

TEST_F(ControlClientTest, DefaultSocketPathFollowsTheEnvironment) {
  const char* saved = std::getenv("ZIPFAB_SOCKET");
  std::string saved_value = saved ? saved : "";
  setenv("ZIPFAB_SOCKET", "/tmp/elsewhere.sock", 1);
  EXPECT_EQ(ControlClient::default_socket_path(), "/tmp/elsewhere.sock");
  setenv("ZIPFAB_SOCKET", "", 1);
  EXPECT_EQ(ControlClient::default_socket_path(), "/run/zipfab/zipfabd.sock");
  unsetenv("ZIPFAB_SOCKET");
  EXPECT_EQ(ControlClient::default_socket_path(), "/run/zipfab/zipfabd.sock");
  if (saved) setenv("ZIPFAB_SOCKET", saved_value.c_str(), 1);
}

TEST_F(ControlClientTest, NoDaemonNamesThePathAndTheReason) {
  try {
    ControlClient client(socket_path_);
    FAIL() << "connected";
  } catch (const ControlConnectionError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "cannot connect to zipfabd at " + socket_path_.string() +
            ": No such file or directory (is zipfabd running? set ZIPFAB_SOCKET or --socket)");
  }
  listen_silently();
  close(listener_);  // the file stays, nobody listens
  listener_ = -1;
  try {
    ControlClient client(socket_path_);
    FAIL() << "connected";
  } catch (const ControlConnectionError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot connect to zipfabd at " + socket_path_.string() +
                  ": Connection refused (is zipfabd running? set ZIPFAB_SOCKET or --socket)");
  }
}

TEST_F(ControlClientTest, SilentServerTimesOut) {
  listen_silently();
  ControlClient client(socket_path_);
  try {
    client.call("daemon.info", nlohmann::json::object(), 200ms);
    FAIL() << "answered";
  } catch (const ControlConnectionError& e) {
    EXPECT_EQ(std::string(e.what()), "no reply from zipfabd at " + socket_path_.string() +
                                         " to daemon.info within 200 ms");
  }
  EXPECT_EQ(client.next_notification(50ms), std::nullopt);
  EXPECT_THROW(client.read_raw_line(50ms), ControlConnectionError);
}

TEST_F(ControlClientTest, ServerHangingUpIsAConnectionError) {
  listen_silently();
  std::thread server([this] {
    int fd = accept(listener_, nullptr, nullptr);
    // Send a notification and a stale reply, then hang up without answering.
    std::string lines = R"({"jsonrpc":"2.0","method":"notify.status","params":{"state":"idle"}})"
                        "\n"
                        R"({"jsonrpc":"2.0","id":999,"result":{}})"
                        "\n";
    (void)!write(fd, lines.data(), lines.size());
    char buffer[4096];
    (void)!read(fd, buffer, sizeof(buffer));
    close(fd);
  });
  ControlClient client(socket_path_);
  try {
    client.call("job.list");
    FAIL() << "answered";
  } catch (const ControlConnectionError& e) {
    EXPECT_EQ(std::string(e.what()), "zipfabd at " + socket_path_.string() +
                                         " closed the connection before replying to job.list");
  }
  server.join();
  auto notification = client.next_notification(0ms);
  ASSERT_TRUE(notification.has_value());
  EXPECT_EQ(*notification,
            (nlohmann::json{{"method", "notify.status"}, {"params", {{"state", "idle"}}}}));
  EXPECT_THROW(client.next_notification(1s), ControlConnectionError);
}

}  // namespace
}  // namespace zipfab::daemon
