# The daemon's library (job model, journal, queue, control socket, printers) and zipfabd.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
file(GLOB ZIPFAB_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The web page (web/) goes into the binary: cmake/embed_web.cmake writes it as a C++ source.
file(GLOB ZIPFAB_WEB_FILES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/web
     ${PROJECT_SOURCE_DIR}/web/*.html ${PROJECT_SOURCE_DIR}/web/*.css ${PROJECT_SOURCE_DIR}/web/*.js)
list(FILTER ZIPFAB_WEB_FILES EXCLUDE REGEX "\\.test\\.js$")
set(ZIPFAB_WEB_DEPENDS ${ZIPFAB_WEB_FILES})
list(TRANSFORM ZIPFAB_WEB_DEPENDS PREPEND ${PROJECT_SOURCE_DIR}/web/)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -DROOT=${PROJECT_SOURCE_DIR}/web "-DFILES=${ZIPFAB_WEB_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  DEPENDS ${ZIPFAB_WEB_DEPENDS} ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  COMMENT "Embedding the web page (web/)"
  VERBATIM)
add_library(zipfab_daemon STATIC ${ZIPFAB_DAEMON_SOURCES}
                                 ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
zipfab_layer_view(zipfab_daemon daemon)
target_link_libraries(zipfab_daemon PUBLIC zipfab_output zipfab_printer zipfab_geometry zipfab_profiles
                                     nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog
                                     Boost::boost PkgConfig::SYSTEMD)

# zipfabd's command line as a library: its main calls it, and so does zipfabd-test-kinds.
add_library(zipfabd_program STATIC main/zipfabd_program.cpp)
zipfab_layer_view(zipfabd_program daemon)
target_link_libraries(zipfabd_program PUBLIC zipfab_daemon CLI11::CLI11)
add_executable(zipfabd main/zipfabd_main.cpp)
zipfab_layer_view(zipfabd daemon)
target_link_libraries(zipfabd PRIVATE zipfabd_program)
install(TARGETS zipfabd RUNTIME DESTINATION bin)

# systemd integration: the unit (ExecStart under the install prefix), the zipfab user
# (sysusers.d) and an example configuration. The generated unit is build/daemon/systemd/.
include(GNUInstallDirs)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/systemd/zipfabd.service.in
               ${CMAKE_CURRENT_BINARY_DIR}/systemd/zipfabd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/systemd/zipfabd.service
        DESTINATION lib/systemd/system)
install(FILES systemd/zipfab.sysusers DESTINATION lib/sysusers.d RENAME zipfab.conf)
install(FILES systemd/zipfabd.yaml DESTINATION ${CMAKE_INSTALL_DOCDIR})
