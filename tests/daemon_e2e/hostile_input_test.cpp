// zipfabd under hostile input while it prints: request lines that used to end the process, and
// journals damaged while it was down. The print in progress must end with every command
// acknowledged, and a damaged job must not keep the others (or the daemon) from starting.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

const std::string kArc = source_path("examples/parts/tooth-arc-12.stl").string();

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

}  // namespace
}  // namespace zipfab::test
