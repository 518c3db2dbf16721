// The zipfab subcommands: each file under tools/zipfab/ adds one to the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace zipfab::cli {

// Exit codes: 0 ok, 1 runtime failure (printer, I/O), 2 bad input (file, key, value).
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;
inline constexpr int exit_bad_input = 2;

// A subcommand's body: returns the process exit code. Exceptions thrown from it are
// turned into one line on stderr by main.
using CommandBody = std::function<int()>;

// Each add_* registers one subcommand and stores its body in `body` when it is chosen.
void add_settings_command(CLI::App& app, CommandBody& body);
void add_slice_command(CLI::App& app, CommandBody& body);
void add_gcode_stats_command(CLI::App& app, CommandBody& body);
void add_stream_command(CLI::App& app, CommandBody& body);
void add_ports_command(CLI::App& app, CommandBody& body);
void add_embed_command(CLI::App& app, CommandBody& body);
void add_design_command(CLI::App& app, CommandBody& body);
// The operator's commands for zipfabd (its control socket).
void add_submit_command(CLI::App& app, CommandBody& body);
void add_status_command(CLI::App& app, CommandBody& body);
void add_resume_command(CLI::App& app, CommandBody& body);
void add_pause_command(CLI::App& app, CommandBody& body);
void add_cancel_command(CLI::App& app, CommandBody& body);
void add_jobs_command(CLI::App& app, CommandBody& body);
void add_log_command(CLI::App& app, CommandBody& body);
void add_printers_command(CLI::App& app, CommandBody& body);
void add_tui_command(CLI::App& app, CommandBody& body);
// zipfabd's API keys (its key file, not its socket).
void add_api_key_command(CLI::App& app, CommandBody& body);

}  // namespace zipfab::cli
