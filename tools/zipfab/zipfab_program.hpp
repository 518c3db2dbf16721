// zipfab_program: the whole `zipfab` command line as a function, so that a program with more
// design kinds registered (the tests' zipfab-test-kinds) runs the same CLI.
#pragma once

namespace zipfab::cli {

// Parses the arguments, runs the subcommand and returns the process's exit code.
int zipfab_program(int argc, char** argv);

}  // namespace zipfab::cli
