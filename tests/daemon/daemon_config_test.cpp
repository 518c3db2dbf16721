#include "daemon/daemon_config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/input_error.hpp"
#include "tests/daemon/temp_dir.hpp"

using namespace zipfab::daemon;
using zipfab::daemon::test::TempDir;
namespace fs = std::filesystem;

namespace {

const char* kExample = R"(state_dir: /var/lib/zipfab
socket: /run/zipfab/zipfabd.sock
group: zipfab
log_level: debug
printers:
  - name: mk4
    port: /dev/serial/by-id/usb-Prusa_Original_Prusa_MK4_123-if00
    profile: prusa-mk4
    material: pla
    mesh: fiberglass-screen-0.3
    window: ping-pong
    set: [hotend_temperature_c=215, "fan_speed=50"]
  - name: usb_2
    port: usb:CZPX1234
    profile: ./profiles/my-printer.yaml
    material: petg
  - name: sim-1
    port: sim
    profile: prusa-mk4
    material: pla
    window: credit
    sim: {time_scale: 0.5, heat_time_scale: 0, advanced_ok: true, corrupt_rate: 0.01, seed: 42, baud: 115200, program: ""}
)";

// The message parse() throws for `yaml`, or "no error".
std::string error_of(const std::string& yaml) {
  try {
    DaemonConfig::parse(yaml, "/etc/zipfab/zipfabd.yaml");
  } catch (const zipfab::InputError& error) {
    return error.what();
  }
  return "no error";
}

// One printer's entry: lines name, port, profile, material, then `extra` (indented by 4).
std::string printer(const std::string& name, const std::string& port, const std::string& extra) {
  return "  - name: " + name + "\n    port: " + port +
         "\n    profile: prusa-mk4\n    material: pla\n" + extra;
}

// A config with one printer, mk4 on /dev/ttyACM0: "printers:" is line 1, `extra` line 6.
std::string one_printer(const std::string& extra) {
  return "printers:\n" + printer("mk4", "/dev/ttyACM0", extra);
}

std::string one_sim(const std::string& extra) {
  return "printers:\n" + printer("mk4", "sim", extra);
}

}  // namespace

TEST(DaemonConfig, ParsesTheExample) {
  const auto config = DaemonConfig::parse(kExample, "/etc/zipfab/zipfabd.yaml");
  EXPECT_EQ(config.source, fs::path());
  EXPECT_EQ(config.state_dir, "/var/lib/zipfab");
  EXPECT_EQ(config.socket_path, "/run/zipfab/zipfabd.sock");
  EXPECT_EQ(config.group, "zipfab");
  EXPECT_EQ(config.log_level, "debug");
  ASSERT_EQ(config.printers.size(), 3u);
  const auto& mk4 = config.printers[0];
  EXPECT_EQ(mk4.name, "mk4");
  EXPECT_EQ(mk4.port, "/dev/serial/by-id/usb-Prusa_Original_Prusa_MK4_123-if00");
  EXPECT_EQ(mk4.profile, "prusa-mk4");
  EXPECT_EQ(mk4.material, "pla");
  EXPECT_EQ(mk4.mesh, "fiberglass-screen-0.3");
  EXPECT_EQ(mk4.window, "ping-pong");
  EXPECT_EQ(mk4.overrides, (std::vector<std::string>{"hotend_temperature_c=215", "fan_speed=50"}));
  EXPECT_EQ(mk4.line_in_file, 6);
  const auto& usb = config.printers[1];
  EXPECT_EQ(usb.port, "usb:CZPX1234");
  EXPECT_EQ(usb.profile, "/etc/zipfab/profiles/my-printer.yaml") << "relative to the file";
  EXPECT_EQ(usb.mesh, "");
  EXPECT_EQ(usb.window, "auto");
  EXPECT_EQ(usb.line_in_file, 13);
  const auto& sim = config.printers[2];
  EXPECT_EQ(sim.port, "sim");
  EXPECT_DOUBLE_EQ(sim.sim.time_scale, 0.5);
  EXPECT_DOUBLE_EQ(sim.sim.heat_time_scale, 0);
  EXPECT_TRUE(sim.sim.advanced_ok);
  EXPECT_DOUBLE_EQ(sim.sim.corrupt_rate, 0.01);
  EXPECT_EQ(sim.sim.seed, 42u);
  EXPECT_EQ(sim.sim.baud, 115200);
  EXPECT_EQ(sim.sim.program, "");
  EXPECT_EQ(config.printer("sim-1"), &config.printers[2]);
  EXPECT_EQ(config.printer("mk3"), nullptr);
}

