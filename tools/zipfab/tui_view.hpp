// TuiView: the ncurses screen of `zipfab tui`: a panel per printer, the wait banner, recent
// events, the key line and the prompt. It draws a TuiModel; it decides nothing.
#pragma once

#include <deque>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace zipfab::cli {

struct TuiPrinter {
  nlohmann::json status;  // printer.status result
  std::string mesh;       // the mesh its job pauses for ("" unknown)
};

struct TuiModel {
  std::string socket_path;
  bool connected = false;
  std::vector<TuiPrinter> printers;
  std::size_t selected = 0;        // the printer the keys act on
  std::deque<std::string> events;  // newest last
  std::string prompt;              // a question waiting for y/n ("" none)
  std::string message;             // the last action's outcome
};

class TuiView {
 public:
  static constexpr std::size_t max_events = 10;

  // Takes over the terminal (initscr); the destructor gives it back (endwin).
  TuiView();
  ~TuiView();
  TuiView(const TuiView&) = delete;
  TuiView& operator=(const TuiView&) = delete;

  void draw(const TuiModel& model);
  // The next key without waiting (ncurses ERR when none; KEY_RESIZE after a resize).
  int read_key();

 private:
  struct Styles {
    int highlight = 0;  // the wait banner and the prompt
    int alert = 0;      // disconnected, a port that does not open
    int header = 0;     // a printer's title line
  };
  Styles styles() const;
  int put_wrapped(int row, int last_row, const std::string& text, int attributes);
  // A printer's panel from `row`; returns the row after it. `banner_key` (the printer the keys
  // act on): set to the key its banner asks for.
  int draw_printer(int row, int last_row, const TuiModel& model, std::size_t index,
                   std::string* banner_key);
  int draw_job(int row, const nlohmann::json& job);  // the job line and the progress line
  bool colors_ = false;
};

}  // namespace zipfab::cli
