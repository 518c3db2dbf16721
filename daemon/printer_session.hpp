// PrinterSession: one configured printer: its port (device, USB serial number or simulator), the
// open link, and the streamer thread of the plate it prints. Everything it reports reaches the
// daemon on the event loop's thread.
#pragma once

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "daemon/daemon_config.hpp"
#include "daemon/sim_process.hpp"
#include "printer/link.hpp"
#include "printer/print_job_state.hpp"
#include "printer/streamer.hpp"
#include "printer/temperature_tracker.hpp"

namespace zipfab::daemon {

// One plate to stream.
struct PlateRun {
  long long job = 0;
  int plate = 0;
  std::filesystem::path gcode;
  std::filesystem::path manifest;  // the plate's settings (JobPreparer::plate_settings)
  // Set when the job paused before the daemon restarted: the streamer starts parked and resumes
  // at once (the operator has just confirmed).
  std::optional<printer::ResumePoint> resume_point;
  // With resume_point: the operator cancelled the restored pause. Once the printer is found
  // parked the streamer runs the cancel G-code (heaters off) instead of resuming.
  bool cancel_when_parked = false;
  // With resume_point: how the operator confirmed it (zipfab resume --reheat / --rehome).
  printer::ResumeMode resume_mode = printer::ResumeMode::normal;
  // Called on the streamer's thread for every acknowledged file line (the progress record).
  std::function<void(std::uint64_t line, int layer, std::uint64_t acked)> on_acked;
};

// What the session reports, always called on the io_context's thread.
class PrinterSessionListener {
 public:
  virtual ~PrinterSessionListener() = default;
  virtual void on_plate_layer(long long job, int plate, const printer::PrintJobState& state) = 0;
  // Also again for the same pause when the parked printer needs attention (event.attention).
  virtual void on_plate_paused(long long job, int plate, const printer::PauseEvent& event) = 0;
  // A resume got past its checks; event.timers_restored is what it sent to restore the timers.
  virtual void on_plate_resumed(long long job, int plate, const printer::ResumeEvent& event) = 0;
  virtual void on_plate_message(long long job, int plate, const std::string& text) = 0;
  // What the link did that the journal keeps: "window" (the streamer changed its window) and
  // "stray-command" (an ok for a line zipfabd never numbered); `fields` are the event's.
  virtual void on_plate_link(long long job, int plate, const std::string& event,
                             const nlohmann::json& fields) = 0;
  // The plate's print ended (done, cancelled, failed, interrupted); `state.message` says why.
  virtual void on_plate_finished(long long job, int plate, const printer::PrintJobState& state) = 0;
};

class PrinterSession {
 public:
  PrinterSession(boost::asio::io_context& io, PrinterConfig config,
                 const std::filesystem::path& state_dir, PrinterSessionListener& listener);
  ~PrinterSession();
  PrinterSession(const PrinterSession&) = delete;
  PrinterSession& operator=(const PrinterSession&) = delete;

  // Starts the plate on the streamer thread (opens the port first when it is not open).
  // Only when !busy().
  void start_plate(PlateRun run);
  bool busy() const;
  // Opens the port for the plate whose manifest is given, unless it is open: why it cannot be
  // opened (a missing device or USB serial number, permissions), else nullopt. A `sim` printer's
  // simulator is started by the streamer thread instead. Only when !busy().
  std::optional<std::string> open_port(const std::filesystem::path& manifest);

  // Thread-safe requests to the running streamer; false when nothing is streaming.
  bool pause();
  bool resume(printer::ResumeMode mode = printer::ResumeMode::normal);
  bool cancel();

  // For printer.status: state, port, firmware, temperatures (thread-safe).
  nlohmann::json status() const;
  printer::PrintJobState snapshot() const;
  const PrinterConfig& config() const { return config_; }

  // A clean daemon stop: SIGTERM to the simulator of a `port: sim` printer (a paused job's
  // simulator is left running by the daemon so that it can resume after a restart).
  void stop_simulator();
  // The simulator's trace file ("" for a real printer).
  std::filesystem::path simulator_trace() const;

 private:
  class Observer;
  void stream(PlateRun run);  // the streamer thread
  std::string resolve_port();
  printer::Link* open_link(int baud);  // resolves the port and keeps the link (throws)
  void post(std::function<void()> work);

  boost::asio::io_context& io_;
  PrinterConfig config_;
  std::filesystem::path state_dir_;
  PrinterSessionListener& listener_;
  std::unique_ptr<SimProcess> sim_;

  mutable std::mutex mutex_;  // guards the fields below
  std::unique_ptr<printer::Link> link_;
  printer::Streamer* streamer_ = nullptr;
  std::optional<printer::PrintJobState> last_state_;
  printer::TemperatureTracker temperatures_;
  bool have_temperatures_ = false;
  std::string firmware_;
  std::string link_error_;
  bool running_ = false;
  bool connecting_ = false;
  std::thread thread_;
};

}  // namespace zipfab::daemon
