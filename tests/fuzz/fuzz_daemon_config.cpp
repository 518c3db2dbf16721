// Fuzz target: zipfabd.yaml, as DaemonConfig reads it at start and for --check-config.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/input_error.hpp"
#include "daemon/daemon_config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)zipfab::daemon::DaemonConfig::parse(std::string(zipfab::fuzz::as_text(data, size)),
                                              "zipfabd.yaml");
  } catch (const zipfab::InputError&) {
    // Refused, naming the file, line and key.
  }
  return 0;
}
