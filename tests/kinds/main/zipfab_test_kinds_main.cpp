// zipfab-test-kinds: the zipfab CLI with the tests' design kinds added.
#include "tests/kinds/test_kinds.hpp"
#include "tools/zipfab/zipfab_program.hpp"

int main(int argc, char** argv) {
  zipfab::test::add_test_design_kinds();
  return zipfab::cli::zipfab_program(argc, argv);
}
