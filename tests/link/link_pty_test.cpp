// Link over a real pseudo terminal: lines, timeouts, wake, raw 8N1 with HUPCL off, disconnects.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "printer/link.hpp"
#include "printer/port_lister.hpp"
#include "printer/serial_link.hpp"

namespace zipfab::test {
namespace {

using namespace std::chrono_literals;

struct Pty {
  int master = -1;
  int slave = -1;
  std::string path;
  Pty() {
    char name[256] = {};
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty");
    path = name;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  void send(const std::string& text) const {
    ASSERT_EQ(::write(master, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  std::string receive(std::size_t count) const {
    std::string out;
    while (out.size() < count) {
      char buffer[256];
      ssize_t n = ::read(master, buffer, std::min(sizeof buffer, count - out.size()));
      if (n <= 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }
};

TEST(LinkPty, ReadsLinesWithoutTheirEndsAndSplitsChunks) {
  Pty pty;
  auto link = printer::Link::open(pty.path, 115200);
  EXPECT_NE(link->description().find("tty"), std::string::npos);
  pty.send("ok\r\nok N5 P15 B3\nT:21");
  EXPECT_EQ(link->read_line(1s), "ok");
  EXPECT_EQ(link->read_line(1s), "ok N5 P15 B3");
  EXPECT_EQ(link->read_line(50ms), std::nullopt);  // half a line is not a line
  pty.send("0.00 /0.00\n\n");
  EXPECT_EQ(link->read_line(1s), "T:210.00 /0.00");
  EXPECT_EQ(link->read_line(1s), "");
  EXPECT_EQ(link->bytes_read(), 33u);
}

TEST(LinkPty, WritesReachTheOtherEnd) {
  Pty pty;
  auto link = printer::Link::open(pty.path, 250000);
  link->write("N1 G28*18\n");
  EXPECT_EQ(pty.receive(10), "N1 G28*18\n");
  EXPECT_EQ(link->bytes_written(), 10u);
}

TEST(LinkPty, WakeEndsAWaitingRead) {
  Pty pty;
  auto link = printer::Link::open(pty.path, 115200);
  std::thread waker([&] {
    std::this_thread::sleep_for(50ms);
    link->wake();
  });
  // Without wake() this would wait 60 s; the assertion is on the value, not the time.
  EXPECT_EQ(link->read_line(60s), std::nullopt);
  waker.join();
  pty.send("ok\n");
  EXPECT_EQ(link->read_line(1s), "ok");
}

TEST(LinkPty, ConfiguresRaw8N1WithoutHangupOnClose) {
  Pty pty;
  {
    // Start from the opposite of what we want.
    termios tio{};
    ASSERT_EQ(tcgetattr(pty.slave, &tio), 0);
    tio.c_cflag |= HUPCL | PARENB | CSTOPB;
    tio.c_lflag |= ICANON | ECHO;
    ASSERT_EQ(tcsetattr(pty.slave, TCSANOW, &tio), 0);
  }
  auto link = printer::Link::open(pty.path, 115200);
  termios tio{};
  ASSERT_EQ(tcgetattr(pty.slave, &tio), 0);
  EXPECT_EQ(tio.c_cflag & HUPCL, 0u);
  EXPECT_EQ(tio.c_cflag & PARENB, 0u);
  EXPECT_EQ(tio.c_cflag & CSTOPB, 0u);
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0u);
  EXPECT_EQ(tio.c_cflag & CRTSCTS, 0u);
  EXPECT_EQ(cfgetospeed(&tio), static_cast<speed_t>(B115200));
}

TEST(LinkPty, ClosedOtherEndThrowsLinkClosedAfterBufferedLines) {
  auto pty = std::make_unique<Pty>();
  auto link = printer::Link::open(pty->path, 115200);
  pty->send("start\nok\n");
  EXPECT_EQ(link->read_line(1s), "start");
  ::close(pty->slave);
  pty->slave = -1;
  ::close(pty->master);
  pty->master = -1;
  EXPECT_EQ(link->read_line(1s), "ok");  // what arrived before is still delivered
  EXPECT_THROW(link->read_line(1s), printer::LinkClosed);
  EXPECT_THROW(link->write("M105\n"), printer::LinkClosed);
}

TEST(LinkPty, HungUpWithoutReadingOnceTheOtherEndCloses) {
  auto pty = std::make_unique<Pty>();
  auto link = printer::Link::open(pty->path, 115200);
  EXPECT_FALSE(link->hung_up());
  pty->send("T:200.0 /200.0 B:60.0 /60.0\n");  // unread output is not a hangup
  EXPECT_FALSE(link->hung_up());
  ::close(pty->master);
  pty->master = -1;
  EXPECT_TRUE(link->hung_up());
}

TEST(LinkOpen, MissingPathNamesThePath) {
  try {
    printer::Link::open("/dev/zipfab-no-such-port", 115200);
    FAIL() << "opened a missing port";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/dev/zipfab-no-such-port"), std::string::npos);
  }
}

TEST(LinkOpen, LibserialportDoesNotKnowPseudoTerminals) {
  Pty pty;
  EXPECT_FALSE(printer::SerialLink::knows(pty.path));
  // ... so automatic opening takes the termios path and works.
  auto link = printer::Link::open(pty.path, 115200, printer::LinkKind::automatic);
  pty.send("ok\n");
  EXPECT_EQ(link->read_line(1s), "ok");
}

TEST(PortLister, FormatsUsbIdentity) {
  printer::PortInfo usb;
  usb.path = "/dev/ttyACM0";
  usb.transport = "usb";
  usb.usb_vendor_id = 0x2c99;
  usb.usb_product_id = 0x0002;
  usb.manufacturer = "Prusa Research";
  usb.product = "Original Prusa i3 MK3";
  usb.serial_number = "CZPX1234";
  printer::PortInfo native;
  native.path = "/dev/ttyS0";
  native.transport = "native";
  native.description = "ttyS0";
  EXPECT_EQ(printer::PortLister::format({usb, native}),
            "PATH                 TRANSPORT  VID:PID   PRODUCT                      SERIAL\n"
            "/dev/ttyACM0         usb        2c99:0002 Prusa Research Original Prusa i3 MK3 "
            "CZPX1234\n"
            "/dev/ttyS0           native     -         ttyS0                        -\n");
  EXPECT_EQ(printer::PortLister::format({}), "no serial ports found\n");
}

}  // namespace
}  // namespace zipfab::test
