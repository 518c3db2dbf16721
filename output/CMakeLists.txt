# The plate loop: a design's build written out (prints sliced to G-code, artifacts, manifests),
# for the CLI, the daemon and the bench alike.
file(GLOB ZIPFAB_OUTPUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(zipfab_output STATIC ${ZIPFAB_OUTPUT_SOURCES})
zipfab_layer_view(zipfab_output output)
target_link_libraries(zipfab_output PUBLIC zipfab_printer zipfab_geometry zipfab_profiles
                                    nlohmann_json::nlohmann_json)
