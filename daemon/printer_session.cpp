#include "daemon/printer_session.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>

#include "core/contained.hpp"
#include "daemon/job_preparer.hpp"
#include "printer/port_lister.hpp"

namespace zipfab::daemon {

// Hands the streamer's callbacks to the event loop; keeps temperatures and the last state for
// status requests.
class PrinterSession::Observer : public printer::StreamerObserver {
 public:
  Observer(PrinterSession& session, const PlateRun& run)
      : session_(session), run_(run), skip_pause_(run.resume_point.has_value()) {}

  void on_state(const printer::PrintJobState& state) override {
    std::lock_guard lock(session_.mutex_);
    session_.last_state_ = state;
  }
  void on_paused(const printer::PauseEvent& event) override {
    // A restored pause is already in the journal, and the operator confirmed (or cancelled) it
    // before this run began: act at once (the printer was found parked where it was left).
    if (skip_pause_) {
      skip_pause_ = false;
      if (run_.cancel_when_parked) {
        session_.cancel();
      } else {
        session_.resume(run_.resume_mode);
      }
      return;
    }
    const long long job = run_.job;
    const int plate = run_.plate;
    session_.post([this_session = &session_, job, plate, event] {
      this_session->listener_.on_plate_paused(job, plate, event);
    });
  }
  void on_resumed(const printer::ResumeEvent& event) override {
    const long long job = run_.job;
    const int plate = run_.plate;
    session_.post([this_session = &session_, job, plate, event] {
      this_session->listener_.on_plate_resumed(job, plate, event);
    });
  }
  void on_temperatures(const printer::TemperatureTracker& temperatures) override {
    std::lock_guard lock(session_.mutex_);
    session_.temperatures_ = temperatures;
    session_.have_temperatures_ = true;
  }
  void on_message(const std::string& text) override {
    const long long job = run_.job;
    const int plate = run_.plate;
    session_.post([this_session = &session_, job, plate, text] {
      this_session->listener_.on_plate_message(job, plate, text);
    });
  }
  void on_window(const printer::WindowChange& change) override {
    auto state = session_.snapshot();
    link("window", {{"window", change.credit ? "credit" : "ping-pong"},
                    {"reason", change.reason},
                    {"lines_sent", state.lines_sent},
                    {"last_acked_line", state.last_acked_file_line}});
  }
  void on_stray(const printer::StrayCommand& stray) override {
    link("stray-command", {{"count", stray.count},
                           {"ran_command", stray.ran_command},
                           {"firmware_said", stray.firmware_said},
                           {"ok", stray.ok},
                           {"lines_in_flight", stray.lines_in_flight},
                           {"file_lines_in_flight", stray.file_lines_in_flight},
                           {"pausing", stray.pausing},
                           {"message", stray.message}});
  }
  void on_acked(std::uint64_t file_line, int layer, std::uint64_t commands_acked) override {
    if (run_.on_acked) run_.on_acked(file_line, layer, commands_acked);
    if (layer == last_layer_) return;
    last_layer_ = layer;
    const long long job = run_.job;
    const int plate = run_.plate;
    session_.post([this_session = &session_, job, plate, file_line, layer, commands_acked] {
      auto state = this_session->snapshot();
      // The snapshot may be ahead by now: the layer event names the line that began the layer.
      state.last_acked_file_line = file_line;
      state.last_acked_layer = layer;
      state.commands_acked = commands_acked;
      this_session->listener_.on_plate_layer(job, plate, state);
    });
  }

 private:
  void link(const std::string& event, nlohmann::json fields) {
    const long long job = run_.job;
    const int plate = run_.plate;
    session_.post([this_session = &session_, job, plate, event, fields = std::move(fields)] {
      this_session->listener_.on_plate_link(job, plate, event, fields);
    });
  }

