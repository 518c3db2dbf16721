// `zipfab ports`: lists serial ports with their USB vendor/product id, product and serial number.
#include <iostream>

#include "printer/port_lister.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

void add_ports_command(CLI::App& app, CommandBody& body) {
  auto* command = app.add_subcommand(
      "ports", "List serial ports: path, USB vendor:product id, product name, serial number");
  command->callback([&body] {
    body = [] {
      std::cout << printer::PortLister::format(printer::PortLister::list());
      return exit_ok;
    };
  });
}

}  // namespace zipfab::cli
