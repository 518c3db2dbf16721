// MarlinArc: how Marlin 2.1 cuts a G2/G3 arc into the straight segments it plans (plan_arc in
// G2_G3.cpp, with its defaults), for the simulated printer, for a host that has to send an arc
// to a firmware without arcs, and for the tests that check an arc against the path it replaced.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace zipfab::printer {

class MotionModes;
struct GcodeCommand;

struct ArcAxes {
  double x = 0, y = 0, z = 0, e = 0;
};

struct MarlinArcOptions {
  double max_segment_mm = 1.0;   // MAX_ARC_SEGMENT_MM
  int min_circle_segments = 72;  // MIN_CIRCLE_SEGMENTS
};

// One G2/G3 in absolute terms: where it starts and ends, and the centre's offset from the start.
struct MarlinArc {
  ArcAxes start, target;
  double i = 0, j = 0;  // centre - start (I J, or computed from R as Marlin does)
  bool clockwise = false;

  // The centre offset Marlin takes for the R form: the midpoint of the chord when |R| is shorter
  // than half of it; R < 0 asks for the long way round. nullopt when start and end coincide.
  static std::optional<MarlinArc> from_radius(const ArcAxes& start, const ArcAxes& target, double r,
                                              bool clockwise);

  // The arc a G2 (clockwise) or G3 names by its centre words, from any reader of them (`has`,
  // `get`): I J (a missing one is 0), else a non-zero R. nullopt without a centre. The one
  // place the host, the estimate and the simulated firmware take an arc from its words.
  template <class Words>
  static std::optional<MarlinArc> from_words(const ArcAxes& start, const ArcAxes& target,
                                             bool clockwise, const Words& words) {
    if (words.has('I') || words.has('J'))
      return MarlinArc{start, target, words.get('I'), words.get('J'), clockwise};
    if (words.has('R') && words.get('R') != 0)
      return from_radius(start, target, words.get('R'), clockwise);
    return std::nullopt;
  }

  // Marlin counts segments in 16 bits: a longer arc is refused rather than wrapped.
  static constexpr double max_segments = 65535;
  bool fits_firmware() const { return segment_count() <= max_segments; }

  // The arc of a G2/G3 command from the position the commands before it lead to. nullopt (and
  // `error` says why) when it is not an arc, has no centre (I J, or R with a distinct end), has
  // a number that is not finite, needs more than max_segments, or starts where the position is
  // not known.
  static std::optional<MarlinArc> from_command(std::string_view command, const MotionModes& modes,
                                               std::string& error);
  static std::optional<MarlinArc> from_command(const GcodeCommand& command, std::string_view text,
                                               const MotionModes& modes, std::string& error);

  double radius() const;
  double sweep_rad() const;  // > 0; a whole turn when the end is the start
  // The number of segments Marlin cuts the arc into (0: shorter than it plans; may exceed
  // max_segments, or be infinite for numbers out of range).
  double segment_count(const MarlinArcOptions& options = {}) const;
  // The end of every segment Marlin plans, the last one `target`; empty for an arc shorter than
  // 0.001 mm, which Marlin skips (the position is then not moved either). Z and E are spread
  // evenly over the segments. Marlin's small-angle rotation with a correction every 25
  // segments is replaced by exact sines (they differ by under a micrometre).
  std::vector<ArcAxes> segments(const MarlinArcOptions& options = {}) const;
};

// For a firmware without arcs: the G1 lines that do what a G2/G3 command would, from the
// position the commands sent so far lead to. nullopt (and `error` says why) when the command
// is not an arc or the position is not known. Relative modes (G91, M83) are kept.
std::optional<std::vector<std::string>> arc_as_lines(std::string_view command,
                                                     const MotionModes& modes, std::string& error);

}  // namespace zipfab::printer
