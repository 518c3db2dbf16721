#include "core/excerpt.hpp"

namespace zipfab {

std::string excerpt(std::string_view text, std::size_t max_bytes) {
  const bool cut = text.size() > max_bytes;
  std::size_t keep = cut ? max_bytes : text.size();
  // Back up over UTF-8 continuation bytes (10xxxxxx) so the lead byte goes with its sequence.
  if (cut) {
    while (keep > 0 && (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) --keep;
  }
  std::string out;
  out.reserve(keep + 24);
  for (std::size_t i = 0; i < keep; ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    out += (byte < 0x20 || byte == 0x7F) ? '?' : static_cast<char>(byte);
  }
  if (cut) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace zipfab
