// `zipfab stream FILE.gcode --port PATH --printer NAME`: streams one file without the daemon.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "printer/gcode_source.hpp"
#include "printer/link.hpp"
#include "printer/streamer.hpp"
#include "profiles/profile_loader.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

namespace {

struct StreamOptions {
  std::string file;
  std::string port;
  std::string printer;
  std::string material;
  std::vector<std::string> overrides;
  bool yes = false;
  std::string window = "auto";
  double reply_timeout_s = 0;  // 0: the streamer's default
};

std::atomic<int> interrupt_count{0};
extern "C" void on_interrupt(int) {
  interrupt_count.fetch_add(1);
}

std::string duration_text(double seconds) {
  auto total = static_cast<long long>(seconds + 0.5);
  if (total >= 3600) return fmt::format("{} h {:02} min", total / 3600, total / 60 % 60);
  if (total >= 60) return fmt::format("{} min {:02} s", total / 60, total % 60);
  return fmt::format("{} s", total);
}

// Hands the streamer's events to the main thread, which owns the terminal.
class EventQueue : public printer::StreamerObserver {
 public:
  struct Event {
    std::optional<printer::PauseEvent> pause;
    std::string message;
  };
  void on_paused(const printer::PauseEvent& event) override { push({event, {}}); }
  void on_message(const std::string& text) override { push({std::nullopt, text}); }
  void on_window(const printer::WindowChange& change) override {
    push({std::nullopt,
          fmt::format("window: {} ({})", change.credit ? "credit" : "ping-pong", change.reason)});
  }
  void on_stray(const printer::StrayCommand& stray) override {
    push({std::nullopt, stray.message});
  }
  void on_state(const printer::PrintJobState&) override { wake_.notify_all(); }

  std::optional<Event> wait_for(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, timeout, [&] { return !events_.empty() || done_; });
    if (events_.empty()) return std::nullopt;
    Event event = std::move(events_.front());
    events_.pop_front();
    return event;
  }
  void set_done() {
    std::lock_guard lock(mutex_);
    done_ = true;
    wake_.notify_all();
  }
  bool done() {
    std::lock_guard lock(mutex_);
    return done_ && events_.empty();
  }

 private:
  void push(Event event) {
    std::lock_guard lock(mutex_);
    events_.push_back(std::move(event));
    wake_.notify_all();
  }
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> events_;
  bool done_ = false;
};

profiles::Settings load_settings(const StreamOptions& options) {
  profiles::ProfileLoader loader;
  auto settings = profiles::Settings::defaults();
  profiles::ProfileLoader::apply_file(settings, loader.resolve("printer", options.printer),
                                      profiles::SettingGroup::printer);
  if (!options.material.empty()) {
    profiles::ProfileLoader::apply_file(settings, loader.resolve("material", options.material),
                                        profiles::SettingGroup::material);
  }
  profiles::ProfileLoader::apply_overrides(settings, options.overrides);
  return settings;
}

// The progress line: layer, percent, ETA, temperatures.
class Progress {
 public:
  explicit Progress(bool tty) : tty_(tty) {}