TEST(DaemonConfig, DefaultsForWhatIsNotGiven) {
  const auto config = DaemonConfig::parse(one_printer(""), "/etc/zipfab/zipfabd.yaml");
  EXPECT_EQ(config.state_dir, "/var/lib/zipfab");
  EXPECT_EQ(config.socket_path, "/run/zipfab/zipfabd.sock");
  EXPECT_EQ(config.group, "zipfab");
  EXPECT_EQ(config.log_level, "info");
  ASSERT_EQ(config.printers.size(), 1u);
  EXPECT_EQ(config.printers[0].window, "auto");
  EXPECT_TRUE(config.printers[0].overrides.empty());
  EXPECT_DOUBLE_EQ(config.printers[0].sim.time_scale, 0.05);
  EXPECT_EQ(config.printers[0].sim.seed, 1u);
}

TEST(DaemonConfig, LoadResolvesRelativePathsAgainstTheFilesDirectory) {
  TempDir temp;
  const fs::path file = temp.path() / "conf" / "zipfabd.yaml";
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "state_dir: state\nsocket: ../run/zipfabd.sock\ngroup: \"\"\n" +
                             one_printer("");
  const auto config = DaemonConfig::load(file);
  EXPECT_EQ(config.source, file);
  EXPECT_EQ(config.state_dir, temp.path() / "conf" / "state");
  EXPECT_EQ(config.socket_path, temp.path() / "run" / "zipfabd.sock");
  EXPECT_EQ(config.group, "");
}

TEST(DaemonConfig, MissingFile) {
  TempDir temp;
  try {
    DaemonConfig::load(temp.path() / "nope.yaml");
    FAIL() << "no exception";
  } catch (const zipfab::InputError& error) {
    EXPECT_EQ(std::string(error.what()), (temp.path() / "nope.yaml").string() +
                                             ": cannot read the file: No such file or directory");
  }
}

TEST(DaemonConfig, HttpListensWhereItSays) {
  const auto config = DaemonConfig::parse(
      "http:\n  listen: [127.0.0.1:8090, \"[::1]:8091\", 0.0.0.0:80]\n  trust_loopback: true\n"
      "  api_keys: keys\n" +
          one_printer(""),
      "/etc/zipfab/zipfabd.yaml");
  ASSERT_TRUE(config.http.has_value());
  ASSERT_EQ(config.http->listen.size(), 3u);
  EXPECT_EQ(config.http->listen[0].address, "127.0.0.1");
  EXPECT_EQ(config.http->listen[0].port, 8090);
  EXPECT_TRUE(config.http->listen[0].loopback);
  EXPECT_EQ(config.http->listen[1].address, "::1");
  EXPECT_TRUE(config.http->listen[1].loopback);
  EXPECT_FALSE(config.http->listen[2].loopback);
  EXPECT_TRUE(config.http->trust_loopback);
  EXPECT_EQ(config.http->api_keys, "/etc/zipfab/keys");  // relative to the file
  EXPECT_FALSE(DaemonConfig::parse(one_printer(""), "c.yaml").http.has_value());

  const std::string f = "/etc/zipfab/zipfabd.yaml:";
  EXPECT_EQ(error_of("http: {listen: localhost:80}\n" + one_printer("")),
            f + "1: key 'http.listen': 'localhost' is not an IP address");
  EXPECT_EQ(error_of("http: {listen: 127.0.0.1:99999}\n" + one_printer("")),
            f + "1: key 'http.listen': '99999' is not a port (0 to 65535)");
  EXPECT_EQ(error_of("http: {listen: 127.0.0.1}\n" + one_printer("")),
            f + "1: key 'http.listen': '127.0.0.1' is not ADDRESS:PORT (127.0.0.1:8090)");
  EXPECT_EQ(error_of("http: {tls: on, listen: 127.0.0.1:1}\n" + one_printer("")),
            f + "1: key 'http.tls': unknown key");
  EXPECT_EQ(error_of("http: {trust_loopback: true}\n" + one_printer("")),
            f + "1: key 'http.listen': required, but missing");
}

