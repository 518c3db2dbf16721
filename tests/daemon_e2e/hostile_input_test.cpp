// zipfabd under hostile input while it prints: request lines that used to end the process, and
// journals damaged while it was down. The print in progress must end with every command
// acknowledged, and a damaged job must not keep the others (or the daemon) from starting.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <fstream>
#include <sstream>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

struct Hostile {
  std::string line;
  int code;
};

// Every line gets a JSON-RPC error with this code, and the connection stays open.
std::vector<Hostile> hostile_lines() {
  const auto with = [](const std::string& id, const std::string& rest = R"("method":"job.list")") {
    return R"({"jsonrpc":"2.0","id":)" + id + "," + rest + "}";
  };
  const auto params = [](const std::string& method, const std::string& body) {
    return R"({"jsonrpc":"2.0","id":1,"method":")" + method + R"(","params":)" + body + "}";
  };
  return {
      {with("1e400"), -32700},
      {with("-1e400"), -32700},
      {with("1" + std::string(400, '0')), -32700},
      {with("1e99999999999999999999"), -32700},
      {with("NaN"), -32700},
      {with("-Infinity"), -32700},
      {with("0x10"), -32700},
      {with("01"), -32700},
      {with("true"), -32600},
      {with("[1e400]"), -32700},
      {with("{}"), -32600},
      {with("\"\\ud800\""), -32700},
      {with("\"\xc3\x28\""), -32700},
      {with("1", R"("method":")" + std::string(10000, 'm') + "\""), -32601},
      {with("2", R"("method":"")"), -32601},
      {with("3", R"("method":"job.list\u0000x")"), -32601},
      {with("4", R"("method":null)"), -32600},
      {with("5", R"("method":["job.list"])"), -32600},
      {params("job.get", R"({"job":1e308})"), -32602},
      {params("job.get", R"({"job":-1})"), -32000},
      {params("job.get", R"({"job":9223372036854775807})"), -32000},
      {params("job.get", R"({"job":18446744073709551615})"), -32602},
      {params("job.get", R"({"job":-9223372036854775809})"), -32602},
      {params("job.get", R"({"job":1.5})"), -32602},
      {params("job.get", R"({"job":"99999999999999999999999"})"), -32602},
      {params("job.get", R"({"job":"1e3"})"), -32602},
      {params("job.get", R"({"job":[1]})"), -32602},
      {params("job.get", R"({"job":{"id":1}})"), -32602},
      {params("job.get", R"({"job":true})"), -32602},
      {params("job.get", R"({"job":1e400})"), -32700},
      {params("job.resume", R"({"confirm":")" + std::string(5000, 'y') + R"(","job":1})"), -32602},
      {params("job.resume", R"({"confirm":1e300})"), -32602},
      {params("job.cancel", R"({"printer":")" + std::string(5000, 'p') + R"("})"), -32000},
      {params("job.pause", R"({"printer":null,"job":"x"})"), -32602},
      {params("printer.status", R"({"printer":123})"), -32602},
      {params("job.submit", R"({"printer":"nope","path":"/etc/hostname"})"), -32000},
      {params("job.submit", R"({"printer":"sim1","path":"/etc/passwd\u0000.gcode"})"), -32602},
      // Devices would block the event loop or fill the disk (an endless copy; fuzz_control_socket).
      {params("job.submit", R"({"printer":"sim1","path":"/dev/zero","kind":"gcode"})"), -32602},
      {params("job.submit", R"({"printer":"sim1","path":"/dev/stdin","kind":"gcode"})"), -32602},
      {params("job.submit", R"({"printer":"sim1","path":"/dev/null","kind":"gcode"})"), -32602},
      {params("job.submit", R"({"printer":"sim1","content_base64":"!!!","file_name":"a.gcode"})"),
       -32602},
      {params("job.submit", R"({"printer":"sim1","content_base64":"QQ==","file_name":")" +
                                std::string(300, 'f') + R"(.gcode"})"),
       -32602},
      {params("job.submit",
              R"({"printer":"sim1","content_base64":"QQ==","file_name":"../x.gcode"})"),
       -32602},
      {params("job.submit", R"({"printer":"sim1","path":"/etc/hostname","set":[1e300]})"), -32602},
      {params("job.submit", R"({"printer":"sim1","path":"/etc/hostname","kind":"zzz"})"), -32602},
      {params("job.submit", R"({"printer":"sim1","path":"/etc/hostname","mesh":"no-such-mesh"})"),
       -32602},
      {params("job.list", R"([])"), -32602},
      {params("job.list", R"("x")"), -32602},
      {R"({"jsonrpc":"2.0","id":1,"method":"job.list","params":)" + std::string(65, '[') +
           std::string(65, ']') + "}",
       -32700},
      {std::string(5000, '[') + std::string(5000, ']'), -32700},
      {std::string(5000, '{'), -32700},
      {"\"" + std::string(200000, 'x') + "\"", -32600},
      {std::string("\x00\x01\x02\xff\xfe", 5), -32700},
      {"\xef\xbb\xbf{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"nope\"}", -32601},
      {"{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"nope\"} trailing", -32700},
  };
}

