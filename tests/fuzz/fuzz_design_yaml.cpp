// Fuzz target: a design file (YAML) parsed and validated, as `zipfab design`, `zipfab submit`
// and zipfabd's preparer read it: the common header, then the kind's body.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/input_error.hpp"
#include "geometry/design_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    // Parsing validates the body too (DesignBody::validate).
    zipfab::geometry::DesignFile::parse(std::string(zipfab::fuzz::as_text(data, size)), "d.yaml");
  } catch (const zipfab::InputError&) {
    // Refused, naming the file, line and key.
  }
  return 0;
}
