#include "tools/zipfab/status_watch.hpp"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <iostream>

#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::vector<std::string> printer_names(daemon::ControlClient& client, const std::string& printer) {
  if (!printer.empty()) return {printer};
  std::vector<std::string> names;
  // Kept: a range-for over a member of a temporary would dangle.
  const auto list = client.call("printers.list");
  for (const auto& item : list.at("printers")) {
    names.push_back(item.at("name").get<std::string>());
  }
  return names;
}

Json printer_status(daemon::ControlClient& client, const std::string& name) {
  return client.call("printer.status", {{"printer", name}});
}

// Cuts a UTF-8 line to `columns` characters so a redraw in place can count its lines.
std::string fit(const std::string& line, int columns) {
  if (columns <= 0) return line;
  int count = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    auto byte = static_cast<unsigned char>(line[i]);
    if ((byte & 0xC0) != 0x80 && ++count > columns) return line.substr(0, i);
  }
  return line;
}

int terminal_columns() {
  winsize size{};
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

long long job_id_of(const Json& status) {
  return json_integer(json_member(status, "job"), "id");
}

}  // namespace

StatusWatch::StatusWatch(daemon::ControlClient& client, StatusWatchOptions options)
    : client_(client), options_(std::move(options)), tty_(isatty(STDOUT_FILENO) == 1) {}

std::vector<std::string> StatusWatch::snapshot(daemon::ControlClient& client,
                                               const std::string& printer) {
  std::vector<std::string> lines;
  for (const auto& name : printer_names(client, printer)) {
    Json status = printer_status(client, name);
    Json job;
    if (long long id = job_id_of(status); id > 0) job = get_job(client, id);
    if (!lines.empty()) lines.push_back("");
    for (auto& line : printer_block(status, mesh_name(job))) lines.push_back(std::move(line));
    // What to cut or bend before (or while) the plates print.
    for (auto& line : artifact_lines(job)) lines.push_back("  " + line);
  }
  return lines;
}

std::string StatusWatch::mesh_of(long long job) {
  auto found = meshes_.find(job);
  if (found != meshes_.end()) return found->second;
  std::string mesh = mesh_name(get_job(client_, job));
  meshes_[job] = mesh;
  return mesh;
}

std::vector<std::string> StatusWatch::blocks() {
  std::vector<std::string> lines;
  for (const auto& name : printer_names_) {
    auto found = statuses_.find(name);
    if (found == statuses_.end()) continue;
    long long id = job_id_of(found->second);
    for (auto& line : printer_block(found->second, id > 0 ? mesh_of(id) : std::string())) {
      lines.push_back(std::move(line));
    }
  }
  return lines;
}

void StatusWatch::refresh() {
  for (const auto& name : printer_names_) statuses_[name] = printer_status(client_, name);
  Json params = {{"active", true}};
  if (!options_.printer.empty()) params["printer"] = options_.printer;
  any_active_ = !client_.call("job.list", params).at("jobs").empty();
  if (options_.job) {
    std::string status = json_text(get_job(client_, *options_.job), "status");
    if (is_final_status(status)) job_final_status_ = status;
  }
}

void StatusWatch::on_notification(const Json& notification) {
  const std::string method = json_text(notification, "method");
  const Json& params = json_member(notification, "params");
  if (method == "notify.status" && params.is_object()) {
    std::string name = json_text(params, "name");
    if (statuses_.count(name) != 0) statuses_[name] = params;
    if (options_.json) std::cout << notification.dump() << "\n" << std::flush;
    return;
  }
  if (method != "notify.event" || !params.is_object()) return;
  long long job = json_integer(params, "job");
  bool relevant = options_.job ? job == *options_.job : true;
  if (!options_.job && !options_.printer.empty()) {
    // Events name the printer only at submit: match the job the printer runs, or any when the
    // job is not yet on it (queued).
    auto found = statuses_.find(options_.printer);
    long long running = found != statuses_.end() ? job_id_of(found->second) : 0;
    relevant = running == 0 || running == job;
  }
  if (!relevant) return;
  if (options_.json) {
    std::cout << notification.dump() << "\n" << std::flush;
  } else if (json_text(params, "event") != "layer") {
    // Layers show as progress lines; every other event gets its own line.
    print_above(event_line(params, true));
  }
  std::string state = json_text(params, "state");
  if (is_final_status(state)) {
    if (options_.job && job == *options_.job) job_final_status_ = state;
    refresh();
  }
}

