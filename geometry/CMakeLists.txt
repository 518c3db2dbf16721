# Every .cpp of geometry/ and of its kind folders, except geometry/cgal/ (below).
file(GLOB_RECURSE ZIPFAB_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ZIPFAB_GEOMETRY_SOURCES EXCLUDE REGEX "/geometry/cgal/")

# The translation units that include CGAL, in an object library of their own: CGAL's compile
# options (-frounding-math) and its compile time (about 30 s a file) stay there, behind headers
# that name only zipfab's types. zipfab_geometry takes their objects and links CGAL's libraries.
file(GLOB ZIPFAB_GEOMETRY_CGAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cgal/*.cpp)
add_library(zipfab_geometry_cgal OBJECT ${ZIPFAB_GEOMETRY_CGAL_SOURCES})
zipfab_layer_view(zipfab_geometry_cgal geometry)
target_link_libraries(zipfab_geometry_cgal PRIVATE CGAL::CGAL Eigen3::Eigen zipfab_profiles
                                                  PkgConfig::CLIPPER)
# Eigen's sparse solver for the fairing of filled holes (geometry/cgal/surface_repair.cpp).
target_compile_definitions(zipfab_geometry_cgal PRIVATE CGAL_EIGEN3_ENABLED)

add_library(zipfab_geometry STATIC ${ZIPFAB_GEOMETRY_SOURCES}
                                   $<TARGET_OBJECTS:zipfab_geometry_cgal>)
zipfab_layer_view(zipfab_geometry geometry)
target_link_libraries(zipfab_geometry PUBLIC zipfab_profiles PkgConfig::CLIPPER
                                             nlohmann_json::nlohmann_json
                                      PRIVATE Eigen3::Eigen $<LINK_ONLY:CGAL::CGAL> PkgConfig::LIB3MF PkgConfig::LIBZIP)
