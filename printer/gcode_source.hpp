// GcodeSource: reads a G-code file from disk one command at a time, in constant memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "printer/line_protocol.hpp"

namespace zipfab::printer {

// One line that does something: a command to send or a host command ("@...") to execute.
struct SourceCommand {
  std::uint64_t file_line = 0;  // 1-based line in the file
  int layer = -1;               // last ";LAYER:<n>" seen before it; -1 before the first
  LineKind kind = LineKind::command;
  std::string text;              // stripped: "G1 X5 Y3" or "@pause mesh layer=3 z=0.9"
  std::uint64_t end_offset = 0;  // file bytes up to and including this line
};

// A host command line, "@name word key=value ...".
struct HostCommand {
  std::string name;                              // "pause"
  std::string word;                              // first bare word: "mesh" (may be empty)
  std::map<std::string, std::string> arguments;  // key=value pairs
  // Parses the text of a host line (with its '@'). Throws InputError naming `where`.
  static HostCommand parse(std::string_view text, const std::string& where);
};

// What a full pass over the file found.
struct GcodeScan {
  std::uint64_t bytes = 0;
  std::uint64_t file_lines = 0;
  std::uint64_t commands = 0;       // lines that are sent
  std::uint64_t host_commands = 0;  // "@" lines
  std::uint64_t mesh_pauses = 0;
  int layers = 0;  // highest ";LAYER:<n>" + 1
};

class GcodeSource {
 public:
  // Throws InputError when the file cannot be opened.
  explicit GcodeSource(const std::filesystem::path& path);

  // The next command or host line (blank and comment-only lines are skipped); nullopt at the end.
  std::optional<SourceCommand> next();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t size_bytes() const { return size_; }

  // Reads the whole file once, in constant memory: counts commands and layers, checks that every
  // command fits the firmware's line limit when framed (an error naming the file and line:
  // before streaming starts, never in the middle of a print) and that every host line is one
  // the streamer knows. `number_bound` bounds the line numbers the streamer will use beyond
  // the file line itself (host sequences, handshake).
  static GcodeScan scan(const std::filesystem::path& path, const LineProtocol& protocol,
                        std::int64_t number_bound = 100000);

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;
  std::uint64_t line_ = 0;
  int layer_ = -1;
  std::string raw_;
};

}  // namespace zipfab::printer
