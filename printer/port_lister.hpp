// PortLister: lists the machine's serial ports with their USB identity (libserialport).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace zipfab::printer {

struct PortInfo {
  std::string path;         // "/dev/ttyACM0"
  std::string transport;    // "usb", "native", "bluetooth"
  std::string description;  // libserialport's one-line description
  std::optional<int> usb_vendor_id;
  std::optional<int> usb_product_id;
  std::string manufacturer;
  std::string product;
  std::string serial_number;
};

class PortLister {
 public:
  // Every port libserialport finds, sorted by path. Throws std::runtime_error if listing fails.
  static std::vector<PortInfo> list();
  // One line per port: path, vid:pid, product, serial number.
  static std::string format(const std::vector<PortInfo>& ports);
};

}  // namespace zipfab::printer
