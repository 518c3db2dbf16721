file(GLOB ZIPFAB_PRINTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(zipfab_printer STATIC ${ZIPFAB_PRINTER_SOURCES})
zipfab_layer_view(zipfab_printer printer)
target_compile_definitions(zipfab_printer PUBLIC ZIPFAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(zipfab_printer PUBLIC zipfab_geometry zipfab_profiles nlohmann_json::nlohmann_json
                                     PkgConfig::SERIALPORT Boost::boost util)

# The simulated printer (printer/sim/).
file(GLOB ZIPFAB_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(zipfab_printer_sim STATIC ${ZIPFAB_SIM_SOURCES})
zipfab_layer_view(zipfab_printer_sim printer)
target_link_libraries(zipfab_printer_sim PUBLIC zipfab_printer util)
