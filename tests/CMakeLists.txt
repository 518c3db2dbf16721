include(GoogleTest)

# Tests see the whole repository (a test of one layer may drive it from above); the libraries
# see theirs through their layer views (the top CMakeLists.txt).
include_directories(${CMAKE_SOURCE_DIR})

# One test program per library; the *.cpp files of each folder (and its kind folders) are its
# tests.
function(zipfab_test_program name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    ZIPFAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ZIPFAB_BINARY_DIR="${CMAKE_BINARY_DIR}"
    ZIPFAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

zipfab_test_program(zipfab_core_tests core zipfab_core)
zipfab_test_program(zipfab_profiles_tests profiles zipfab_profiles)
zipfab_test_program(zipfab_geometry_tests geometry zipfab_geometry)
zipfab_test_program(zipfab_printer_tests printer zipfab_printer)
zipfab_test_program(zipfab_output_tests output zipfab_output)
zipfab_test_program(zipfab_link_tests link zipfab_printer_sim)
# The daemon's library: model, journal, control socket (real sockets, real files).
zipfab_test_program(zipfab_daemon_tests daemon zipfab_daemon)
# End-to-end tests of zipfabd with the CLI and zipfab-sim, as an operator would run them.
zipfab_test_program(zipfab_daemon_e2e_tests daemon_e2e zipfab_daemon)
add_dependencies(zipfab_daemon_e2e_tests zipfabd zipfab zipfab-sim)

# The layering (core < profiles < geometry < printer < output < daemon < tools; CGAL only in
# geometry/cgal/), checked on every source file's includes.
add_test(NAME Layering.IncludesPointOnlyDownwards
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.py ${CMAKE_SOURCE_DIR})
# The build enforces it: a file compiled through geometry's view finds core/ and not daemon/.
set(geometry_view -I${CMAKE_BINARY_DIR}/layers/geometry -std=c++20 -fsyntax-only)
add_test(NAME Layering.GeometryViewSeesTheLayersBelow
         COMMAND ${CMAKE_CXX_COMPILER} ${geometry_view}
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/geometry_includes_core.cpp)
add_test(NAME Layering.GeometryViewRefusesAnUpwardInclude
         COMMAND ${CMAKE_CXX_COMPILER} ${geometry_view}
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/geometry_includes_daemon.cpp)
set_tests_properties(Layering.GeometryViewRefusesAnUpwardInclude PROPERTIES
                     PASS_REGULAR_EXPRESSION "daemon/daemon\\.hpp.*(No such file|not found)")

# The tests' design kinds (tests/kinds/, each a folder and a line in test_kinds.cpp) and the CLI
# and daemon with them registered, zipfab-test-kinds and zipfabd-test-kinds: a kind that only the
# tests know goes through `zipfab design` and zipfabd like any other (tests/kinds_e2e/).
file(GLOB_RECURSE ZIPFAB_TEST_KIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kinds/*.cpp)
list(FILTER ZIPFAB_TEST_KIND_SOURCES EXCLUDE REGEX "/kinds/main/")
add_library(zipfab_test_kinds STATIC ${ZIPFAB_TEST_KIND_SOURCES})
target_link_libraries(zipfab_test_kinds PUBLIC zipfab_geometry)
add_executable(zipfab-test-kinds kinds/main/zipfab_test_kinds_main.cpp)
target_link_libraries(zipfab-test-kinds PRIVATE zipfab_test_kinds zipfab_cli)
add_executable(zipfabd-test-kinds kinds/main/zipfabd_test_kinds_main.cpp)
target_link_libraries(zipfabd-test-kinds PRIVATE zipfab_test_kinds zipfabd_program)
zipfab_test_program(zipfab_kinds_e2e_tests kinds_e2e zipfab_daemon)
add_dependencies(zipfab_kinds_e2e_tests zipfab-test-kinds zipfabd-test-kinds zipfab zipfab-sim)

# End-to-end tests run the built executables (zipfab, zipfab-sim) as a user would.
zipfab_test_program(zipfab_integration_tests integration zipfab_printer nlohmann_json::nlohmann_json)
add_dependencies(zipfab_integration_tests zipfab zipfab-sim)

# The page's G-code reader and layer drawing (web/gcode-layers.js) under Node, on exact inputs.
add_test(NAME WebPage.GcodeLayersParseAndDraw
         COMMAND node ${CMAKE_SOURCE_DIR}/web/gcode-layers.test.js)
# The page in a browser (tests/web/page.test.mjs: playwright-core driving Debian's chromium)
# against zipfabd and zipfab-sim: login, upload, progress, the mesh pause confirmed with two taps
# (one job.resume), the journal naming the key. Needs `npm ci --prefix tests/web` (tools/setup).
add_test(NAME WebPage.BrowserUploadMeshPauseTwoTapConfirm
         COMMAND node ${CMAKE_SOURCE_DIR}/tests/web/page.test.mjs)
set_tests_properties(WebPage.BrowserUploadMeshPauseTwoTapConfirm PROPERTIES
                     ENVIRONMENT "ZIPFAB_BINARY_DIR=${CMAKE_BINARY_DIR};ZIPFAB_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
                     TIMEOUT 300)

# libFuzzer targets (clang, -DZIPFAB_FUZZ=ON): tests/fuzz/.
if(ZIPFAB_FUZZ)
  add_subdirectory(fuzz)
endif()