  PrinterSession& session_;
  const PlateRun& run_;
  bool skip_pause_;
  int last_layer_ = -2;
};

PrinterSession::PrinterSession(boost::asio::io_context& io, PrinterConfig config,
                               const std::filesystem::path& state_dir,
                               PrinterSessionListener& listener)
    : io_(io), config_(std::move(config)), state_dir_(state_dir), listener_(listener) {
  if (config_.port == "sim")
    sim_ = std::make_unique<SimProcess>(state_dir_, config_.name, config_.sim);
}

PrinterSession::~PrinterSession() {
  // A streamer still running belongs to a daemon that is exiting: the journal has its state.
  if (thread_.joinable()) thread_.detach();
}

void PrinterSession::post(std::function<void()> work) {
  // What the streamer reports runs on the event loop: a failure there must not end zipfabd.
  boost::asio::post(io_, [name = config_.name, work = std::move(work)] {
    contained("printer " + name + ": handling what the streamer reported", work);
  });
}

bool PrinterSession::busy() const {
  std::lock_guard lock(mutex_);
  return running_;
}

std::string PrinterSession::resolve_port() {
  if (sim_) return sim_->ensure_running().string();
  if (config_.port.rfind("usb:", 0) == 0) {
    const std::string serial = config_.port.substr(4);
    const auto ports = printer::PortLister::list();
    for (const auto& port : ports) {
      if (port.serial_number == serial) return port.path;
    }
    throw std::runtime_error(
        fmt::format("no USB serial port has serial number {} ({} port(s) found; `zipfab ports` "
                    "lists them)",
                    serial, ports.size()));
  }
  return config_.port;
}

printer::Link* PrinterSession::open_link(int baud) {
  auto opened = printer::Link::open(resolve_port(), baud);
  std::lock_guard lock(mutex_);
  link_ = std::move(opened);
  link_error_.clear();
  return link_.get();
}

std::optional<std::string> PrinterSession::open_port(const std::filesystem::path& manifest) {
  if (sim_) return std::nullopt;
  {
    std::lock_guard lock(mutex_);
    if (link_ && !link_->hung_up()) return std::nullopt;
    link_.reset();  // the printer went away since the last plate: open it afresh
  }
  int baud = 0;
  try {
    baud = static_cast<int>(
        printer::StreamerOptions::from_settings(JobPreparer::plate_settings(manifest)).baud);
  } catch (const std::exception&) {
    return std::nullopt;  // the streamer thread fails the plate naming the manifest
  }
  try {
    open_link(baud);
    return std::nullopt;
  } catch (const std::exception& error) {
    std::lock_guard lock(mutex_);
    link_error_ = error.what();
    return link_error_;
  }
}

void PrinterSession::start_plate(PlateRun run) {
  {
    std::lock_guard lock(mutex_);
    if (running_) throw std::logic_error("printer " + config_.name + " is already streaming");
    running_ = true;
    connecting_ = true;
    last_state_.reset();
  }
  if (thread_.joinable()) thread_.join();  // the previous plate's thread has ended
  thread_ = std::thread([this, run = std::move(run)]() mutable { stream(std::move(run)); });
}

void PrinterSession::stream(PlateRun run) {
  printer::PrintJobState final;
  bool drop_link = false;
  try {
    const auto settings = JobPreparer::plate_settings(run.manifest);
    auto options = printer::StreamerOptions::from_settings(settings);
    if (config_.window == "ping-pong") options.window = printer::WindowMode::ping_pong;
    if (config_.window == "credit") options.window = printer::WindowMode::credit;
    if (config_.reply_timeout_s > 0) {
      options.reply_timeout_s = config_.reply_timeout_s;
      options.probe_timeout_s = config_.reply_timeout_s;
    }

    printer::Link* link = nullptr;
    {
      std::lock_guard lock(mutex_);
      link = link_.get();
    }
    if (!link) link = open_link(static_cast<int>(options.baud));  // a `sim` printer
    Observer observer(*this, run);
    printer::Streamer streamer(*link, settings, options, &observer);
    streamer.prepare(run.gcode);
    if (run.resume_point) streamer.restore_pause(*run.resume_point);
    {
      std::lock_guard lock(mutex_);
      streamer_ = &streamer;
    }
    try {
      streamer.connect();
      {
        std::lock_guard lock(mutex_);
        firmware_ = streamer.firmware().name();
        connecting_ = false;
      }
      final = streamer.run();
    } catch (...) {
      std::lock_guard lock(mutex_);
      streamer_ = nullptr;
      throw;
    }
    {
      std::lock_guard lock(mutex_);
      streamer_ = nullptr;
    }
    drop_link = final.state == printer::JobState::interrupted;
  } catch (const printer::LinkClosed& error) {
    final.state = printer::JobState::interrupted;
    final.message = fmt::format("the printer's port closed: {}", error.what());
    drop_link = true;
  } catch (const std::exception& error) {
    final.state = printer::JobState::failed;
    final.message = error.what();
    drop_link = true;
  } catch (...) {
    final.state = printer::JobState::failed;
    final.message = "the streamer failed with an exception that is not a std::exception";
    drop_link = true;
  }
  if (!final.message.empty())
    spdlog::info("printer {}: plate ended: {}", config_.name, final.message);
  {
    std::lock_guard lock(mutex_);
    if (drop_link) {
      link_.reset();
      link_error_ = final.message;
      have_temperatures_ = false;
    }
    last_state_ = final;
    connecting_ = false;
  }
  const long long job = run.job;
  const int plate = run.plate;
  post([this, job, plate, final] {
    {
      std::lock_guard lock(mutex_);
      running_ = false;
    }
    listener_.on_plate_finished(job, plate, final);
  });
}

bool PrinterSession::pause() {
  std::lock_guard lock(mutex_);
  if (!streamer_) return false;
  streamer_->pause();
  return true;
}

bool PrinterSession::resume(printer::ResumeMode mode) {
  std::lock_guard lock(mutex_);
  if (!streamer_) return false;
  streamer_->resume(mode);
  return true;
}

bool PrinterSession::cancel() {
  std::lock_guard lock(mutex_);
  if (!streamer_) return false;
  streamer_->cancel();
  return true;
}

printer::PrintJobState PrinterSession::snapshot() const {
  std::lock_guard lock(mutex_);
  if (streamer_) return streamer_->snapshot();
  return last_state_.value_or(printer::PrintJobState{});
}

nlohmann::json PrinterSession::status() const {
  std::lock_guard lock(mutex_);
  nlohmann::json out;
  out["name"] = config_.name;
  out["port"] = config_.port;
  out["profile"] = config_.profile;
  out["material"] = config_.material;
  out["connected"] = link_ != nullptr && !connecting_;
  out["firmware"] = firmware_.empty() ? nlohmann::json(nullptr) : nlohmann::json(firmware_);
  out["link_error"] = link_error_.empty() ? nlohmann::json(nullptr) : nlohmann::json(link_error_);
  nlohmann::json temperatures = nullptr;
  if (have_temperatures_) {
    const auto hotend = temperatures_.hotend();
    const auto bed = temperatures_.bed();
    temperatures = {{"hotend", {{"actual_c", hotend.current_c}, {"target_c", hotend.target_c}}},
                    {"bed", {{"actual_c", bed.current_c}, {"target_c", bed.target_c}}},
                    {"age_s", nullptr}};
    // How old the last report is: a firmware that stopped reporting shows stale figures.
    if (const auto at = temperatures_.last_report())
      temperatures["age_s"] =
          std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - *at).count() *
                     10) /
          10;
  }
  out["temperatures"] = temperatures;
  return out;
}

void PrinterSession::stop_simulator() {
  if (sim_) sim_->stop();
}

std::filesystem::path PrinterSession::simulator_trace() const {
  return sim_ ? sim_->trace_path() : std::filesystem::path();
}

}  // namespace zipfab::daemon
