// Fuzz target: G-code from other slicers read by GcodeReader (line by line, as zipfab embed,
// gcode-stats and the daemon's G-code jobs read it) and classified by SourceSlicer.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "printer/source_slicer.hpp"
#include "profiles/input_error.hpp"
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
  SlicerDetector detector;
  for (const auto& line : lines) detector.add_line(line);
  (void)detector.result().description();
  return 0;
}
