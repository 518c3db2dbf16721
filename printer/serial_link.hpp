// SerialLink: opens and configures a serial port through libserialport and hands out its
// descriptor.
#pragma once

#include <string>

namespace zipfab::printer {

class SerialLink {
 public:
  // True when libserialport knows `path` (it cannot open pseudo terminals).
  static bool knows(const std::string& path);

  // Opens `path` read-write, 8N1, `baud`, no flow control, DTR and RTS left as they are,
  // HUPCL off; returns a descriptor the caller owns. Throws std::runtime_error on failure.
  static int open_fd(const std::string& path, int baud);
};

}  // namespace zipfab::printer