TEST(DaemonHostileInput, EveryEdgeLineGetsAnErrorWhileThePrintGoesOnToTheEnd) {
  DaemonFixture daemon("hostile-lines", DaemonFixture::default_printer(0.05));
  daemon.start();
  const pid_t pid = daemon.pid();
  const long long id = submit(daemon, kArc + " --printer sim1");
  daemon.wait_job(id, [](const json& j) {
    return j["status"] == "printing" && j["progress"]["last_acked_layer"].get<int>() >= 1;
  });

  auto raw = daemon.client();
  for (const auto& hostile : hostile_lines()) {
    SCOPED_TRACE(hostile.line.substr(0, 100));
    raw->send_raw(hostile.line + "\n");
    auto reply = raw->read_raw_line(std::chrono::seconds(10));
    ASSERT_TRUE(reply) << "no reply: the connection or zipfabd is gone";
    const auto value = json::parse(*reply);
    EXPECT_EQ(value["error"]["code"], hostile.code) << *reply;
    EXPECT_LE(value["error"]["message"].get<std::string>().size(), 400u)
        << "the error echoes too much";
  }
  // A line over the 1 MiB limit closes its own connection, and only that one.
  {
    auto big = daemon.client();
    big->send_raw(R"({"jsonrpc":"2.0","id":1,"method":")" + std::string(1 << 20, 'x') + "\n");
    auto reply = big->read_raw_line(std::chrono::seconds(5));
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["error"]["code"], -32002);
  }
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "printing")
      << "the barrage must land while the plate prints";

  const auto job = daemon.wait_status(id, "done", std::chrono::seconds(300));
  EXPECT_EQ(daemon.pid(), pid);
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(job["progress"]["commands_acked"], commands.size());
  EXPECT_EQ(executed_in_order(settled_trace(daemon.sim_trace()), commands), commands.size())
      << "every command of the file reached the printer once, in order";
  EXPECT_EQ(daemon.log().find("terminating"), std::string::npos) << daemon.log();
  // And the connection that sent it all is still served.
  raw->send_raw(R"({"jsonrpc":"2.0","id":"last","method":"daemon.info"})"
                "\n");
  auto reply = raw->read_raw_line(std::chrono::seconds(5));
  ASSERT_TRUE(reply);
  EXPECT_EQ(json::parse(*reply)["result"]["pid"], pid);
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::filesystem::path job_dir(const DaemonFixture& daemon, long long id) {
  char name[16];
  std::snprintf(name, sizeof name, "%06lld", id);
  return daemon.state() / "jobs" / name;
}

// Replaces line `number` (1-based) of events.jsonl; returns the whole damaged text.
std::string damage_line(const std::filesystem::path& events, std::size_t number,
                        const std::function<std::string(std::string)>& change) {
  std::istringstream in(read_bytes(events));
  std::string text;
  std::size_t at = 0;
  for (std::string line; std::getline(in, line);)
    text += (++at == number ? change(line) : line) + "\n";
  write_bytes(events, text);
  return text;
}