TEST(DaemonConfig, ErrorsNameFileLineAndKey) {
  const std::string f = "/etc/zipfab/zipfabd.yaml:";
  EXPECT_EQ(error_of(one_printer("")), "no error");
  EXPECT_EQ(error_of("state_dri: /x\n" + one_printer("")),
            f + "1: key 'state_dri': unknown key (did you mean 'state_dir'?)");
  EXPECT_EQ(error_of("colour: blue\n" + one_printer("")), f + "1: key 'colour': unknown key");
  EXPECT_EQ(error_of(one_printer("    prot: /dev/ttyACM1\n")),
            f + "6: key 'printers[0].prot': unknown key (did you mean 'port'?)");
  EXPECT_EQ(error_of(one_sim("    sim: {time_scael: 1}\n")),
            f + "6: key 'printers[0].sim.time_scael': unknown key (did you mean 'time_scale'?)");
  EXPECT_EQ(error_of("printers:\n  - name: mk4\n    profile: prusa-mk4\n    material: pla\n"),
            f + "2: key 'printers[0].port': required, but missing");
  EXPECT_EQ(error_of("printers:\n  - name: mk4\n    port: sim\n    material: pla\n"),
            f + "2: key 'printers[0].profile': required, but missing");
  EXPECT_EQ(error_of("printers:\n  - name: mk4\n    port: sim\n    profile: p\n"),
            f + "2: key 'printers[0].material': required, but missing");
  EXPECT_EQ(error_of("printers:\n  - port: sim\n    profile: p\n    material: pla\n"),
            f + "2: key 'printers[0].name': required, but missing");
  EXPECT_EQ(error_of("printers: []\n"),
            f + "1: key 'printers': no printers listed; at least one is needed");
  EXPECT_EQ(error_of("printers:\n"),
            f + "1: key 'printers': no printers listed; at least one is needed");
  EXPECT_EQ(error_of("state_dir: /x\n"),
            f + "1: key 'printers': no printers listed; at least one is needed");
  EXPECT_EQ(error_of(""), f + "1: key 'printers': no printers listed; at least one is needed");
  EXPECT_EQ(error_of("printers: mk4\n"), f + "1: key 'printers': expected a list of printers");
  EXPECT_EQ(error_of("printers:\n  - mk4\n"),
            f + "2: key 'printers[0]': expected a mapping with name, port, profile and material");
  EXPECT_EQ(
      error_of("printers:\n" + printer("MK4", "sim", "")),
      f + "2: key 'printers[0].name': 'MK4' is not a printer name (a-z, 0-9, '-' and '_' only)");
  EXPECT_EQ(
      error_of("printers:\n" + printer("mk 4", "sim", "")),
      f + "2: key 'printers[0].name': 'mk 4' is not a printer name (a-z, 0-9, '-' and '_' only)");
  EXPECT_EQ(error_of(one_printer("") + printer("mk4", "sim", "")),
            f + "6: key 'printers[1].name': 'mk4' is already the name of printers[0] (line 2)");
  EXPECT_EQ(error_of("printers:\n  - name: mk4\n    port:\n    profile: p\n    material: pla\n"),
            f + "3: key 'printers[0].port': expected a text value");
  EXPECT_EQ(error_of(one_printer("    window: fast\n")),
            f + "6: key 'printers[0].window': 'fast' is not auto, ping-pong or credit");
  EXPECT_EQ(error_of(one_printer("    sim: {time_scale: 1}\n")),
            f + "6: key 'printers[0].sim': a sim block needs port: sim (port is '/dev/ttyACM0')");
  EXPECT_EQ(error_of(one_sim("    sim: {time_scale: -1}\n")),
            f + "6: key 'printers[0].sim.time_scale': must not be negative (is -1)");
  EXPECT_EQ(error_of(one_sim("    sim:\n      heat_time_scale: -0.5\n")),
            f + "7: key 'printers[0].sim.heat_time_scale': must not be negative (is -0.5)");
  EXPECT_EQ(error_of(one_sim("    sim: {time_scale: fast}\n")),
            f + "6: key 'printers[0].sim.time_scale': expected a number, got 'fast'");
  EXPECT_EQ(error_of(one_sim("    sim: {corrupt_rate: 2}\n")),
            f + "6: key 'printers[0].sim.corrupt_rate': must be between 0 and 1 (is 2)");
  EXPECT_EQ(error_of(one_sim("    sim: {seed: -3}\n")),
            f + "6: key 'printers[0].sim.seed': expected a whole number of at least 0, got '-3'");
  EXPECT_EQ(error_of(one_sim("    sim: {advanced_ok: maybe}\n")),
            f + "6: key 'printers[0].sim.advanced_ok': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of(one_sim("    sim: [1]\n")),
            f + "6: key 'printers[0].sim': expected a mapping");
  EXPECT_EQ(error_of("printers:\n" + printer("mk4", "ttyACM0", "")),
            f + "3: key 'printers[0].port': 'ttyACM0' is not a device path (/dev/...), usb:<serial "
                "number> or sim");
  EXPECT_EQ(error_of("printers:\n" + printer("mk4", "\"usb:\"", "")),
            f + "3: key 'printers[0].port': 'usb:' is not a device path (/dev/...), usb:<serial "
                "number> or sim");
  EXPECT_EQ(error_of(one_printer("    set: [hotend_temperature_c]\n")),
            f + "6: key 'printers[0].set[0]': 'hotend_temperature_c' is not key=value");
  EXPECT_EQ(error_of(one_printer("    set: a=1\n")),
            f + "6: key 'printers[0].set': expected a list of key=value");
  EXPECT_EQ(
      error_of("printers:\n  - name: mk4\n    port: sim\n    profile: p\n    material: [pla]\n"),
      f + "5: key 'printers[0].material': expected a text value");
  EXPECT_EQ(error_of("log_level: loud\n" + one_printer("")),
            f + "1: key 'log_level': 'loud' is not one of trace, debug, info, warn, error, "
                "critical, off");
  EXPECT_EQ(error_of("state_dir: \"\"\n" + one_printer("")),
            f + "1: key 'state_dir': must not be empty");
  EXPECT_EQ(error_of("socket: [a]\n" + one_printer("")),
            f + "1: key 'socket': expected a text value");
  EXPECT_EQ(error_of("group: a\ngroup: b\n" + one_printer("")),
            f + "2: key 'group': given twice (first at line 1)");
  EXPECT_EQ(error_of("- a\n- b\n"), f + "1: the configuration must be a mapping of key: value");
}

