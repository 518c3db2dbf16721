// The systemd integration: the generated unit passes `systemd-analyze verify`, the sysusers.d
// file creates the zipfab user in dialout, and SystemdNotifier speaks sd_notify's datagrams.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daemon/daemon_config.hpp"
#include "daemon/systemd_notifier.hpp"

namespace zipfab::daemon {
namespace {

namespace fs = std::filesystem;

const fs::path generated_unit = fs::path(ZIPFAB_BINARY_DIR) / "daemon/systemd/zipfabd.service";
const fs::path sysusers_file = fs::path(ZIPFAB_SOURCE_DIR) / "daemon/systemd/zipfab.sysusers";
const fs::path example_config = fs::path(ZIPFAB_SOURCE_DIR) / "daemon/systemd/zipfabd.yaml";

std::string read_text(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    lines.push_back(line);
  }
  return lines;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CommandResult run(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1 </dev/null").c_str(), "r");
  if (pipe == nullptr) {
    return result;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) {
    result.output.append(buffer, n);
  }
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

bool have_program(const std::string& name) {
  return run("command -v " + name + " >/dev/null").exit_code == 0;
}

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "zipfab-systemd-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The unit with ExecStart's binary replaced: systemd-analyze verify wants it to exist.
fs::path unit_for_verify(const fs::path& dir) {
  fs::path daemon = fs::path(ZIPFAB_BINARY_DIR) / "daemon/zipfabd";
  std::string binary = fs::exists(daemon) ? daemon.string() : "/bin/true";
  std::ostringstream unit;
  for (const auto& line : lines_of(read_text(generated_unit))) {
    if (line.rfind("ExecStart=", 0) == 0) {
      unit << "ExecStart=" << binary << " --config /etc/zipfab/zipfabd.yaml\n";
    } else {
      unit << line << "\n";
    }
  }
  fs::path path = dir / "zipfabd.service";
  std::ofstream(path) << unit.str();
  return path;
}

TEST(SystemdUnit, GeneratedUnitStartsTheInstalledDaemonWithTheEtcConfig) {
  ASSERT_TRUE(fs::exists(generated_unit)) << generated_unit;
  std::string text = read_text(generated_unit);
  EXPECT_FALSE(std::regex_search(text, std::regex("@[A-Z_]+@")))
      << "an unsubstituted @VAR@ is left";
  auto lines = lines_of(text);
  auto has = [&](const std::string& wanted) {
    return std::find(lines.begin(), lines.end(), wanted) != lines.end();
  };
  std::string exec_start;
  for (const auto& line : lines) {
    if (line.rfind("ExecStart=", 0) == 0) {
      exec_start = line;
    }
  }
  const std::string tail = "/zipfabd --config /etc/zipfab/zipfabd.yaml";
  ASSERT_GT(exec_start.size(), std::string("ExecStart=/").size() + tail.size()) << exec_start;
  EXPECT_EQ(exec_start.rfind("ExecStart=/", 0), 0u) << exec_start;
  EXPECT_EQ(exec_start.substr(exec_start.size() - tail.size()), tail) << exec_start;
  for (const char* directive : {"Type=notify",
                                "NotifyAccess=main",
                                "WatchdogSec=30",
                                "Restart=on-failure",
                                "User=zipfab",
                                "Group=zipfab",
                                "SupplementaryGroups=dialout",
                                "StateDirectory=zipfab",
                                "RuntimeDirectory=zipfab",
                                "ProtectSystem=strict",
                                "ProtectHome=read-only",
                                "RestrictAddressFamilies=AF_UNIX",
                                "DevicePolicy=closed",
                                "DeviceAllow=char-ttyACM rw",
                                "DeviceAllow=char-ttyUSB rw",
                                "DeviceAllow=/dev/ptmx rw",
                                "DeviceAllow=char-pts rw",
                                "UMask=0007",
                                "KillMode=mixed",
                                "TimeoutStopSec=30"}) {
    EXPECT_TRUE(has(directive)) << "missing " << directive;
  }
}

TEST(SystemdUnit, SystemdAnalyzeVerifiesItWithoutWarnings) {
  if (!have_program("systemd-analyze")) {
    GTEST_SKIP() << "systemd-analyze is not installed";
  }
  TempDir dir;
  fs::path unit = unit_for_verify(dir.path());
  auto result = run("systemd-analyze verify " + unit.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const auto& line : lines_of(result.output)) {
    EXPECT_EQ(line.find("zipfabd.service"), std::string::npos) << line;
  }
}

TEST(SystemdUnit, SystemdAnalyzeVerifyCatchesAMisspelledKey) {
  // The check above means something: verify names the unit when a key is wrong.
  if (!have_program("systemd-analyze")) {
    GTEST_SKIP() << "systemd-analyze is not installed";
  }
  TempDir dir;
  fs::path unit = unit_for_verify(dir.path());
  std::ofstream(unit, std::ios::app) << "WatchdogSecs=30\n";
  auto result = run("systemd-analyze verify " + unit.string());
  EXPECT_NE(result.output.find("zipfabd.service:"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("WatchdogSecs"), std::string::npos) << result.output;
}

TEST(SystemdUnit, HardeningKeepsTheExposureLow) {
  if (!have_program("systemd-analyze")) {
    GTEST_SKIP() << "systemd-analyze is not installed";
  }
  TempDir dir;
  fs::path unit = unit_for_verify(dir.path());
  // Exposure on systemd's 0..100 scale (shown as 0.0..10.0); "OK" is below 3.0 (30).
  auto result =
      run("systemd-analyze security --offline=yes --threshold=30 --no-pager " + unit.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("Overall exposure level for zipfabd.service"), std::string::npos)
      << result.output;
}

TEST(SystemdUnit, SysusersCreatesTheZipfabUserInDialout) {
  if (!have_program("systemd-sysusers")) {
    GTEST_SKIP() << "systemd-sysusers is not installed";
  }
  TempDir root;
  fs::create_directories(root.path() / "etc");
  // Debian's dialout exists before zipfab is installed: the user joins it, its gid stays.
  std::ofstream(root.path() / "etc/group") << "root:x:0:\ndialout:x:20:\n";
  std::ofstream(root.path() / "etc/passwd") << "root:x:0:0:root:/root:/bin/sh\n";
  auto result =
      run("systemd-sysusers --root=" + root.path().string() + " " + sysusers_file.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  auto group = lines_of(read_text(root.path() / "etc/group"));
  EXPECT_NE(std::find(group.begin(), group.end(), "dialout:x:20:zipfab"), group.end())
      << read_text(root.path() / "etc/group");
  std::string passwd = read_text(root.path() / "etc/passwd");
  std::optional<std::string> zipfab;
  for (const auto& line : lines_of(passwd)) {
    if (line.rfind("zipfab:", 0) == 0) {
      zipfab = line;
    }
  }
  ASSERT_TRUE(zipfab) << passwd;
  EXPECT_NE(zipfab->find(":zipfab print host:/var/lib/zipfab:"), std::string::npos) << *zipfab;
  bool has_zipfab_group = false;
  for (const auto& line : group) {
    has_zipfab_group = has_zipfab_group || line.rfind("zipfab:x:", 0) == 0;
  }
  EXPECT_TRUE(has_zipfab_group) << read_text(root.path() / "etc/group");
}

TEST(SystemdUnit, TheExampleConfigLoadsWithTheUnitsDirectories) {
  auto config = DaemonConfig::load(example_config);
  EXPECT_EQ(config.state_dir, "/var/lib/zipfab");             // StateDirectory=zipfab
  EXPECT_EQ(config.socket_path, "/run/zipfab/zipfabd.sock");  // RuntimeDirectory=zipfab
  EXPECT_EQ(config.group, "zipfab");
  ASSERT_EQ(config.printers.size(), 1u);
  EXPECT_EQ(config.printers[0].name, "sim");
  EXPECT_EQ(config.printers[0].port, "sim");
  const fs::path profiles = fs::path(ZIPFAB_SOURCE_DIR) / "profiles";
  EXPECT_TRUE(fs::exists(profiles / "printers" / (config.printers[0].profile + ".yaml")));
  EXPECT_TRUE(fs::exists(profiles / "materials" / (config.printers[0].material + ".yaml")));
  EXPECT_TRUE(fs::exists(profiles / "meshes" / (config.printers[0].mesh + ".yaml")));
}

TEST(SystemdUnit, TheCommentedUsbPrinterOfTheExampleIsValidOnceUncommented) {
  // Lines "  # - name: mk4" ... "  #   set: [...]" become a second printer.
  std::ostringstream text;
  for (const auto& line : lines_of(read_text(example_config))) {
    if (line.rfind("  # - ", 0) == 0 || line.rfind("  #   ", 0) == 0) {
      text << "  " << line.substr(4) << "\n";
    } else {
      text << line << "\n";
    }
  }
  auto config = DaemonConfig::parse(text.str(), "uncommented example");
  ASSERT_EQ(config.printers.size(), 2u);
  EXPECT_EQ(config.printers[0].name, "mk4");
  EXPECT_EQ(config.printers[0].port.rfind("/dev/serial/by-id/", 0), 0u);
  EXPECT_EQ(config.printers[0].overrides, std::vector<std::string>{"layer_height=0.2"});
  EXPECT_EQ(config.printers[1].name, "sim");
}

// NOTIFY_SOCKET / WATCHDOG_* set for one test, restored after.
class SystemdNotifierTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"NOTIFY_SOCKET", "WATCHDOG_USEC", "WATCHDOG_PID"}) {
      const char* value = std::getenv(name);
      saved_.emplace_back(name, value ? std::optional<std::string>(value) : std::nullopt);
      ::unsetenv(name);
    }
  }
  void TearDown() override {
    if (socket_fd_ >= 0) {
      ::close(socket_fd_);
    }
    for (const auto& [name, value] : saved_) {
      if (value) {
        ::setenv(name.c_str(), value->c_str(), 1);
      } else {
        ::unsetenv(name.c_str());
      }
    }
  }

