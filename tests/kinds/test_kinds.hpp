// The design kinds only the tests know, added to the installed registry by the test programs.
#pragma once

namespace zipfab::test {

// Call once at a program's start, before DesignKindRegistry::installed() is read by others.
void add_test_design_kinds();

}  // namespace zipfab::test
