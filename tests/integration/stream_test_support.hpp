// SimProcess: runs the built zipfab-sim as a subprocess on a pty, and reads its JSON-lines trace.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace zipfab::test {

inline std::filesystem::path sim_binary() {
  return std::filesystem::path(ZIPFAB_BINARY_DIR) / "tools" / "zipfab-sim";
}

// One trace line of zipfab-sim (see docs/protocol-sim.md).
struct SimTraceFile {
  std::vector<nlohmann::json> commands;
  std::vector<nlohmann::json> events;
  nlohmann::json stats;  // null when the simulator did not finish cleanly

  static SimTraceFile read(const std::filesystem::path& path) {
    SimTraceFile trace;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      auto value = nlohmann::json::parse(line);
      auto type = value.value("type", "");
      if (type == "cmd") trace.commands.push_back(std::move(value));
      if (type == "event") trace.events.push_back(std::move(value));
      if (type == "stats") trace.stats = std::move(value);
    }
    return trace;
  }
};

class SimProcess {
 public:
  // Starts zipfab-sim with `arguments` plus --link and --trace in `dir`.
  SimProcess(const std::filesystem::path& dir, const std::vector<std::string>& arguments)
      : link_(dir / "printer.pty"), trace_(dir / "trace.jsonl") {
    std::filesystem::remove(link_);
    std::vector<std::string> argv = {sim_binary().string(), "--link", link_.string(), "--trace",
                                     trace_.string()};
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      std::vector<char*> raw;
      for (auto& arg : argv) raw.push_back(arg.data());
      raw.push_back(nullptr);
      std::freopen("/dev/null", "w", stdout);
      ::execv(raw[0], raw.data());
      ::_exit(127);
    }
    for (int i = 0; i < 500 && !std::filesystem::exists(link_); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!std::filesystem::exists(link_)) throw std::runtime_error("zipfab-sim did not start");
  }
  ~SimProcess() { stop(); }

  // Stops the simulator (it writes its stats line) and returns the trace.
  SimTraceFile stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
    return SimTraceFile::read(trace_);
  }

  const std::filesystem::path& link() const { return link_; }

 private:
  std::filesystem::path link_;
  std::filesystem::path trace_;
  pid_t pid_ = -1;
};

// A file command in order with the ;LAYER: and ;TYPE: it belongs to.
struct AnnotatedCommand {
  std::string text;
  int layer = -1;
  std::string type;
  std::uint64_t file_line = 0;
};

inline std::vector<AnnotatedCommand> read_file_commands(const std::filesystem::path& path) {
  std::vector<AnnotatedCommand> out;
  std::ifstream in(path);
  std::string raw;
  int layer = -1;
  std::string type;
  std::uint64_t line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (raw.rfind(";LAYER:", 0) == 0) layer = std::stoi(raw.substr(7));
    if (raw.rfind(";TYPE:", 0) == 0) type = raw.substr(6);
    auto text = raw.substr(0, raw.find(';'));
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
      text.pop_back();
    }
    auto start = text.find_first_not_of(" \t");
    if (start == std::string::npos || text[start] == '@') continue;
    out.push_back({text.substr(start), layer, type, line});
  }
  return out;
}

inline bool is_streamer_command(const std::string& command) {
  for (const char* word : {"M110", "M115", "M155", "M105"}) {
    auto size = std::char_traits<char>::length(word);
    if (command.rfind(word, 0) == 0 && (command.size() == size || command[size] == ' ')) {
      return true;
    }
  }
  return false;
}

}  // namespace zipfab::test
