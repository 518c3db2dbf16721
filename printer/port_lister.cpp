#include "printer/port_lister.hpp"

#include <fmt/format.h>
#include <libserialport.h>

#include <algorithm>
#include <stdexcept>

namespace zipfab::printer {

namespace {

std::string text(const char* value) {
  return value ? value : "";
}

std::string transport_name(sp_transport transport) {
  switch (transport) {
    case SP_TRANSPORT_USB:
      return "usb";
    case SP_TRANSPORT_BLUETOOTH:
      return "bluetooth";
    case SP_TRANSPORT_NATIVE:
      return "native";
  }
  return "unknown";
}

}  // namespace

std::vector<PortInfo> PortLister::list() {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    char* message = sp_last_error_message();
    std::string reason = message ? message : "unknown error";
    sp_free_error_message(message);
    throw std::runtime_error("cannot list serial ports: " + reason);
  }
  std::vector<PortInfo> result;
  for (sp_port** it = ports; *it; ++it) {
    PortInfo info;
    info.path = text(sp_get_port_name(*it));
    info.description = text(sp_get_port_description(*it));
    sp_transport transport = sp_get_port_transport(*it);
    info.transport = transport_name(transport);
    if (transport == SP_TRANSPORT_USB) {
      int vid = 0, pid = 0;
      if (sp_get_port_usb_vid_pid(*it, &vid, &pid) == SP_OK) {
        info.usb_vendor_id = vid;
        info.usb_product_id = pid;
      }
      info.manufacturer = text(sp_get_port_usb_manufacturer(*it));
      info.product = text(sp_get_port_usb_product(*it));
      info.serial_number = text(sp_get_port_usb_serial(*it));
    }
    result.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  std::sort(result.begin(), result.end(),
            [](const PortInfo& a, const PortInfo& b) { return a.path < b.path; });
  return result;
}

std::string PortLister::format(const std::vector<PortInfo>& ports) {
  if (ports.empty()) return "no serial ports found\n";
  std::string out = fmt::format("{:<20} {:<10} {:<9} {:<28} {}\n", "PATH", "TRANSPORT", "VID:PID",
                                "PRODUCT", "SERIAL");
  for (const auto& port : ports) {
    std::string ids = port.usb_vendor_id ? fmt::format("{:04x}:{:04x}", *port.usb_vendor_id,
                                                       port.usb_product_id.value_or(0))
                                         : "-";
    std::string product = !port.product.empty() ? port.product : port.description;
    if (!port.manufacturer.empty() && !port.product.empty()) {
      product = port.manufacturer + " " + port.product;
    }
    out += fmt::format("{:<20} {:<10} {:<9} {:<28} {}\n", port.path, port.transport, ids,
                       product.empty() ? "-" : product,
                       port.serial_number.empty() ? "-" : port.serial_number);
  }
  return out;
}

}  // namespace zipfab::printer