// Three jobs damaged while zipfabd was down (killed in the middle of a print): a line that is
// not JSON, a seq that jumps, a progress record of the wrong size. Each is failed naming the
// damage, its damaged file kept byte for byte; the undamaged job recovers and prints.
TEST(DaemonHostileInput, DamagedJournalsFailTheirJobsAndTheOthersRecover) {
  DaemonFixture daemon("damaged-journals", DaemonFixture::default_printer(0.05));
  daemon.start();
  const long long printing = submit(daemon, kArc + " --printer sim1");
  const long long intact = submit(daemon, kArc + " --printer sim1");
  const long long not_json = submit(daemon, kArc + " --printer sim1");
  const long long seq_jump = submit(daemon, kArc + " --printer sim1");
  for (long long id : {intact, not_json, seq_jump}) daemon.wait_status(id, "ready");
  daemon.wait_job(printing, [](const json& j) {
    return j["status"] == "printing" && j["progress"]["last_acked_layer"].get<int>() >= 1;
  });
  daemon.kill9();
  daemon.kill_simulators();

  const std::string short_progress = "{\"plate\":1,\"line\":4";
  write_bytes(job_dir(daemon, printing) / "progress", short_progress);
  const std::string not_json_text = damage_line(
      job_dir(daemon, not_json) / "events.jsonl", 2,
      [](std::string line) { return line.substr(0, 20) + std::string("\0\0\0\0", 4) + "garbage"; });
  const std::string seq_jump_text = damage_line(
      job_dir(daemon, seq_jump) / "events.jsonl", 3,
      [](std::string line) { return line.replace(line.find("\"seq\":3"), 7, "\"seq\":30"); });

  daemon.start();
  const auto failed = [&](long long id) { return daemon.wait_status(id, "failed"); };
  const auto printing_job = failed(printing);
  EXPECT_EQ(printing_job["message"],
            "journal damaged: the progress record (it is 19 bytes, not 128); the damaged file is "
            "kept as progress.damaged");
  EXPECT_EQ(read_bytes(job_dir(daemon, printing) / "progress.damaged"), short_progress);

  const auto not_json_job = failed(not_json);
  const auto message = not_json_job["message"].get<std::string>();
  EXPECT_TRUE(message.starts_with("journal damaged at line 2 of events.jsonl (")) << message;
  EXPECT_TRUE(message.ends_with("; the damaged file is kept as events.jsonl.damaged")) << message;
  EXPECT_EQ(read_bytes(job_dir(daemon, not_json) / "events.jsonl.damaged"), not_json_text);

  const auto seq_job = failed(seq_jump);
  EXPECT_EQ(seq_job["message"],
            "journal damaged at line 3 of events.jsonl (seq 30 where 3 was expected); the damaged "
            "file is kept as events.jsonl.damaged");
  EXPECT_EQ(read_bytes(job_dir(daemon, seq_jump) / "events.jsonl.damaged"), seq_jump_text);
  // The failed event is journalled after the good part, with the damage as data.
  const auto events = daemon.journal(seq_jump);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[2]["seq"], 3);
  EXPECT_EQ(events[2]["event"], "failed");
  EXPECT_EQ(events[2]["journal_damage"]["line"], 3);

  // The intact job recovers: a part may be on the bed, so it waits for the bed first.
  daemon.wait_status(intact, "awaiting-bed-clear");
  ASSERT_EQ(daemon.cli("resume " + std::to_string(intact) + " --yes").exit_code, 0);
  const auto done = daemon.wait_status(intact, "done", std::chrono::seconds(300));
  EXPECT_EQ(done["progress"]["commands_acked"],
            file_commands(plate_gcode(daemon, intact, 1)).size());

  // A second restart finds nothing new to repair.
  EXPECT_EQ(daemon.stop(), 0);
  daemon.start();
  for (long long id : {printing, not_json, seq_jump})
    EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "failed");
  EXPECT_EQ(daemon.call("job.get", {{"job", intact}})["status"], "done");
  EXPECT_FALSE(std::filesystem::exists(job_dir(daemon, seq_jump) / "events.jsonl.damaged.2"));
}

}  // namespace
}  // namespace zipfab::test
