# Benchmarks: programs that print figures; run by hand, never part of ctest. They see the whole
# repository, as the tests do.
include_directories(${CMAKE_SOURCE_DIR})
file(GLOB ZIPFAB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${ZIPFAB_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  set_target_properties(bench_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(bench_${name} PRIVATE zipfab_output zipfab_printer zipfab_geometry zipfab_profiles
                                              nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_${name} PRIVATE ZIPFAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   ZIPFAB_BINARY_DIR="${CMAKE_BINARY_DIR}")
endforeach()

# bench/daemon runs zipfabd against a simulated printer inside the bench process.
if(TARGET bench_daemon)
  target_link_libraries(bench_daemon PRIVATE zipfab_daemon zipfab_printer_sim)
endif()

# bench/stream's noise tables run the simulated printer inside the bench process.
if(TARGET bench_stream)
  target_link_libraries(bench_stream PRIVATE zipfab_printer_sim)
endif()
