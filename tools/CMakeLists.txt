# The operator CLI: one file per subcommand under tools/zipfab/, as a library (zipfab_program)
# that zipfab's main calls, and so does the tests' zipfab-test-kinds.
file(GLOB ZIPFAB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/zipfab/*.cpp)
add_library(zipfab_cli STATIC ${ZIPFAB_CLI_SOURCES})
zipfab_layer_view(zipfab_cli tools)
target_link_libraries(zipfab_cli PUBLIC zipfab_output zipfab_printer zipfab_geometry zipfab_profiles
                                        zipfab_printer_sim CLI11::CLI11
                                        nlohmann_json::nlohmann_json)
# The control-socket client (zipfab submit, status, resume, tui, ...) and the TUI's curses.
pkg_check_modules(NCURSES REQUIRED IMPORTED_TARGET ncursesw)
target_link_libraries(zipfab_cli PUBLIC zipfab_daemon PkgConfig::NCURSES)
add_executable(zipfab zipfab_main.cpp)
zipfab_layer_view(zipfab tools)
target_link_libraries(zipfab PRIVATE zipfab_cli)
install(TARGETS zipfab RUNTIME DESTINATION bin)

# The simulated printer (printer/sim/) as a program.
add_executable(zipfab-sim zipfab_sim_main.cpp)
zipfab_layer_view(zipfab-sim tools)
target_link_libraries(zipfab-sim PRIVATE zipfab_printer_sim CLI11::CLI11)
install(TARGETS zipfab-sim RUNTIME DESTINATION bin)
