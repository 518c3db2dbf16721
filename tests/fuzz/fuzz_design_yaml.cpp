// Fuzz target: a design file (YAML) parsed and validated, as `zipfab design`, `zipfab submit`
// and zipfabd's preparer read it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "geometry/design.hpp"
#include "profiles/input_error.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    auto design =
        zipfab::geometry::Design::parse(std::string(zipfab::fuzz::as_text(data, size)), "d.yaml");
    design.validate();
  } catch (const zipfab::InputError&) {
    // Refused, naming the file, line and key.
  }
  return 0;
}
