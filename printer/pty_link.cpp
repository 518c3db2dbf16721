#include "printer/pty_link.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace zipfab::printer {

namespace {

speed_t speed_for(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    default:
      return B0;  // not a standard termios rate: leave the speed as it is
  }
}

}  // namespace

void PtyLink::configure(int fd, int baud, const std::string& path) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    throw std::runtime_error(fmt::format("{}: not a terminal ({})", path, std::strerror(errno)));
  }
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS | HUPCL);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (speed_t speed = speed_for(baud); speed != B0) {
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
  }
  // DTR is not touched: termios has no say in it, and TIOCMSET is never called.
  if (tcsetattr(fd, TCSANOW, &tio) != 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot configure the terminal ({})", path, std::strerror(errno)));
  }
}

int PtyLink::open_fd(const std::string& path, int baud) {
  int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error(fmt::format("{}: cannot open ({})", path, std::strerror(errno)));
  try {
    configure(fd, baud, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return fd;
}

}  // namespace zipfab::printer
