// excerpt: a bounded copy of text that an error message echoes (a key, a value, a method name).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace zipfab {

// `text` itself when it has at most `max_bytes` bytes; otherwise its first `max_bytes` bytes (cut
// before a UTF-8 sequence, never inside one) and "... (N bytes)". Control characters become
// "?", so that an echoed value cannot break a log line or a terminal.
std::string excerpt(std::string_view text, std::size_t max_bytes = 80);

}  // namespace zipfab
