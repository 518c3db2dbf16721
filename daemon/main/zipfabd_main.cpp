// zipfabd: the zipfab print host daemon (daemon/main/zipfabd_program.cpp).
#include "daemon/main/zipfabd_program.hpp"

int main(int argc, char** argv) {
  return zipfab::daemon::zipfabd_program(argc, argv);
}