  void show(const printer::PrintJobState& job, const printer::TemperatureTracker& temps,
            double printing_s) {
    double fraction = job.fraction_done();
    std::string eta = "--";
    if (fraction > 0.005 && printing_s > 1) {
      eta = duration_text(printing_s * (1 - fraction) / fraction);
    }
    std::string layer =
        job.layers_total > 0
            ? fmt::format("layer {}/{}", std::max(0, job.current_layer), job.layers_total)
            : std::string("layer -");
    std::string state(printer::to_string(job.state));
    std::string line = fmt::format("{:<9} {:<13} {:5.1f} %  ETA {:<12} {}", state, layer,
                                   fraction * 100, eta, temps.summary());
    if (tty_) {
      constexpr int width = 20;
      int filled = static_cast<int>(fraction * width + 0.5);
      std::string bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
      std::cerr << "\r" << bar << line << "\033[K" << std::flush;
      shown_ = true;
    } else {
      // Plain lines: one per 5 % or per state change, or every 30 s.
      auto now = std::chrono::steady_clock::now();
      int step = static_cast<int>(fraction * 20);
      if (step != last_step_ || job.state != last_state_ ||
          now - last_line_ > std::chrono::seconds(30)) {
        std::cerr << line << "\n";
        last_step_ = step;
        last_state_ = job.state;
        last_line_ = now;
      }
    }
  }
  // Ends the progress line before other text is printed.
  void clear() {
    if (tty_ && shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool tty_;
  bool shown_ = false;
  int last_step_ = -1;
  printer::JobState last_state_ = printer::JobState::idle;
  std::chrono::steady_clock::time_point last_line_{};
};

// Asks on the terminal; true for yes. Cancels the job on end of input or "cancel".
enum class Answer { yes, cancel };
Answer ask(const std::string& question) {
  while (true) {
    std::cerr << question << " [y/N] (or 'cancel') " << std::flush;
    std::string answer;
    if (!std::getline(std::cin, answer) || interrupt_count > 0) {
      std::cerr << "\nzipfab: no answer (end of input): cancelling the job\n";
      return Answer::cancel;
    }
    if (answer == "y" || answer == "Y" || answer == "yes") return Answer::yes;
    if (answer == "cancel") return Answer::cancel;
    std::cerr << "not confirmed; answer y when ready\n";
  }
}

printer::StreamerOptions streamer_options_of(const StreamOptions& options,
                                             const profiles::Settings& settings) {
  auto streamer_options = printer::StreamerOptions::from_settings(settings);
  if (options.window == "ping-pong") {
    streamer_options.window = printer::WindowMode::ping_pong;
  } else if (options.window == "credit") {
    streamer_options.window = printer::WindowMode::credit;
  } else if (options.window != "auto") {
    throw InputError("--window: expected auto, ping-pong or credit, got '" + options.window + "'");
  }
  if (options.reply_timeout_s > 0) {
    streamer_options.reply_timeout_s = options.reply_timeout_s;
    streamer_options.probe_timeout_s = options.reply_timeout_s;
  }
  streamer_options.resume_when_responding = options.yes;
  return streamer_options;
}

// Asks the operator what a pause needs (or answers it for --yes where that is safe) and
// resumes or cancels; true when it cancelled.
bool answer_pause(const printer::PauseEvent& pause, printer::Streamer& streamer, bool yes) {
  if (pause.reason == printer::PauseReason::not_responding) {
    std::cerr << "zipfab: " << pause.message << "\n";
    if (!yes && ask("Resume when the printer answers?") == Answer::cancel) {
      streamer.cancel();
      return true;
    }
    if (!yes) streamer.resume();
    return false;
  }
  if (pause.reason == printer::PauseReason::stray_command && yes) {
    // The part may be spoilt: a person decides (stray_command=warn only warns).
    std::cerr << "zipfab: " << pause.message << "; not resuming without the operator "
              << "(--yes does not answer this; --set stray_command=warn only warns)\n";
    streamer.cancel();
    return true;
  }
  if (pause.attention) {
    // Never a blind resume: --yes does not answer this one.
    const bool rehome = pause.attention->position_lost;
    std::cerr << "zipfab: needs attention: " << pause.attention->message << "\n";
    if (yes) {
      std::cerr << "zipfab: not resuming without the operator (--yes does not answer this)\n";
    } else if (ask(rehome ? "Home X and Y, return to park, reheat and resume?"
                          : "Reheat the bed and the hotend and resume?") == Answer::yes) {
      streamer.resume(rehome ? printer::ResumeMode::rehome : printer::ResumeMode::reheat);
      return false;
    }
    streamer.cancel();
    return true;
  }
  std::cerr << fmt::format(
      "zipfab: paused at layer {} (Z {:.3f}), nozzle parked; recorded X {:.3f} Y {:.3f} Z "
      "{:.3f} E {:.5f}\n  {}\n",
      pause.layer, pause.recorded.z, pause.recorded.x, pause.recorded.y, pause.recorded.z,
      pause.recorded.e, pause.message);
  std::string question = pause.reason == printer::PauseReason::mesh ? "Mesh placed and taut?"
                         : pause.reason == printer::PauseReason::stray_command
                             ? "The part looks right: resume printing?"
                             : "Resume printing?";
  if (yes) {
    std::cerr << question << " yes (--yes)\n";
  } else if (ask(question) != Answer::yes) {
    streamer.cancel();
    return true;
  }
  streamer.resume();
  return false;
}

void print_summary(const printer::PrintJobState& job, const printer::Streamer& streamer,
                   const printer::Link& link, double elapsed) {
  std::cerr << fmt::format(
      "zipfab: {}: {}\n  {} of {} commands acknowledged, {} lines sent ({} re-sent, {} resend "
      "requests, {} probes), {} bytes written in {:.2f} s ({} window at the end, {} of the lines "
      "sent in credit, {} window changes)\n  {} stray acknowledgements ({} ran a command)\n",
      printer::to_string(job.state), job.message, job.commands_acked, job.commands_total,
      job.lines_sent, job.lines_resent, job.resend_requests, job.timeouts, link.bytes_written(),
      elapsed, streamer.credit_window() ? "credit" : "ping-pong", job.lines_sent_credit,
      job.window_switches, job.stray_acks, job.stray_commands);
  if (job.planner_move_oks > 0)
    std::cerr << fmt::format(
        "  planner: {:.1f} s with at most one move planned ({} of {} moves' oks, ADVANCED_OK)\n",
        job.planner_starved_s, job.planner_starved_oks, job.planner_move_oks);
  if (job.arcs_as_lines > 0)
    std::cerr << fmt::format(
        "  arcs: the printer reports Cap:ARCS:0, so {} G2/G3 were sent as the G1 segments Marlin "
        "would cut them into\n",
        job.arcs_as_lines);
}

int run_stream(const StreamOptions& options) {
  const auto settings = load_settings(options);
  const auto streamer_options = streamer_options_of(options, settings);

  // Bad input is found before the port is opened.
  printer::LineProtocol protocol(streamer_options.max_line_bytes);
  const auto scan = printer::GcodeSource::scan(options.file, protocol);

  auto link = printer::Link::open(options.port, static_cast<int>(streamer_options.baud));
  EventQueue events;
  printer::Streamer streamer(*link, settings, streamer_options, &events);
  streamer.prepare(options.file, &scan);

  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  std::string failure;
  std::optional<printer::PrintJobState> result;
  const auto started = std::chrono::steady_clock::now();
  std::thread worker([&] {
    try {
      streamer.connect();
      result = streamer.run();
    } catch (const std::exception& error) {
      failure = error.what();
    }
    events.set_done();
  });

  Progress progress(::isatty(STDERR_FILENO) == 1);
  double printing_s = 0;
  auto last_tick = std::chrono::steady_clock::now();
  int interrupts_seen = 0;
  bool cancelled = false;
  while (!events.done()) {
    auto event = events.wait_for(std::chrono::milliseconds(250));
    auto now = std::chrono::steady_clock::now();
    auto job = streamer.snapshot();
    if (job.state == printer::JobState::printing) {
      printing_s += std::chrono::duration<double>(now - last_tick).count();
    }
    last_tick = now;
    if (interrupt_count > interrupts_seen) {
      interrupts_seen = interrupt_count;
      if (interrupts_seen >= 2) {
        progress.clear();
        std::cerr << "zipfab: interrupted twice: leaving without the cancel sequence; "
                  << job.last_acked_text() << "\n";
        std::_Exit(exit_failure);
      }
      progress.clear();
      std::cerr << "zipfab: cancelling (Ctrl-C again to leave at once)\n";
      streamer.cancel();
      cancelled = true;
    }
    if (event && !event->message.empty()) {
      progress.clear();
      std::cerr << "zipfab: " << event->message << "\n";
    }
    if (event && event->pause && !cancelled) {
      progress.clear();
      cancelled = answer_pause(*event->pause, streamer, options.yes);
      continue;
    }
    progress.show(job, streamer.temperatures(), printing_s);
  }
  worker.join();
  progress.clear();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  if (!failure.empty()) {
    std::cerr << "zipfab: " << failure << "\n";
    return exit_failure;
  }
  const auto& job = *result;
  print_summary(job, streamer, *link,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return job.state == printer::JobState::done ? exit_ok : exit_failure;
}

}  // namespace

void add_stream_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<StreamOptions>();
  auto* command = app.add_subcommand(
      "stream", "Stream one G-code file to a printer (no daemon), pausing for the mesh");
  command->add_option("file", options->file, "The G-code file")->required();
  command->add_option("--port", options->port, "Serial port or pseudo terminal")->required();
  command->add_option("--printer", options->printer, "Printer profile: a name or a YAML file")
      ->required();
  command->add_option("--material", options->material,
                      "Material profile (standby and reheat temperatures)");
  command->add_option("--set", options->overrides, "Override a setting: key=value (repeatable)");
  command->add_flag("-y,--yes", options->yes,
                    "Confirm the mesh pause by itself (scripts), resume when the printer answers");
  command->add_option("--window", options->window,
                      "In-flight window: auto (credit with ADVANCED_OK), ping-pong, credit");
  command->add_option("--reply-timeout", options->reply_timeout_s,
                      "Seconds of silence before an M105 probe (default 6)");
  command->callback([&body, options] { body = [options] { return run_stream(*options); }; });
}

}  // namespace zipfab::cli
