// Sha256: the SHA-256 digest (FIPS 180-4) of a print's input, for the manifest's input_sha256.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace zipfab::printer {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  void update(std::string_view data) { update(data.data(), data.size()); }
  // The digest; the object must not be updated afterwards.
  std::array<std::uint8_t, 32> finish();
  std::string finish_hex();  // 64 lower-case hex digits

  static std::string hex(std::string_view data);
  // Reads the file in chunks; throws InputError if it cannot be read.
  static std::string file_hex(const std::filesystem::path& path);

 private:
  void block(const std::uint8_t* data);

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

}  // namespace zipfab::printer
