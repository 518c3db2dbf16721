// zipfab: the operator's command line. Thin: every command calls the libraries.
#include "tools/zipfab/zipfab_program.hpp"

#include <spdlog/spdlog.h>

#include <iostream>

#include "core/input_error.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

int zipfab_program(int argc, char** argv) {
  CLI::App app{"zipfab: slice, embed a mesh, and print with a pause for the fabric"};
  app.require_subcommand(1);
  CommandBody body;
  add_settings_command(app, body);
  add_slice_command(app, body);
  add_gcode_stats_command(app, body);
  add_stream_command(app, body);
  add_ports_command(app, body);
  add_embed_command(app, body);
  add_design_command(app, body);
  add_submit_command(app, body);
  add_status_command(app, body);
  add_resume_command(app, body);
  add_pause_command(app, body);
  add_cancel_command(app, body);
  add_jobs_command(app, body);
  add_log_command(app, body);
  add_printers_command(app, body);
  add_tui_command(app, body);
  add_api_key_command(app, body);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    int code = app.exit(error);
    return code == 0 ? exit_ok : exit_bad_input;
  }
  spdlog::set_level(spdlog::level::warn);
  try {
    return body ? body() : exit_bad_input;
  } catch (const zipfab::InputError& error) {
    std::cerr << "zipfab: " << error.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& error) {
    std::cerr << "zipfab: " << error.what() << "\n";
    return exit_failure;
  }
}

}  // namespace zipfab::cli
