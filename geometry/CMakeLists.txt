file(GLOB ZIPFAB_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(zipfab_geometry STATIC ${ZIPFAB_GEOMETRY_SOURCES})
target_link_libraries(zipfab_geometry PUBLIC zipfab_profiles PkgConfig::CLIPPER)
