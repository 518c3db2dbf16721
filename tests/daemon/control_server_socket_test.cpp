// ControlServer's socket file: mode, group, a second server, stale files, start errors, stop;
// peer credentials and the refusal of peers outside the group.
#include <gtest/gtest.h>

#include "tests/daemon/control_server_fixture.hpp"

namespace zipfab::daemon::test {
namespace {

TEST_F(ControlServerTest, SocketFileHasModeAndGroupAndIsRemovedAtStop) {
  if (geteuid() != 0) GTEST_SKIP() << "chown to another group needs root";
  const group* dialout = getgrnam("dialout");
  ASSERT_NE(dialout, nullptr);
  auto server_options = options();
  server_options.group = dialout->gr_gid;
  start_server(server_options);
  struct stat info {};
  ASSERT_EQ(lstat(socket_path_.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 07777, 0660u);
  EXPECT_EQ(info.st_gid, dialout->gr_gid);
  stop_server();
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(socket_path_)));
}

TEST_F(ControlServerTest, ASecondServerOnTheSamePathRefuses) {
  start_server();
  boost::asio::io_context other_io;
  ControlServer second(other_io, options(), [](const RpcCall&) { return json(); });
  try {
    second.start();
    FAIL() << "second server started";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "another zipfabd is listening on " + socket_path_.string());
  }
  second.stop();  // must not remove the first server's socket
  ControlClient client(socket_path_);
  EXPECT_EQ(client.call("echo", {{"first", 1}}), (json{{"first", 1}}));
}

TEST_F(ControlServerTest, AStaleSocketFileIsReplaced) {
  {
    // A socket file whose listener died without unlinking it.
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, socket_path_.c_str(), sizeof(address.sun_path) - 1);
    ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
    ASSERT_EQ(listen(fd, 1), 0);
    close(fd);
  }
  ASSERT_TRUE(std::filesystem::is_socket(socket_path_));
  start_server();
  ControlClient client(socket_path_);
  EXPECT_EQ(client.call("echo", {{"fresh", 1}}), (json{{"fresh", 1}}));
}

TEST_F(ControlServerTest, StartErrorsNameThePath) {
  {
    std::ofstream(socket_path_) << "not a socket";
    boost::asio::io_context other_io;
    ControlServer server(other_io, options(), [](const RpcCall&) { return json(); });
    try {
      server.start();
      FAIL() << "started over a regular file";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                "cannot listen on " + socket_path_.string() + ": it exists and is not a socket");
    }
    EXPECT_TRUE(std::filesystem::is_regular_file(socket_path_));
  }
  {
    auto missing = options();
    missing.socket_path = dir_ / "no-such-dir" / "zipfabd.sock";
    boost::asio::io_context other_io;
    ControlServer server(other_io, missing, [](const RpcCall&) { return json(); });
    try {
      server.start();
      FAIL() << "started in a missing directory";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()),
                "cannot listen on " + missing.socket_path.string() + ": No such file or directory");
    }
  }
}

TEST_F(ControlServerTest, StopClosesClientsAndRemovesTheSocket) {
  start_server();
  ControlClient client(socket_path_);
  client.call("echo");
  on_io([this] {
    server_->stop();
    return 0;
  });
  EXPECT_EQ(client.read_raw_line(kTimeout), std::nullopt);
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(socket_path_)));
}

TEST_F(ControlServerTest, HandlerSeesThePeerCredentials) {
  start_server();
  ControlClient first(socket_path_);
  ControlClient second(socket_path_);
  json me = first.call("whoami");
  EXPECT_EQ(me["pid"], getpid());
  EXPECT_EQ(me["uid"], getuid());
  EXPECT_EQ(me["gid"], getgid());
  const passwd* entry = getpwuid(getuid());
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(me["name"], entry->pw_name);
  json other = second.call("whoami");
  EXPECT_GT(me["client_id"].get<std::uint64_t>(), 0u);
  EXPECT_NE(other["client_id"], me["client_id"]);
}

// Runs `body` in a child that became nobody:nogroup; returns what it wrote to the pipe.
std::string as_nobody(const std::function<std::string()>& body) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw std::runtime_error("pipe failed");
  pid_t child = fork();
  if (child == 0) {
    close(pipe_fds[0]);
    std::string out;
    if (setgroups(0, nullptr) != 0 || setgid(65534) != 0 || setuid(65534) != 0) {
      out = "cannot become nobody";
    } else {
      try {
        out = body();
      } catch (const std::exception& e) {
        out = std::string("exception: ") + e.what();
      }
    }
    ssize_t written = write(pipe_fds[1], out.data(), out.size());
    _exit(written == static_cast<ssize_t>(out.size()) ? 0 : 1);
  }
  close(pipe_fds[1]);
  std::string out;
  char buffer[4096];
  ssize_t n = 0;
  while ((n = read(pipe_fds[0], buffer, sizeof(buffer))) > 0) out.append(buffer, n);
  close(pipe_fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return out;
}

TEST_F(ControlServerTest, PeersOutsideTheGroupAreRefused) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to become nobody";
  const group* dialout = getgrnam("dialout");
  ASSERT_NE(dialout, nullptr);
  ASSERT_NE(getpwuid(65534), nullptr);
  std::filesystem::permissions(dir_, std::filesystem::perms(0711));
  auto server_options = options();
  server_options.group = dialout->gr_gid;
  start_server(server_options);
  const auto path = socket_path_;

  // The file mode stops nobody at connect().
  std::string refused_at_connect = as_nobody([&]() -> std::string {
    try {
      ControlClient client(path);
      return "connected";
    } catch (const ControlConnectionError& e) {
      return e.what();
    }
  });
  EXPECT_EQ(refused_at_connect, "cannot connect to zipfabd at " + path.string() +
                                    ": Permission denied (is your user in zipfabd's group?)");

  // With a too-open mode the server itself refuses.
  ASSERT_EQ(chmod(path.c_str(), 0666), 0);
  const std::string expected_line =
      R"({"jsonrpc":"2.0","id":null,"error":{"code":-32003,"message":"permission denied: uid 65534 (nobody) is not in group dialout"}})";
  std::string refused_by_server = as_nobody([&]() -> std::string {
    ControlClient client(path);
    auto line = client.read_raw_line(kTimeout);
    if (!line) return "closed without a reply";
    auto after = client.read_raw_line(kTimeout);
    return *line + (after ? " then more" : " then EOF");
  });
  EXPECT_EQ(refused_by_server, expected_line + " then EOF");

  std::string call_error = as_nobody([&]() -> std::string {
    ControlClient client(path);
    try {
      client.call("echo");
      return "answered";
    } catch (const RpcError& e) {
      return std::to_string(e.code()) + " " + e.what();
    }
  });
  EXPECT_EQ(call_error, "-32003 permission denied: uid 65534 (nobody) is not in group dialout");

  // Root is still welcome.
  ControlClient root(socket_path_);
  EXPECT_EQ(root.call("echo", {{"root", 1}}), (json{{"root", 1}}));
}

}  // namespace
}  // namespace zipfab::daemon::test
