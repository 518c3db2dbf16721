// `zipfab submit FILE`: queues a design, STL or G-code file on zipfabd; --watch follows it.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/job_follow.hpp"
#include "tools/zipfab/operator_text.hpp"
#include "tools/zipfab/status_watch.hpp"

namespace zipfab::cli {

namespace {

struct SubmitOptions {
  std::string socket;
  std::string file;
  std::string printer;
  std::string name;
  std::string mesh;
  std::string material;
  std::vector<std::string> set;
  std::string kind;
  bool watch = false;
  bool follow = false;
  bool yes = false;
  bool upload = false;
};

std::string base64(const std::string& bytes) {
  static constexpr char alphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    auto n = (static_cast<unsigned char>(bytes[i]) << 16) |
             (static_cast<unsigned char>(bytes[i + 1]) << 8) |
             static_cast<unsigned char>(bytes[i + 2]);
    for (int shift : {18, 12, 6, 0}) out += alphabet[(n >> shift) & 63];
  }
  if (i < bytes.size()) {
    unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += alphabet[(n >> 18) & 63];
    out += alphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? alphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

int submit(const SubmitOptions& options) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::path path = fs::absolute(options.file, error);
  if (error || !fs::exists(path, error)) {
    throw CommandFailure(exit_bad_input, options.file + ": no such file");
  }
  if (!fs::is_regular_file(path, error)) {
    throw CommandFailure(exit_bad_input, options.file + ": not a regular file");
  }
  for (const auto& item : options.set) {
    auto equals = item.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw CommandFailure(exit_bad_input, "--set '" + item + "': expected key=value");
    }
  }
  nlohmann::json params = nlohmann::json::object();
  if (options.upload) {
    std::ifstream file(path, std::ios::binary);
    std::stringstream bytes;
    bytes << file.rdbuf();
    if (!file) throw CommandFailure(exit_bad_input, options.file + ": cannot read");
    params["content_base64"] = base64(bytes.str());
    params["file_name"] = path.filename().string();
  } else {
    params["path"] = path.lexically_normal().string();
  }
  if (!options.kind.empty()) params["kind"] = options.kind;
  if (!options.printer.empty()) params["printer"] = options.printer;
  if (!options.name.empty()) params["name"] = options.name;
  if (!options.mesh.empty()) params["mesh"] = options.mesh;
  if (!options.material.empty()) params["material"] = options.material;
  if (!options.set.empty()) params["set"] = options.set;

  auto client = connect_daemon(options.socket);
  // Subscribed first, --watch sees the job's every event from "submitted" on.
  if (options.watch || options.follow) client->subscribe();
  auto job = client->call("job.submit", params).at("job");
  long long id = json_integer(job, "id");
  std::cout << fmt::format("job {} {} on {} ({}, {})\n", id, json_text(job, "status"),
                           json_text(job, "printer"), json_text(job, "input"),
                           json_text(job, "kind"))
            << std::flush;
  if (options.follow) return JobFollow(*client, id, options.yes).run();
  if (!options.watch) return exit_ok;
  return StatusWatch(*client, {json_text(job, "printer"), id, false, true}).run();
}

}  // namespace

void add_submit_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<SubmitOptions>();
  auto* command = app.add_subcommand(
      "submit",
      "Queue a design (.yaml), a part's mesh (.stl .3mf .obj .off .ply) or G-code on zipfabd; "
      "prints the job number");
  command->add_option("file", options->file, "The file to print (zipfabd reads it by path)")
      ->required();
  command->add_option("--printer", options->printer,
                      "Printer name (zipfab printers); needed when zipfabd has several");
  command->add_option("--name", options->name, "Job name (default: the file's stem)");
  command->add_option("--mesh", options->mesh, "Mesh profile to embed (mesh jobs)");
  command->add_option("--material", options->material, "Material profile (default: the printer's)");
  command->add_option("--set", options->set, "Setting override key=value (repeatable)");
  command
      ->add_option("--kind", options->kind,
                   "design | stl (any mesh file) | gcode (default: by extension)")
      ->check(CLI::IsMember({"design", "stl", "gcode"}));
  command->add_flag("--watch", options->watch, "Then follow the job like `status --watch`");
  command->add_flag("--follow", options->follow,
                    "Then show the job's progress and ask at each mesh pause and bed clear until "
                    "it ends; print the journal's summary");
  command->add_flag("-y,--yes", options->yes,
                    "With --follow: confirm every pause and bed clear without asking");
  command->add_flag("--upload", options->upload,
                    "Send the file's content instead of its path (when zipfabd cannot read it)");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return submit(*options); }); };
  });
}

}  // namespace zipfab::cli