void StatusWatch::draw() {
  auto lines = blocks();
  int columns = terminal_columns() - 1;
  std::string out;
  if (lines_drawn_ > 0) out += fmt::format("\x1b[{}F\x1b[J", lines_drawn_);
  for (const auto& line : lines) out += fit(line, columns) + "\n";
  std::cout << out << std::flush;
  lines_drawn_ = static_cast<int>(lines.size());
}

void StatusWatch::print_above(const std::string& line) {
  if (tty_ && lines_drawn_ > 0) {
    std::cout << fmt::format("\x1b[{}F\x1b[J", lines_drawn_);
    lines_drawn_ = 0;
  }
  std::cout << line << "\n" << std::flush;
  if (tty_) draw();
}

void StatusWatch::print_progress_lines(bool print) {
  for (const auto& name : printer_names_) {
    auto found = statuses_.find(name);
    if (found == statuses_.end()) continue;
    const Json& status = found->second;
    const Json& job = json_member(status, "job");
    std::string key = "none";
    if (job.is_object()) {
      key = fmt::format("{}/{}/{}/{}", json_integer(job, "id"), json_text(job, "status"),
                        json_integer(job, "plate"),
                        static_cast<int>(std::floor(json_number(job, "percent") / 5)));
    }
    if (last_progress_key_[name] == key) continue;
    last_progress_key_[name] = key;
    if (!job.is_object() || !print) continue;
    std::cout << name << "  " << job_progress_line(status) << "\n";
    std::string waiting = waiting_text(job, mesh_of(json_integer(job, "id")));
    if (!waiting.empty()) std::cout << name << "  " << waiting << "\n";
    std::cout << std::flush;
  }
}

int StatusWatch::run() {
  catch_interrupts();
  if (!options_.subscribed) client_.subscribe();
  printer_names_ = printer_names(client_, options_.printer);
  refresh();
  auto show = [&] {
    if (options_.json) return;
    if (tty_) {
      draw();
    } else {
      print_progress_lines();
    }
  };
  if (options_.json) {
    for (const auto& name : printer_names_) {
      std::cout << Json{{"method", "notify.status"}, {"params", statuses_[name]}}.dump() << "\n";
    }
    std::cout << std::flush;
  }
  if (!options_.json && !tty_) {
    // Where things stand, then a line per event and per 5 %.
    for (const auto& line : blocks()) std::cout << line << "\n";
    std::cout << std::flush;
    print_progress_lines(false);
  }
  show();
  auto last_refresh = Clock::now();
  while (!interrupted()) {
    if (options_.job ? job_final_status_.has_value() : !any_active_) break;
    auto notification = client_.next_notification(std::chrono::milliseconds(300));
    bool changed = false;
    if (notification) {
      on_notification(*notification);
      changed = true;
    }
    // Pushes may be sparse (a long layer): poll now and then for the ETA and temperatures.
    if (Clock::now() - last_refresh > std::chrono::seconds(2)) {
      refresh();
      last_refresh = Clock::now();
      changed = true;
    }
    if (changed) show();
  }
  if (options_.job && job_final_status_) {
    if (!options_.json) std::cout << fmt::format("job {} {}\n", *options_.job, *job_final_status_);
    return *job_final_status_ == "done" ? 0 : 1;
  }
  return 0;
}

}  // namespace zipfab::cli
