// Daemon: zipfabd itself — the event loop, the jobs and their journals, one queue and session per
// printer, the worker thread that prepares jobs, the control socket and systemd notification.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "daemon/control_server.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/http_server.hpp"
#include "daemon/job.hpp"
#include "daemon/job_journal.hpp"
#include "daemon/job_preparer.hpp"
#include "daemon/job_queue.hpp"
#include "daemon/journal_salvage.hpp"
#include "daemon/printer_session.hpp"
#include "daemon/rpc_methods.hpp"
#include "daemon/systemd_notifier.hpp"

namespace zipfab::daemon {

class Daemon : public PrinterSessionListener {
 public:
  explicit Daemon(DaemonConfig config);
  ~Daemon() override;

  // Rebuilds the jobs from their journals, opens the control socket, tells systemd it is ready
  // and runs until SIGTERM or SIGINT. Returns the exit code.
  int run();

  // Every printer's profiles can be loaded (InputError naming the config file, line and printer).
  static void validate(const DaemonConfig& config);

 private:
  // Start-up.
  void recover_jobs();
  void recover_job(JobEntry& entry);
  // A job whose journal was damaged: failed, naming the line and the kept file.
  void fail_damaged(JobEntry& entry, const JournalDamage& damage);
  void load_bed_state();
  void set_bed_clear(const std::string& printer, bool clear);

  // The journal: every change goes through record().
  nlohmann::json record(JobEntry& entry, const std::string& type, JobStatus state,
                        nlohmann::json fields = nlohmann::json::object(), bool durable = true);
  void push_status(const std::string& printer);

  // The queue.
  void prepare(JobEntry& entry);
  void on_prepared(long long id, PreparedJob prepared);
  // A design whose build has no prints is done once its artifacts are written.
  void finish_without_prints(JobEntry& entry);
  void on_prepare_failed(long long id, const std::string& message);
  void schedule();
  void wait_for_printer(JobEntry& entry, const std::string& problem);
  std::filesystem::path manifest_of(const JobEntry& entry, int plate) const;
  void start_plate(JobEntry& entry, int plate, std::optional<printer::ResumePoint> resume,
                   bool cancel_when_parked = false,
                   printer::ResumeMode mode = printer::ResumeMode::normal);
  static printer::ResumePoint resume_point_of(const Job& job);

  // PrinterSessionListener (event loop thread).
  void on_plate_layer(long long job, int plate, const printer::PrintJobState& state) override;
  void on_plate_paused(long long job, int plate, const printer::PauseEvent& event) override;
  void on_plate_resumed(long long job, int plate, const printer::ResumeEvent& event) override;
  void on_plate_message(long long job, int plate, const std::string& text) override;
  void on_plate_link(long long job, int plate, const std::string& event,
                     const nlohmann::json& fields) override;
  void on_plate_finished(long long job, int plate, const printer::PrintJobState& state) override;

  // The control socket's methods: one table (daemon/rpc_methods.hpp), filled by the file of
  // each area (daemon/rpc_printers.cpp, daemon/rpc_jobs.cpp).
  void register_methods();
  void register_printer_methods();
  void register_job_methods();
  nlohmann::json dispatch(const RpcCall& call);
  nlohmann::json daemon_info(const RpcCall& call);
  nlohmann::json printers_list(const RpcCall& call);
  nlohmann::json printer_status(const RpcCall& call);
  nlohmann::json printer_status_of(const std::string& printer);
  static nlohmann::json profiles_list(const RpcCall& call);
  nlohmann::json bed_size_of(const std::string& printer);
  nlohmann::json job_submit(const RpcCall& call);
  nlohmann::json job_list(const RpcCall& call);
  nlohmann::json job_get(const RpcCall& call);
  nlohmann::json job_pause(const RpcCall& call);
  nlohmann::json job_resume(const RpcCall& call);
  nlohmann::json job_cancel(const RpcCall& call);
  JobEntry& job_param(const RpcCall& call);  // "job", else the active job of "printer"
  std::string printer_param(const RpcCall& call, bool required);
  nlohmann::json job_json(JobEntry& entry);
  const std::string& mesh_of(JobEntry& entry);

  // Stopping.
  void begin_stop();
  void start_http();
  void finish_stop();
  void tick();
  // One tick's work; true when a stop may finish (no plate is printing, or the deadline passed).
  bool tick_step(std::chrono::steady_clock::time_point now);

  // The worker thread: preparing jobs (slicing) off the event loop.
  void worker_loop();
  void post_work(std::function<void()> work);
  // Posts `work` to the event loop; an exception it throws is logged with `what`.
  void post_contained(std::string what, std::function<void()> work);

  DaemonConfig config_;
  boost::asio::io_context io_;
  boost::asio::signal_set signals_;
  boost::asio::steady_timer tick_timer_;
  RpcMethods methods_;
  std::unique_ptr<ControlServer> server_;
  std::unique_ptr<HttpServer> http_;  // when the configuration has http:
  SystemdNotifier notifier_;
  JobQueue jobs_;
  std::map<std::string, std::unique_ptr<PrinterSession>> sessions_;
  std::map<std::string, bool> bed_clear_;
  std::map<std::string, nlohmann::json> bed_size_mm_;  // printer -> [width, depth] or null
  std::chrono::steady_clock::time_point started_;
  std::chrono::steady_clock::time_point last_watchdog_{};
  std::chrono::steady_clock::time_point stop_deadline_{};
  bool stopping_ = false;
  int exit_code_ = 0;

  std::mutex work_mutex_;
  std::condition_variable work_ready_;
  std::deque<std::function<void()>> work_;
  bool work_stop_ = false;
  std::thread worker_;
};

}  // namespace zipfab::daemon
