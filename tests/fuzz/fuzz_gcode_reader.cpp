// Fuzz target: G-code from other slicers read by GcodeReader (line by line, as zipfab embed,
// gcode-stats and the daemon's G-code jobs read it) and classified by SourceSlicer; every arc
// cut into G1 lines as the streamer does for a firmware without arcs.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "core/input_error.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/marlin_arc.hpp"
#include "printer/source_slicer.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab::printer;
  const auto text = zipfab::fuzz::as_text(data, size);
  const auto lines = zipfab::fuzz::lines_of(text);
  try {
    GcodeReader reader;
    for (const auto& line : lines) (void)reader.read_line(line);
  } catch (const zipfab::InputError&) {
    // A malformed number: the one documented refusal.
  }
  try {
    std::istringstream in{std::string(text)};
    (void)compute_gcode_stats(in);
  } catch (const zipfab::InputError&) {
  }
  MotionModes modes;
  for (const auto& line : lines) {
    std::string error;
    if (line.size() < 64 && (line.starts_with("G2") || line.starts_with("G3")))
      (void)arc_as_lines(line, modes, error);
    modes.note_command(line);
  }
  SlicerDetector detector;
  for (const auto& line : lines) detector.add_line(line);
  (void)detector.result().description();
  return 0;
}
