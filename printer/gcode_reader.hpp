// GcodeReader: parses any slicer's G-code line by line into moves with layer, feature and region.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "core/input_error.hpp"

namespace zipfab::printer {

// A G-code line the reader cannot make sense of (a bad number in a move); names the line.
class GcodeError : public InputError {
 public:
  GcodeError(const std::string& message, std::size_t line) : InputError(message), line_(line) {}
  std::size_t line() const { return line_; }

 private:
  std::size_t line_;
};

struct GcodePoint {
  double x = 0, y = 0, z = 0;
};

enum class MoveKind {
  travel,        // no extrusion (includes Z-only moves)
  extrusion,     // E > 0 with XY motion
  retraction,    // E < 0 without XY motion, or G10
  unretraction,  // E > 0 without XY motion, or G11
  wipe,          // E < 0 with XY motion (a retraction while moving)
};
std::string_view to_string(MoveKind kind);

struct GcodeMove {
  std::size_t line = 0;  // 1-based
  GcodePoint from, to;   // logical coordinates, mm
  double delta_e = 0;    // mm of filament (G10/G11: 0)
  double length = 0;     // path length in XYZ; arcs: arc length
  double feed_mm_min = 0;
  int layer = -1;            // -1 before the first layer comment
  std::string_view feature;  // text after ";TYPE:" ("outer_wall", "WALL-OUTER", ...); "" before
  std::string_view region;   // text after ";REGION:"; "" before
  MoveKind kind = MoveKind::travel;
  bool arc = false;                  // G2/G3
  bool firmware_retraction = false;  // G10/G11

  double length_xy() const;
};

// One parsed command word and its numeric parameters: the one G-code tokenizer (GcodeReader,
// the streamer's modes and temperatures, the Cap:ARCS fallback all read commands with it).
struct GcodeCommand {
  // One line as a host or firmware takes it: the comment, a line number ("N12") and a checksum
  // ("*71") dropped; name upper-cased without leading zeros ("g01" -> "G1"); a letter without a
  // number ("G28 X") counts as 0. Never throws: a move's malformed number is skipped and
  // malformed() says so (GcodeReader refuses it). A line without a command (a comment, an '@'
  // host line) has the name "".
  static GcodeCommand parse(std::string_view line);
  bool malformed() const { return malformed_; }

  std::string name;  // upper case, leading zeros dropped: "G1", "M104", "G29.1", "SET_IDLE_TIMEOUT"
  std::string rest;  // the text after the name (message of M117, Klipper parameters)

  bool has(char letter) const { return (mask_ >> index(letter)) & 1U; }          // bare letters too
  bool has_value(char letter) const { return (valued_ >> index(letter)) & 1U; }  // seenval
  double get(char letter, double fallback = 0) const {
    return has(letter) ? values_[index(letter)] : fallback;
  }
  void set(char letter, double value) {
    values_[index(letter)] = value;
    mask_ |= 1U << index(letter);
    valued_ |= 1U << index(letter);
  }
  void set_flag(char letter) {  // a letter without a number: has() and 0, not has_value()
    values_[index(letter)] = 0;
    mask_ |= 1U << index(letter);
  }
  void clear() {
    name.clear();
    rest.clear();
    mask_ = valued_ = 0;
    malformed_ = false;
  }
  bool axes_given() const;  // any of X Y Z E

 private:
  static int index(char letter) { return (letter | 0x20) - 'a'; }
  std::array<double, 26> values_{};
  std::uint32_t mask_ = 0, valued_ = 0;
  bool malformed_ = false;
};

// A host-only line (starts with '@', never sent to the printer).
struct GcodeHostLine {
  std::size_t line = 0;
  std::string text;  // without the '@': "pause mesh layer=2 z=0.900"
  int layer = -1;
};

// Understands: G0/G1, G2/G3 (I J or R; the move is counted with its arc length), G4 dwell, G10/G11
// firmware retraction (G10 without P or L), G20/G21, G28, G90/G91, G92 (any axes; none = all
// zero), M82/M83 (E is relative when M83 or G91 is in force, as in Printrun's gcoder), line
// numbers and checksums ("N12 G1 X5*71"), comments: ";LAYER:<n>" (ours and Cura's),
// ";LAYER_CHANGE" (PrusaSlicer: next layer), ";Z:<z>", ";HEIGHT:<h>", ";TYPE:<name>",
// ";REGION:<name>", and '@' host lines.
class GcodeReader {
 public:
  // Reads the next line. Returns the move it made, or nullptr; the move and the views in it are
  // valid until the next call. Throws GcodeError for a move with a malformed number.
  const GcodeMove* read_line(std::string_view line);

  // Reads a whole stream, calling on_move for every move.
  template <class OnMove>
  void read(std::istream& in, OnMove&& on_move) {
    std::string line;
    while (std::getline(in, line))
      if (const GcodeMove* move = read_line(line)) on_move(*move);
  }

  // State after the last line.
  std::size_t line_number() const { return line_number_; }
  const GcodeCommand& command() const { return command_; }  // of the last line; name "" if none
  const std::string& comment() const { return comment_; }   // of the last line, after ';'
  bool layer_started() const { return layer_started_; }     // the last line began a layer
  int layer() const { return layer_; }
  bool layer_z_known() const { return layer_z_known_; }
  double layer_z() const { return layer_z_; }            // from ";Z:"
  double layer_height() const { return layer_height_; }  // from ";HEIGHT:", 0 if none
  const std::string& feature() const { return feature_; }
  const std::string& region() const { return region_; }
  GcodePoint position() const { return position_; }
  double e() const { return e_; }
  double feed_mm_min() const { return feed_mm_min_; }
  bool relative_xyz() const { return relative_xyz_; }
  bool relative_e() const { return relative_xyz_ || relative_e_; }
  bool firmware_retracted() const { return firmware_retracted_; }
  double dwell_s() const { return dwell_s_; }  // of the last line (G4)
  const std::vector<GcodeHostLine>& host_lines() const { return host_lines_; }
  std::size_t command_count() const { return command_count_; }

 private:
  void parse_comment(std::string_view comment);
  void parse_command(std::string_view text);
  const GcodeMove* execute();
  const GcodeMove* linear_move(bool arc, bool clockwise);

  std::size_t line_number_ = 0;
  std::size_t command_count_ = 0;
  GcodeCommand command_;
  std::string comment_;
  bool layer_started_ = false;
  int layer_ = -1;
  bool layer_z_known_ = false;
  double layer_z_ = 0;
  double layer_height_ = 0;
  std::string feature_, region_;
  GcodePoint position_;
  double e_ = 0;
  double feed_mm_min_ = 0;
  double unit_ = 1;  // 25.4 after G20
  bool relative_xyz_ = false, relative_e_ = false;
  bool firmware_retracted_ = false;
  double dwell_s_ = 0;
  std::vector<GcodeHostLine> host_lines_;
  GcodeMove move_;
};

}  // namespace zipfab::printer
