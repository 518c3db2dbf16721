// Fuzz target: another slicer's G-code through MeshEmbedder (zipfab embed), with the layer
// choice, the gap and the pause mode taken from the input's first bytes.
#include <cstddef>
#include <cstdint>

#include "core/input_error.hpp"
#include "printer/mesh_embedder.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab::printer;
  if (size < 2) return 0;
  EmbedOptions options;
  const std::uint8_t choice = data[0];
  if (choice & 1) {
    options.after_layer = data[1] % 8;
  } else {
    options.at_z = 0.1 * data[1];
  }
  options.insert_gap = (choice & 2) != 0;
  options.flavour_from_file = (choice & 4) != 0;
  static constexpr PauseMode kModes[] = {PauseMode::host, PauseMode::m0, PauseMode::m600,
                                         PauseMode::m25};
  options.pause.mode = kModes[(choice >> 3) & 3];
  const auto lines = zipfab::fuzz::lines_of(zipfab::fuzz::as_text(data + 2, size - 2));
  try {
    const auto result = MeshEmbedder(options).embed(lines);
    (void)result.report.to_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    (void)result.report.text();
  } catch (const zipfab::InputError&) {
    // Refused with a message naming the line: what bad input must get.
  }
  return 0;
}
