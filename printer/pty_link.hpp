// PtyLink: opens a pseudo terminal or other tty with plain termios (raw, 8N1, HUPCL off).
#pragma once

#include <string>

namespace zipfab::printer {

class PtyLink {
 public:
  // Opens `path` read-write without making it the controlling terminal, raw mode, 8N1,
  // `baud` (ignored by ptys), no flow control, HUPCL off. Returns a descriptor the caller
  // owns. Throws std::runtime_error naming the path on failure.
  static int open_fd(const std::string& path, int baud);

  // Applies the same settings to an open tty descriptor.
  static void configure(int fd, int baud, const std::string& path);
};

}  // namespace zipfab::printer
