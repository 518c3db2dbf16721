// Fuzz target: a printer, material or mesh profile (YAML) layered onto the defaults, then read
// by the consumers that turn settings into options (the streamer, the pause, the embedder).
#include <cstddef>
#include <cstdint>

#include "core/input_error.hpp"
#include "printer/firmware_pause.hpp"
#include "printer/mesh_embedder.hpp"
#include "printer/streamer.hpp"
#include "profiles/profile_loader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab;
  if (size < 1) return 0;
  static constexpr profiles::SettingGroup kGroups[] = {
      profiles::SettingGroup::printer, profiles::SettingGroup::material,
      profiles::SettingGroup::mesh, profiles::SettingGroup::slicing};
  const auto group = kGroups[data[0] & 3];
  const fuzz::MemoryFile file(fuzz::as_text(data + 1, size - 1), "profile.yaml");
  try {
    auto settings = profiles::Settings::defaults();
    profiles::ProfileLoader::apply_file(settings, file.path(), group);
    (void)printer::StreamerOptions::from_settings(settings);
    (void)printer::FirmwarePauseOptions::from_settings(settings);
    (void)printer::EmbedOptions::from_settings(settings);
  } catch (const InputError&) {
    // Refused, naming the file, line and key.
  }
  return 0;
}
