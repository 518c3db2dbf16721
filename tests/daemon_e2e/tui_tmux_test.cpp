// `zipfab tui` in a real terminal (a detached tmux session) against a real zipfabd with a
// simulated printer: the mesh banner shows, only M then y confirms, a lost daemon is retried.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A tmux server of our own (-L), one session running `zipfab tui`; killed at the end.
class TmuxTui {
 public:
  TmuxTui(const DaemonFixture& daemon) : exit_file_(daemon.dir() / "tui.exit") {
    server_ = "zipfab-tui-test-" + std::to_string(::getpid());
    std::filesystem::remove(exit_file_);
    // The exit code lands in a file: the session ends with the program.
    std::string program = "LANG=C.UTF-8 " + zipfab_binary().string() + " tui --socket " +
                          daemon.socket().string() + "; echo $? > " + exit_file_.string();
    auto result = tmux("new-session -d -s tui -x 120 -y 40 " + shell_quoted(program));
    if (result.exit_code != 0) throw std::runtime_error("tmux new-session: " + result.err);
  }
  ~TmuxTui() { tmux("kill-server"); }

  CliResult tmux(const std::string& arguments) const {
    return run_shell("tmux -u -L " + server_ + " " + arguments);
  }
  std::string screen() const { return tmux("capture-pane -p -t tui").out; }
  void keys(const std::string& literal) const {
    tmux("send-keys -t tui -l " + shell_quoted(literal));
  }
  void control(const std::string& key) const { tmux("send-keys -t tui " + key); }

  // Polls the screen until it shows `text`; returns whether it did within the timeout.
  bool wait_for(const std::string& text, std::chrono::seconds timeout = 60s) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (screen().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  // Waits for the program to end; its exit code, or nullopt.
  std::optional<int> wait_exit(std::chrono::seconds timeout = 30s) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::string text = read_text(exit_file_);
      if (!text.empty() && text.back() == '\n') return std::stoi(text);
      std::this_thread::sleep_for(100ms);
    }
    return std::nullopt;
  }

 private:
  std::string server_;
  std::filesystem::path exit_file_;
};

bool have_tmux() {
  return run_shell("command -v tmux").exit_code == 0;
}

long long submit_arc(const DaemonFixture& daemon) {
  auto result = daemon.cli("submit " + kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find(" queued on sim1 (tooth-arc-12.stl, stl)"), std::string::npos)
      << result.out;
  return daemon.call("job.list")["jobs"].back()["id"].get<long long>();
}

std::vector<json> confirmations(const DaemonFixture& daemon, long long id) {
  std::vector<json> out;
  for (const auto& event : daemon.events(id)) {
    if (event["event"] == "confirmed") out.push_back(event);
  }
  return out;
}

TEST(TuiTmux, TheMeshBannerIsConfirmedOnlyByMThenY) {
  if (!have_tmux()) GTEST_SKIP() << "tmux is not installed";
  DaemonFixture daemon("tui-mesh");
  daemon.start();
  const long long id = submit_arc(daemon);
  daemon.wait_status(id, "paused");

  TmuxTui tui(daemon);
  ASSERT_TRUE(tui.wait_for("LAY THE MESH fiberglass window screen 0.3 mm OVER THE PART"))
      << tui.screen();
  EXPECT_NE(tui.screen().find("press M to confirm"), std::string::npos);
  EXPECT_NE(tui.screen().find("p pause  r resume  c cancel  q quit"), std::string::npos);

  // Unrelated keys and r (a mesh pause is not resumed with r) confirm nothing.
  tui.keys("x");
  tui.keys("r");
  ASSERT_TRUE(tui.wait_for("the job waits for the mesh: lay it, then press M")) << tui.screen();
  tui.keys("b");
  ASSERT_TRUE(tui.wait_for("no job waits for a clear bed")) << tui.screen();
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "paused");

  // M asks; n (or anything but y) sends nothing.
  tui.keys("M");
  ASSERT_TRUE(tui.wait_for("Confirm mesh placed? y/n")) << tui.screen();
  tui.keys("x");
  tui.keys("n");
  ASSERT_TRUE(tui.wait_for("not confirmed; nothing sent")) << tui.screen();
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "paused");
  EXPECT_TRUE(confirmations(daemon, id).empty());

  // m (either case) then y confirms: the job resumes, the journal names the user.
  tui.keys("m");
  ASSERT_TRUE(tui.wait_for("Confirm mesh placed? y/n")) << tui.screen();
  tui.keys("y");
  auto job = daemon.wait_job(id, [](const json& j) { return j["status"] != "paused"; });
  EXPECT_NE(job["status"], "failed") << job.dump();
  auto confirmed = confirmations(daemon, id);
  ASSERT_EQ(confirmed.size(), 1u);
  EXPECT_EQ(confirmed[0]["kind"], "mesh-placed");
  EXPECT_EQ(confirmed[0]["user"]["uid"], ::getuid());
  ASSERT_TRUE(tui.wait_for("job " + std::to_string(id) + ": mesh placed")) << tui.screen();

  tui.keys("q");
  EXPECT_EQ(tui.wait_exit(), std::optional<int>(0));
}

TEST(TuiTmux, ALostDaemonIsRetriedAndInterruptRestoresTheTerminal) {
  if (!have_tmux()) GTEST_SKIP() << "tmux is not installed";
  DaemonFixture daemon("tui-reconnect");
  daemon.start();
  const long long id = submit_arc(daemon);
  daemon.wait_status(id, "paused");

  TmuxTui tui(daemon);
  ASSERT_TRUE(tui.wait_for("LAY THE MESH")) << tui.screen();
  daemon.kill9();
  ASSERT_TRUE(tui.wait_for("zipfabd disconnected — retrying")) << tui.screen();
  // The state is unknown while disconnected: no banner, and M asks nothing.
  EXPECT_EQ(tui.screen().find("LAY THE MESH"), std::string::npos) << tui.screen();
  tui.keys("M");
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(tui.screen().find("Confirm mesh placed?"), std::string::npos) << tui.screen();

  daemon.start();  // recovers the job (and its simulator), still paused for the mesh
  ASSERT_TRUE(tui.wait_for("LAY THE MESH")) << tui.screen();
  EXPECT_EQ(tui.screen().find("disconnected"), std::string::npos) << tui.screen();
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "paused");

  tui.control("C-c");
  EXPECT_EQ(tui.wait_exit(), std::optional<int>(0));
  EXPECT_TRUE(confirmations(daemon, id).empty());
}

TEST(TuiTmux, AnOfflinePrinterShowsWhyItsPortWouldNotOpen) {
  if (!have_tmux()) GTEST_SKIP() << "tmux is not installed";
  const auto port = fresh_dir("tui-offline-port") / "ttyMK4";
  DaemonFixture daemon("tui-offline",
                       "  - name: mk4\n"
                       "    port: " +
                           port.string() +
                           "\n"
                           "    profile: prusa-mk4\n"
                           "    material: pla\n");
  daemon.start();
  auto result = daemon.cli("submit " + kArc + " --printer mk4");
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  TmuxTui tui(daemon);
  ASSERT_TRUE(tui.wait_for("mk4  offline")) << tui.screen();
  EXPECT_TRUE(tui.wait_for("ttyMK4: cannot open (No such file or directory)")) << tui.screen();
}

}  // namespace
}  // namespace zipfab::test
