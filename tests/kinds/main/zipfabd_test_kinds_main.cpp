// zipfabd-test-kinds: zipfabd with the tests' design kinds added.
#include "daemon/main/zipfabd_program.hpp"
#include "tests/kinds/test_kinds.hpp"

int main(int argc, char** argv) {
  zipfab::test::add_test_design_kinds();
  return zipfab::daemon::zipfabd_program(argc, argv);
}
