#include "daemon/daemon_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <tuple>

#include "core/closest_name.hpp"
#include "core/excerpt.hpp"
#include "core/input_error.hpp"

namespace zipfab::daemon {

namespace fs = std::filesystem;

namespace {

std::string suggestion(std::string_view key, const std::vector<std::string_view>& known) {
  const std::string best = closest_name(key, known);
  return best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best);
}

bool looks_like_path(const std::string& value) {
  return value.find('/') != std::string::npos || value.ends_with(".yaml") ||
         value.ends_with(".yml");
}

class Parser {
 public:
  Parser(std::string source_name, fs::path base_dir)
      : source_(std::move(source_name)), base_dir_(std::move(base_dir)) {}

  DaemonConfig parse(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& failure) {
      throw InputError(
          fmt::format("{}:{}: not valid YAML: {}", source_, failure.mark.line + 1, failure.msg));
    }
    DaemonConfig config;
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap())
      throw InputError(fmt::format("{}:{}: the configuration must be a mapping of key: value",
                                   source_, line(root)));
    auto keys =
        check_keys(root, "", {"state_dir", "socket", "group", "log_level", "printers", "http"});
    if (auto node = keys.find("http"); node != keys.end()) config.http = parse_http(node->second);
    if (auto node = keys.find("state_dir"); node != keys.end())
      config.state_dir = path_value(node->second, "state_dir");
    if (auto node = keys.find("socket"); node != keys.end())
      config.socket_path = path_value(node->second, "socket");
    if (auto node = keys.find("group"); node != keys.end())
      config.group = string_value(node->second, "group");
    if (auto node = keys.find("log_level"); node != keys.end()) {
      config.log_level = string_value(node->second, "log_level");
      static const std::vector<std::string_view> levels{"trace", "debug",    "info", "warn",
                                                        "error", "critical", "off"};
      if (std::find(levels.begin(), levels.end(), config.log_level) == levels.end())
        throw error(node->second, "log_level",
                    fmt::format("'{}' is not one of trace, debug, info, warn, error, critical, off",
                                config.log_level));
    }
    auto printers = keys.find("printers");
    if (printers == keys.end() || (printers->second.IsSequence() && printers->second.size() == 0) ||
        printers->second.IsNull())
      throw error(printers == keys.end() ? root : printers->second, "printers",
                  "no printers listed; at least one is needed");
    if (!printers->second.IsSequence())
      throw error(printers->second, "printers", "expected a list of printers");
    std::size_t index = 0;
    for (const auto& item : printers->second) {
      PrinterConfig printer = parse_printer(item, fmt::format("printers[{}]", index++));
      for (std::size_t other = 0; other < config.printers.size(); ++other)
        if (config.printers[other].name == printer.name)
          throw error(item["name"], fmt::format("printers[{}].name", index - 1),
                      fmt::format("'{}' is already the name of printers[{}] (line {})",
                                  printer.name, other, config.printers[other].line_in_file));
      config.printers.push_back(std::move(printer));
    }
    return config;
  }

 private:
  std::string source_;
  fs::path base_dir_;

  // A value left empty ("port:") has no position of its own: its key's line is meant.
  std::vector<std::pair<YAML::Node, int>> empty_value_lines_;

  int line(const YAML::Node& node) const {
    if (node.IsNull())
      for (const auto& [value, key_line] : empty_value_lines_)
        if (value.is(node)) return key_line;
    return std::max(1, node.Mark().line + 1);  // an empty document has no position
  }

  InputError error(const YAML::Node& node, const std::string& key, const std::string& what) const {
    return InputError(fmt::format("{}:{}: key '{}': {}", source_, line(node), key, what));
  }

  // The mapping's entries by key; throws for unknown or repeated keys.
  std::map<std::string, YAML::Node> check_keys(const YAML::Node& map, const std::string& prefix,
                                               const std::vector<std::string_view>& known) {
    std::map<std::string, YAML::Node> entries;
    for (const auto& item : map) {
      const std::string key = item.first.Scalar();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw error(item.first, full, "unknown key" + suggestion(key, known));
      if (auto seen = entries.find(key); seen != entries.end())
        throw error(item.first, full,
                    fmt::format("given twice (first at line {})", line(seen->second)));
      if (item.second.IsNull()) empty_value_lines_.emplace_back(item.second, line(item.first));
      entries.emplace(key, item.second);
    }
    return entries;
  }

  std::string string_value(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) throw error(node, key, "expected a text value");
    return node.Scalar();
  }

  fs::path path_value(const YAML::Node& node, const std::string& key) const {
    const std::string text = string_value(node, key);
    if (text.empty()) throw error(node, key, "must not be empty");
    return resolve(text);
  }

  // Relative paths are relative to the configuration file's directory, not to the daemon's
  // working directory (which systemd sets to /).
  std::string resolve(const std::string& text) const {
    fs::path path(text);
    return path.is_absolute() ? text : (base_dir_ / path).lexically_normal().string();
  }

  double number_value(const YAML::Node& node, const std::string& key) const {
    double value = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value))
      throw error(node, key, fmt::format("expected a number, got '{}'", describe(node)));
    return value;
  }

  double non_negative(const YAML::Node& node, const std::string& key) const {
    double value = number_value(node, key);
    if (value < 0)
      throw error(node, key, fmt::format("must not be negative (is {})", node.Scalar()));
    return value;
  }

  std::uint64_t count_value(const YAML::Node& node, const std::string& key) const {
    std::uint64_t value = 0;
    if (!node.IsScalar() || node.Scalar().starts_with("-") ||
        !YAML::convert<std::uint64_t>::decode(node, value))
      throw error(node, key,
                  fmt::format("expected a whole number of at least 0, got '{}'", describe(node)));
    return value;
  }

  bool bool_value(const YAML::Node& node, const std::string& key) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
      throw error(node, key, fmt::format("expected true or false, got '{}'", describe(node)));
    return value;
  }

  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return node.Scalar();
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a mapping";
    return "nothing";
  }

  HttpEndpoint endpoint(const YAML::Node& node, const std::string& key) {
    const std::string text = string_value(node, key);
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon + 1 == text.size())
      throw error(node, key, fmt::format("'{}' is not ADDRESS:PORT (127.0.0.1:8090)", text));
    HttpEndpoint out;
    out.address = text.substr(0, colon);
    if (out.address.size() > 2 && out.address.front() == '[' && out.address.back() == ']')
      out.address = out.address.substr(1, out.address.size() - 2);
    boost::system::error_code failed;
    const auto address = boost::asio::ip::make_address(out.address, failed);
    if (failed) throw error(node, key, fmt::format("'{}' is not an IP address", out.address));
    const std::string port = text.substr(colon + 1);
    if (port.size() > 5 ||
        !std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
        std::stoul(port) > 65535)
      throw error(node, key, fmt::format("'{}' is not a port (0 to 65535)", port));
    out.port = static_cast<unsigned short>(std::stoul(port));
    out.loopback = address.is_loopback();
    return out;
  }

  HttpConfig parse_http(const YAML::Node& node) {
    if (!node.IsMap())
      throw error(node, "http",
                  "expected a mapping with listen (and trust_loopback, api_keys, upload_max_mb, "
                  "max_sessions)");
    HttpConfig http;
    http.line_in_file = line(node);
    auto keys = check_keys(
        node, "http", {"listen", "trust_loopback", "api_keys", "upload_max_mb", "max_sessions"});
    auto listen = keys.find("listen");
    if (listen == keys.end()) throw error(node, "http.listen", "required, but missing");
    if (listen->second.IsSequence()) {
      for (std::size_t k = 0; k < listen->second.size(); ++k)
        http.listen.push_back(endpoint(listen->second[k], fmt::format("http.listen[{}]", k)));
    } else {
      http.listen.push_back(endpoint(listen->second, "http.listen"));
    }
    if (http.listen.empty()) throw error(listen->second, "http.listen", "no address listed");
    if (auto item = keys.find("trust_loopback"); item != keys.end())
      http.trust_loopback = bool_value(item->second, "http.trust_loopback");
    if (auto item = keys.find("api_keys"); item != keys.end())
      http.api_keys = path_value(item->second, "http.api_keys");
    for (auto [name, into, most] : {std::tuple{"upload_max_mb", &http.upload_max_mb, 100000ULL},
                                    std::tuple{"max_sessions", &http.max_sessions, 10000ULL}}) {
      auto item = keys.find(name);
      if (item == keys.end()) continue;
      const std::string key = std::string("http.") + name;
      *into = count_value(item->second, key);
      if (*into < 1 || *into > most)
        throw error(item->second, key, fmt::format("must be 1 to {} (is {})", most, *into));
    }
    return http;
  }

  PrinterConfig parse_printer(const YAML::Node& node, const std::string& prefix) {
    PrinterConfig printer;
    printer.line_in_file = line(node);
    if (!node.IsMap())
      throw error(node, prefix, "expected a mapping with name, port, profile and material");
    auto keys = check_keys(
        node, prefix,
        {"name", "port", "profile", "material", "mesh", "window", "set", "sim", "reply_timeout_s"});
    const auto key = [&](const char* name) { return prefix + "." + name; };
    for (const char* required : {"name", "port", "profile", "material"})
      if (!keys.contains(required)) throw error(node, key(required), "required, but missing");

    printer.name = string_value(keys["name"], key("name"));
    if (printer.name.empty() || !std::all_of(printer.name.begin(), printer.name.end(), [](char c) {
          return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
        }))
      throw error(
          keys["name"], key("name"),
          fmt::format("'{}' is not a printer name (a-z, 0-9, '-' and '_' only)", printer.name));

    printer.port = string_value(keys["port"], key("port"));
    const bool usb = printer.port.starts_with("usb:") && printer.port.size() > 4;
    if (printer.port != "sim" && !usb && !printer.port.starts_with("/"))
      throw error(keys["port"], key("port"),
                  fmt::format("'{}' is not a device path (/dev/...), usb:<serial number> or sim",
                              printer.port));

    for (auto [name, into] :
         {std::pair{"profile", &printer.profile}, std::pair{"material", &printer.material}}) {
      *into = string_value(keys[name], key(name));
      if (into->empty()) throw error(keys[name], key(name), "must not be empty");
      if (looks_like_path(*into)) *into = resolve(*into);
    }
    if (keys.contains("mesh")) {
      printer.mesh = keys["mesh"].IsNull() ? "" : string_value(keys["mesh"], key("mesh"));
      if (looks_like_path(printer.mesh)) printer.mesh = resolve(printer.mesh);
    }
    if (keys.contains("window")) {
      printer.window = string_value(keys["window"], key("window"));
      if (printer.window != "auto" && printer.window != "ping-pong" && printer.window != "credit")
        throw error(keys["window"], key("window"),
                    fmt::format("'{}' is not auto, ping-pong or credit", printer.window));
    }
    if (keys.contains("reply_timeout_s")) {
      printer.reply_timeout_s = non_negative(keys["reply_timeout_s"], key("reply_timeout_s"));
      if (printer.reply_timeout_s < 0.1)
        throw error(keys["reply_timeout_s"], key("reply_timeout_s"),
                    fmt::format("{} s is too short (at least 0.1 s)", printer.reply_timeout_s));
    }
    if (keys.contains("set")) {
      const YAML::Node& list = keys["set"];
      if (!list.IsSequence() && !list.IsNull())
        throw error(list, key("set"), "expected a list of key=value");
      std::size_t index = 0;
      for (const auto& item : list) {
        const std::string item_key = fmt::format("{}.set[{}]", prefix, index++);
        std::string text = string_value(item, item_key);
        if (text.find('=') == std::string::npos || text.starts_with("="))
          throw error(item, item_key, fmt::format("'{}' is not key=value", text));
        printer.overrides.push_back(std::move(text));
      }
    }
    if (keys.contains("sim")) {
      const YAML::Node& sim = keys["sim"];
      if (printer.port != "sim")
        throw error(sim, key("sim"),
                    fmt::format("a sim block needs port: sim (port is '{}')", printer.port));
      if (!sim.IsMap() && !sim.IsNull()) throw error(sim, key("sim"), "expected a mapping");
      if (sim.IsMap()) parse_sim(sim, key("sim"), printer.sim);
    }
    return printer;
  }

  void parse_sim(const YAML::Node& node, const std::string& prefix, SimConfig& sim) {
    auto keys = check_keys(node, prefix,
                           {"time_scale",
                            "heat_time_scale",
                            "advanced_ok",
                            "autoreport_temp",
                            "arcs",
                            "corrupt_rate",
                            "drop_ok_rate",
                            "reply_latency_ms",
                            "serial_poll_ms",
                            "line_rules",
                            "seed",
                            "baud",
                            "program",
                            "stall_at_line",
                            "stall_s",
                            "stray_tail_at_line",
                            "stepper_timeout_s",
                            "idle_timeout_s",
                            "idle_timeout_style",
                            "inactivity_shutdown_s"});
    const auto key = [&](const char* name) { return prefix + "." + name; };
    if (keys.contains("time_scale"))
      sim.time_scale = non_negative(keys["time_scale"], key("time_scale"));
    if (keys.contains("heat_time_scale"))
      sim.heat_time_scale = non_negative(keys["heat_time_scale"], key("heat_time_scale"));
    if (keys.contains("advanced_ok"))
      sim.advanced_ok = bool_value(keys["advanced_ok"], key("advanced_ok"));
    if (keys.contains("autoreport_temp"))
      sim.autoreport_temp = bool_value(keys["autoreport_temp"], key("autoreport_temp"));
    if (keys.contains("arcs")) sim.arcs = bool_value(keys["arcs"], key("arcs"));
    if (keys.contains("corrupt_rate")) {
      sim.corrupt_rate = non_negative(keys["corrupt_rate"], key("corrupt_rate"));
      if (sim.corrupt_rate > 1)
        throw error(keys["corrupt_rate"], key("corrupt_rate"),
                    fmt::format("must be between 0 and 1 (is {})", keys["corrupt_rate"].Scalar()));
    }
    if (keys.contains("drop_ok_rate")) {
      sim.drop_ok_rate = non_negative(keys["drop_ok_rate"], key("drop_ok_rate"));
      if (sim.drop_ok_rate > 1)
        throw error(keys["drop_ok_rate"], key("drop_ok_rate"),
                    fmt::format("must be between 0 and 1 (is {})", keys["drop_ok_rate"].Scalar()));
    }
    for (auto [name, field] : {std::pair{"reply_latency_ms", &sim.reply_latency_ms},
                               std::pair{"serial_poll_ms", &sim.serial_poll_ms}}) {
      if (!keys.contains(name)) continue;
      *field = non_negative(keys[name], key(name));
      if (*field > 1000)
        throw error(keys[name], key(name),
                    fmt::format("{} ms is more than a second", keys[name].Scalar()));
    }
    if (keys.contains("line_rules")) {
      sim.line_rules = string_value(keys["line_rules"], key("line_rules"));
      if (sim.line_rules != "marlin1" && sim.line_rules != "marlin2")
        throw error(keys["line_rules"], key("line_rules"),
                    fmt::format("'{}' is not marlin1 or marlin2", excerpt(sim.line_rules)));
    }
    if (keys.contains("seed")) sim.seed = count_value(keys["seed"], key("seed"));
    if (keys.contains("baud")) {
      const std::uint64_t baud = count_value(keys["baud"], key("baud"));
      if (baud > 100'000'000)
        throw error(keys["baud"], key("baud"), fmt::format("{} is not a baud rate", baud));
      sim.baud = static_cast<long>(baud);
    }
    if (keys.contains("stall_at_line"))
      sim.stall_at_line =
          static_cast<std::int64_t>(count_value(keys["stall_at_line"], key("stall_at_line")));
    if (keys.contains("stall_s")) sim.stall_s = non_negative(keys["stall_s"], key("stall_s"));
    if (keys.contains("stray_tail_at_line"))
      sim.stray_tail_at_line = static_cast<std::int64_t>(
          count_value(keys["stray_tail_at_line"], key("stray_tail_at_line")));
    for (auto [name, field] : {std::pair{"stepper_timeout_s", &sim.stepper_timeout_s},
                               std::pair{"idle_timeout_s", &sim.idle_timeout_s},
                               std::pair{"inactivity_shutdown_s", &sim.inactivity_shutdown_s}}) {
      if (keys.contains(name)) *field = non_negative(keys[name], key(name));
    }
    if (keys.contains("idle_timeout_style")) {
      sim.idle_timeout_style = string_value(keys["idle_timeout_style"], key("idle_timeout_style"));
      if (sim.idle_timeout_style != "marlin" && sim.idle_timeout_style != "klipper")
        throw error(keys["idle_timeout_style"], key("idle_timeout_style"),
                    fmt::format("'{}' is not marlin or klipper", excerpt(sim.idle_timeout_style)));
    }
    if (keys.contains("program")) {
      sim.program = keys["program"].IsNull() ? "" : string_value(keys["program"], key("program"));
      if (sim.program.find('/') != std::string::npos) sim.program = resolve(sim.program);
    }
  }
};

}  // namespace

DaemonConfig DaemonConfig::parse(const std::string& yaml_text, const std::string& source_name) {
  // Relative paths in the text are relative to source_name's directory (the working directory
  // when source_name is not a path).
  const fs::path base =
      source_name.empty() ? fs::current_path() : fs::absolute(fs::path(source_name)).parent_path();
  return Parser(source_name.empty() ? "<config>" : source_name, base).parse(yaml_text);
}

DaemonConfig DaemonConfig::load(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        fmt::format("{}: cannot read the file: {}", path.string(), std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the file", path.string()));
  DaemonConfig config = parse(text.str(), path.string());
  config.source = path;
  return config;
}

const PrinterConfig* DaemonConfig::printer(const std::string& name) const {
  for (const auto& item : printers)
    if (item.name == name) return &item;
  return nullptr;
}

}  // namespace zipfab::daemon
