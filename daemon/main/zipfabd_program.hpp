// zipfabd_program: the whole zipfabd as a function, so that a program with more design kinds
// registered (the tests' zipfabd-test-kinds) runs the same daemon.
#pragma once

namespace zipfab::daemon {

// Parses the arguments and runs the daemon (or --check-config); returns the exit code.
int zipfabd_program(int argc, char** argv);

}  // namespace zipfab::daemon