TEST(DaemonConfig, YamlSyntaxErrorNamesItsLine) {
  EXPECT_EQ(error_of("printers:\n  - name: mk4\n   port: sim\n"),
            "/etc/zipfab/zipfabd.yaml:3: not valid YAML: end of sequence not found");
  // yaml-cpp names the line where it notices: here the end of the text.
  EXPECT_EQ(error_of(one_printer("    set: [a=1\n")),
            "/etc/zipfab/zipfabd.yaml:7: not valid YAML: end of sequence flow not found");
  EXPECT_EQ(error_of("printers:\n  - name: mk4: 2\n"),
            "/etc/zipfab/zipfabd.yaml:2: not valid YAML: illegal map value");
}

TEST(DaemonConfig, TheSimulatedFirmwaresIdleTimers) {
  auto config = DaemonConfig::parse(
      one_sim("    sim: {idle_timeout_s: 600, idle_timeout_style: klipper, stepper_timeout_s: 120,"
              " inactivity_shutdown_s: 900}\n"),
      "x.yaml");
  const auto& sim = config.printers[0].sim;
  EXPECT_DOUBLE_EQ(sim.idle_timeout_s, 600);
  EXPECT_EQ(sim.idle_timeout_style, "klipper");
  EXPECT_DOUBLE_EQ(sim.stepper_timeout_s, 120);
  EXPECT_DOUBLE_EQ(sim.inactivity_shutdown_s, 900);
  EXPECT_EQ(DaemonConfig::parse(one_sim(""), "x.yaml").printers[0].sim.idle_timeout_style,
            "marlin");
  EXPECT_EQ(error_of(one_sim("    sim: {idle_timeout_style: reprap}\n")),
            "/etc/zipfab/zipfabd.yaml:6: key 'printers[0].sim.idle_timeout_style': 'reprap' is "
            "not marlin or klipper");
}

TEST(DaemonConfig, ReplyTimeoutAndSimulatedSilence) {
  const std::string f = "/etc/zipfab/zipfabd.yaml:";
  auto config = DaemonConfig::parse(
      one_sim("    reply_timeout_s: 0.5\n    sim: {stall_at_line: 400, stall_s: 3}\n"),
      "/etc/zipfab/zipfabd.yaml");
  EXPECT_DOUBLE_EQ(config.printers[0].reply_timeout_s, 0.5);
  EXPECT_EQ(config.printers[0].sim.stall_at_line, 400);
  EXPECT_DOUBLE_EQ(config.printers[0].sim.stall_s, 3);
  EXPECT_EQ(DaemonConfig::parse(one_sim(""), "x.yaml").printers[0].reply_timeout_s, 0);
  EXPECT_EQ(error_of(one_sim("    reply_timeout_s: 0.01\n")),
            f + "6: key 'printers[0].reply_timeout_s': 0.01 s is too short (at least 0.1 s)");
}
