// zipfab: the operator's command line (tools/zipfab/).
#include "tools/zipfab/zipfab_program.hpp"

int main(int argc, char** argv) {
  return zipfab::cli::zipfab_program(argc, argv);
}
