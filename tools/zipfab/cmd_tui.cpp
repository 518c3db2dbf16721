// `zipfab tui`: a full-screen view of zipfabd's printers with the operator's keys. Confirming
// the mesh or a clear bed takes the banner's own key (M or B) and then y: nothing is confirmed
// without two explicit key presses.
#include <curses.h>
#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"
#include "tools/zipfab/tui_view.hpp"

namespace zipfab::cli {

namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

constexpr auto reconnect_interval = std::chrono::seconds(2);
constexpr auto refresh_interval = std::chrono::seconds(2);
constexpr int poll_timeout_ms = 200;

// What y would do: the question on screen and the request it answers.
struct PendingAction {
  std::string method;  // job.resume | job.cancel ("" none)
  long long job = 0;
  std::string confirm;  // for job.resume
  std::string done_text;
};

class TuiSession {
 public:
  explicit TuiSession(std::string socket_path) : socket_path_(std::move(socket_path)) {
    model_.socket_path = socket_path_;
  }

  int run() {
    catch_interrupts();
    if (isatty(STDIN_FILENO) != 1 || isatty(STDOUT_FILENO) != 1) {
      throw CommandFailure(exit_bad_input, "tui needs a terminal (use `zipfab status --watch`)");
    }
    TuiView view;
    bool dirty = true;
    auto last_attempt = Clock::now() - reconnect_interval;
    auto last_refresh = Clock::now();
    while (!interrupted() && !quit_) {
      if (!client_ && Clock::now() - last_attempt >= reconnect_interval) {
        last_attempt = Clock::now();
        connect();
        last_refresh = Clock::now();
        dirty = true;
      }
      pollfd fds[2] = {{STDIN_FILENO, POLLIN, 0}, {client_ ? client_->fd() : -1, POLLIN, 0}};
      poll(fds, 2, poll_timeout_ms);
      if (client_) {
        guarded([&] {
          while (auto notification = client_->next_notification(std::chrono::milliseconds(0))) {
            on_notification(*notification);
            dirty = true;
          }
          if (Clock::now() - last_refresh >= refresh_interval) {
            refresh_all();
            last_refresh = Clock::now();
            dirty = true;
          }
        });
        if (!client_) dirty = true;
      }
      for (int key; (key = view.read_key()) != ERR;) {
        on_key(key);
        dirty = true;
      }
      if (dirty) {
        view.draw(model_);
        dirty = false;
      }
    }
    return exit_ok;
  }

 private:
  // Runs daemon calls; a lost connection shows the banner and reconnects later.
  template <typename F>
  void guarded(F&& calls) {
    try {
      calls();
    } catch (const daemon::ControlConnectionError&) {
      disconnect();
    } catch (const daemon::RpcError& error) {
      model_.message = std::string("zipfabd: ") + error.what();
    }
  }

  void connect() {
    try {
      client_ = connect_daemon(socket_path_);
      client_->subscribe();
      model_.printers.clear();
      // Kept: a range-for over a member of a temporary would dangle.
      const auto list = client_->call("printers.list");
      for (const auto& item : list.at("printers")) {
        model_.printers.push_back({Json{{"name", item.at("name")}}, ""});
      }
      model_.selected = std::min(
          model_.selected, model_.printers.empty() ? std::size_t(0) : model_.printers.size() - 1);
      refresh_all();
      load_recent_events();
      model_.connected = true;
      if (model_.message.rfind("zipfabd", 0) == 0) model_.message.clear();
    } catch (const daemon::ControlConnectionError&) {
      disconnect();
    } catch (const daemon::RpcError& error) {
      model_.message = std::string("zipfabd: ") + error.what();
      disconnect();
    }
  }

  // The current jobs' last journal events, so the list does not start empty.
  void load_recent_events() {
    std::vector<Json> events;
    for (const auto& printer : model_.printers) {
      long long job = json_integer(json_member(printer.status, "job"), "id");
      if (job <= 0) continue;
      auto result = client_->call("job.get", {{"job", job}, {"events", true}});
      for (const auto& event : json_member(result, "events")) {
        if (json_text(event, "event") != "layer") events.push_back(event);
      }
    }
    std::stable_sort(events.begin(), events.end(), [](const Json& a, const Json& b) {
      return json_text(a, "time") < json_text(b, "time");
    });
    model_.events.clear();
    for (const auto& event : events) add_event(event);
  }

  void add_event(const Json& event) {
    model_.events.push_back(event_line(event, true));
    while (model_.events.size() > TuiView::max_events) model_.events.pop_front();
  }

  void disconnect() {
    client_.reset();
    model_.connected = false;
    // What the printers do is unknown now: show no stale state or banner.
    model_.printers.clear();
    // A question asked about a state we can no longer see is void.
    model_.prompt.clear();
    pending_ = {};
  }

  void refresh_all() {
    for (auto& printer : model_.printers) refresh(printer);
  }

  void refresh(TuiPrinter& printer) {
    std::string name = json_text(printer.status, "name");
    printer.status = client_->call("printer.status", {{"printer", name}});
    long long job = json_integer(json_member(printer.status, "job"), "id");
    if (job > 0 && meshes_.count(job) == 0) meshes_[job] = mesh_name(get_job(*client_, job));
    printer.mesh = job > 0 ? meshes_[job] : std::string();
    // The prompt's question no longer fits what the job waits for: drop it.
    if (!pending_.method.empty() && pending_.method == "job.resume" && pending_.job == job &&
        confirmation_needed(json_member(printer.status, "job")) !=
            std::optional(pending_.confirm)) {
      pending_ = {};
      model_.prompt.clear();
      model_.message = fmt::format("job {} no longer waits for that", job);
    }
  }

