# libFuzzer targets, one per parser that reads what zipfab is given (docs/fuzzing.md). Built with
# -DZIPFAB_FUZZ=ON (clang); each also runs its seed corpus once as a test, so that every input
# that ever crashed it stays a regression test.
function(zipfab_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  add_test(NAME ${name}.corpus COMMAND ${name} -runs=0 ${corpus})
  set_tests_properties(${name}.corpus PROPERTIES TIMEOUT 600 LABELS fuzz)
endfunction()

zipfab_fuzz_target(fuzz_control_socket zipfab_daemon)
zipfab_fuzz_target(fuzz_printer_reply zipfab_printer)
zipfab_fuzz_target(fuzz_streamer_replies zipfab_printer)
zipfab_fuzz_target(fuzz_gcode_reader zipfab_printer)
zipfab_fuzz_target(fuzz_mesh_embedder zipfab_printer)
zipfab_fuzz_target(fuzz_stl_reader zipfab_geometry)
zipfab_fuzz_target(fuzz_mesh_reader zipfab_geometry)
zipfab_fuzz_target(fuzz_design_yaml zipfab_geometry)
zipfab_fuzz_target(fuzz_profile_yaml zipfab_printer)
zipfab_fuzz_target(fuzz_daemon_config zipfab_daemon)
zipfab_fuzz_target(fuzz_journal zipfab_daemon)
zipfab_fuzz_target(fuzz_multipart_form zipfab_daemon)
