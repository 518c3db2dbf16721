#include "printer/serial_link.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <libserialport.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace zipfab::printer {

namespace {

struct PortDeleter {
  void operator()(sp_port* port) const {
    sp_close(port);
    sp_free_port(port);
  }
};
struct ConfigDeleter {
  void operator()(sp_port_config* config) const { sp_free_config(config); }
};

std::string last_error() {
  char* message = sp_last_error_message();
  std::string text = message ? message : "unknown error";
  sp_free_error_message(message);
  return text;
}

void check(sp_return result, const std::string& path, const char* what) {
  if (result != SP_OK) {
    throw std::runtime_error(fmt::format("{}: cannot {} ({})", path, what, last_error()));
  }
}

}  // namespace

bool SerialLink::knows(const std::string& path) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) return false;
  sp_free_port(port);
  return true;
}

int SerialLink::open_fd(const std::string& path, int baud) {
  sp_port* raw = nullptr;
  check(sp_get_port_by_name(path.c_str(), &raw), path, "find the port");
  std::unique_ptr<sp_port, PortDeleter> port(raw);
  check(sp_open(port.get(), SP_MODE_READ_WRITE), path, "open the port");

  // A fresh config leaves every field "unchanged": only what we set is applied, so DTR and
  // RTS stay as they are (toggling DTR resets most Arduino-based boards).
  sp_port_config* raw_config = nullptr;
  check(sp_new_config(&raw_config), path, "allocate a port configuration");
  std::unique_ptr<sp_port_config, ConfigDeleter> config(raw_config);
  check(sp_set_config_baudrate(config.get(), baud), path, "set the baud rate");
  check(sp_set_config_bits(config.get(), 8), path, "set 8 data bits");
  check(sp_set_config_parity(config.get(), SP_PARITY_NONE), path, "set no parity");
  check(sp_set_config_stopbits(config.get(), 1), path, "set 1 stop bit");
  check(sp_set_config_xon_xoff(config.get(), SP_XONXOFF_DISABLED), path, "disable XON/XOFF");
  check(sp_set_config_cts(config.get(), SP_CTS_IGNORE), path, "ignore CTS");
  check(sp_set_config_dsr(config.get(), SP_DSR_IGNORE), path, "ignore DSR");
  check(sp_set_config(port.get(), config.get()), path, "configure the port");

  int fd = -1;
  check(sp_get_port_handle(port.get(), &fd), path, "get the port handle");
  // HUPCL off: closing the port must not drop DTR, or the next open resets the printer.
  termios tio{};
  if (tcgetattr(fd, &tio) == 0) {
    tio.c_cflag &= ~static_cast<tcflag_t>(HUPCL);
    tio.c_cflag |= CLOCAL;
    tcsetattr(fd, TCSANOW, &tio);
  }
  // The link owns a duplicate; libserialport's own descriptor is closed with `port`.
  int owned = fcntl(fd, F_DUPFD_CLOEXEC, 0);
  if (owned < 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot duplicate the handle ({})", path, std::strerror(errno)));
  }
  return owned;
}

}  // namespace zipfab::printer