  TuiPrinter* printer_named(const std::string& name) {
    for (auto& printer : model_.printers) {
      if (json_text(printer.status, "name") == name) return &printer;
    }
    return nullptr;
  }

  void on_notification(const Json& notification) {
    std::string method = json_text(notification, "method");
    const auto& params = json_member(notification, "params");
    if (method == "notify.status") {
      if (auto* printer = printer_named(json_text(params, "name"))) {
        printer->status = params;
        // A new job on the printer: learn its mesh.
        long long job = json_integer(json_member(params, "job"), "id");
        if (job > 0 && meshes_.count(job) == 0) meshes_[job] = mesh_name(get_job(*client_, job));
        printer->mesh = job > 0 ? meshes_[job] : std::string();
      }
      return;
    }
    if (method != "notify.event") return;
    if (json_text(params, "event") == "layer") return;  // the progress bar shows layers
    add_event(params);
    // A state change: show it at once rather than at the next poll.
    for (auto& printer : model_.printers) {
      if (json_integer(json_member(printer.status, "job"), "id") == json_integer(params, "job") ||
          json_text(params, "event") == "started" || json_text(params, "event") == "submitted") {
        refresh(printer);
      }
    }
  }

  TuiPrinter* selected() {
    if (model_.printers.empty()) return nullptr;
    return &model_.printers[std::min(model_.selected, model_.printers.size() - 1)];
  }

  void ask(PendingAction action, const std::string& question) {
    pending_ = std::move(action);
    model_.prompt = question + " y/n";
  }

  void on_key(int key) {
    if (key == KEY_RESIZE) return;  // redrawn at the new size
    int lower = key >= 0 && key < 256 ? std::tolower(key) : key;
    if (lower == 'q') {
      quit_ = true;
      return;
    }
    if (!model_.prompt.empty()) {
      // Only y carries out the question; n or Esc drops it; other keys are ignored.
      if (lower == 'y') {
        carry_out();
      } else if (lower == 'n' || key == 27) {
        model_.prompt.clear();
        pending_ = {};
        model_.message = "not confirmed; nothing sent";
      }
      return;
    }
    if (key == '\t' || key == KEY_DOWN || key == KEY_UP) {
      if (!model_.printers.empty()) {
        std::size_t n = model_.printers.size();
        model_.selected = (model_.selected + (key == KEY_UP ? n - 1 : 1)) % n;
      }
      return;
    }
    if (!client_) {
      model_.message = "zipfabd disconnected — retrying";
      return;
    }
    TuiPrinter* printer = selected();
    const Json& job = printer ? json_member(printer->status, "job") : Json::object();
    long long id = json_integer(job, "id");
    auto confirm = confirmation_needed(job);
    std::string status = json_text(job, "status");
    switch (lower) {
      case 'm':
        if (confirm == std::optional<std::string>("mesh-placed")) {
          ask({"job.resume", id, "mesh-placed", "mesh placed"}, "Confirm mesh placed?");
        } else {
          model_.message = "no job waits for the mesh";
        }
        return;
      case 'b':
        if (confirm == std::optional<std::string>("bed-cleared")) {
          ask({"job.resume", id, "bed-cleared", "bed cleared"}, "Confirm bed cleared?");
        } else {
          model_.message = "no job waits for a clear bed";
        }
        return;
      case 'r':
        if (confirm == std::optional<std::string>("resume")) {
          ask({"job.resume", id, "resume", "resumed"}, fmt::format("Resume printing job {}?", id));
        } else if (confirm == std::optional<std::string>("mesh-placed")) {
          model_.message = "the job waits for the mesh: lay it, then press M";
        } else if (confirm == std::optional<std::string>("bed-cleared")) {
          model_.message = "the job waits for a clear bed: clear it, then press B";
        } else {
          model_.message =
              id > 0 ? fmt::format("job {} is {}: nothing to resume", id, status) : "no job";
        }
        return;
      case 'p':
        if (status == "printing") {
          guarded([&] {
            client_->call("job.pause", {{"job", id}});
            model_.message = fmt::format("job {}: pause requested", id);
            refresh(*printer);
          });
        } else {
          model_.message =
              id > 0 ? fmt::format("job {} is {}: nothing to pause", id, status) : "no job";
        }
        return;
      case 'c':
        if (id > 0 && !is_final_status(status)) {
          ask({"job.cancel", id, "", "cancelled"},
              fmt::format("Cancel job {} ({})?", id, plate_layer_text(job)));
        } else {
          model_.message = "no job to cancel";
        }
        return;
      default:
        return;
    }
  }

  void carry_out() {
    PendingAction action = std::move(pending_);
    pending_ = {};
    model_.prompt.clear();
    if (!client_ || action.method.empty()) return;
    guarded([&] {
      Json params = {{"job", action.job}};
      if (!action.confirm.empty()) params["confirm"] = action.confirm;
      client_->call(action.method, params);
      model_.message = fmt::format("job {}: {}", action.job, action.done_text);
      refresh_all();
    });
  }

  std::string socket_path_;
  std::unique_ptr<daemon::ControlClient> client_;
  TuiModel model_;
  PendingAction pending_;
  std::map<long long, std::string> meshes_;  // job → the mesh it pauses for
  bool quit_ = false;
};

}  // namespace

void add_tui_command(CLI::App& app, CommandBody& body) {
  auto socket = std::make_shared<std::string>();
  auto* command = app.add_subcommand(
      "tui", "Full-screen view of the printers; keys pause, resume, cancel, confirm the mesh");
  add_socket_option(command, *socket);
  command->callback([socket, &body] {
    body = [socket] { return run_daemon_command([&] { return TuiSession(*socket).run(); }); };
  });
}

}  // namespace zipfab::cli
