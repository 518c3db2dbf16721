file(GLOB ZIPFAB_PROFILES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(zipfab_profiles STATIC ${ZIPFAB_PROFILES_SOURCES})
zipfab_layer_view(zipfab_profiles profiles)
target_link_libraries(zipfab_profiles PUBLIC zipfab_core yaml-cpp fmt::fmt spdlog::spdlog)
# Where `--printer NAME` looks first when run from the build tree; the installed copy is the fallback.
target_compile_definitions(zipfab_profiles PRIVATE
  ZIPFAB_SOURCE_PROFILE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  ZIPFAB_INSTALLED_PROFILE_DIR="${CMAKE_INSTALL_PREFIX}/share/zipfab/profiles")
install(DIRECTORY printers materials meshes rods DESTINATION share/zipfab/profiles)