  // A datagram socket standing in for systemd's notify socket.
  void listen_for_notifications() {
    socket_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(socket_fd_, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::string path = (dir_.path() / "notify").string();
    ASSERT_LT(path.size(), sizeof address.sun_path);
    path.copy(address.sun_path, path.size());
    ASSERT_EQ(::bind(socket_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    timeval timeout{10, 0};
    ASSERT_EQ(::setsockopt(socket_fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout), 0);
    ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  }

  std::string receive() {
    char buffer[4096];
    ssize_t n = ::recv(socket_fd_, buffer, sizeof buffer, 0);
    return n < 0 ? std::string("<nothing received>") : std::string(buffer, std::size_t(n));
  }

  TempDir dir_;
  int socket_fd_ = -1;
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

TEST_F(SystemdNotifierTest, WithoutNotifySocketEverythingIsANoOp) {
  SystemdNotifier notifier;
  EXPECT_FALSE(notifier.ready("x"));
  EXPECT_FALSE(notifier.status("y"));
  EXPECT_FALSE(notifier.ping());
  EXPECT_FALSE(notifier.stopping());
  EXPECT_FALSE(notifier.watchdog_interval());
}

TEST_F(SystemdNotifierTest, SendsReadyStatusWatchdogAndStopping) {
  listen_for_notifications();
  SystemdNotifier notifier;
  EXPECT_TRUE(notifier.ready("x"));
  EXPECT_EQ(receive(), "READY=1\nSTATUS=x");
  EXPECT_TRUE(notifier.ping());
  EXPECT_EQ(receive(), "WATCHDOG=1");
  // A newline in the text would start a new assignment: it becomes a space.
  EXPECT_TRUE(notifier.status("printing job 7\nplate 1"));
  EXPECT_EQ(receive(), "STATUS=printing job 7 plate 1");
  EXPECT_TRUE(notifier.stopping());
  EXPECT_EQ(receive(), "STOPPING=1");
}

TEST_F(SystemdNotifierTest, WatchdogIntervalIsHalfOfWatchdogUsec) {
  SystemdNotifier notifier;
  ::setenv("WATCHDOG_USEC", "30000000", 1);
  EXPECT_EQ(notifier.watchdog_interval(), std::chrono::microseconds(15000000));
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_EQ(notifier.watchdog_interval(), std::chrono::microseconds(15000000));
  // The watchdog belongs to another process (we were forked from it): not ours to ping.
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(notifier.watchdog_interval());
}

}  // namespace
}  // namespace zipfab::daemon
