#include "tools/zipfab/tui_view.hpp"

#include <curses.h>
#include <fmt/format.h>

#include <algorithm>
#include <clocale>

#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

constexpr short banner_pair = 1;
constexpr short alert_pair = 2;
constexpr short header_pair = 3;

// UTF-8 characters in `text` (the terminal shows each in one column: ° and — included).
std::size_t columns_of(const std::string& text) {
  std::size_t count = 0;
  for (unsigned char byte : text) count += (byte & 0xC0) != 0x80 ? 1 : 0;
  return count;
}

std::string fit(const std::string& text, int columns) {
  if (columns <= 0) return {};
  int count = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    auto byte = static_cast<unsigned char>(text[i]);
    if ((byte & 0xC0) != 0x80 && ++count > columns) return text.substr(0, i);
  }
  return text;
}

// Word-wraps to `columns`; a word longer than a line is cut.
std::vector<std::string> wrap(const std::string& text, int columns) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    std::string word = text.substr(start, end - start);
    start = end + 1;
    std::string candidate = line.empty() ? word : line + " " + word;
    if (static_cast<int>(columns_of(candidate)) <= columns || line.empty()) {
      line = fit(candidate, columns);
    } else {
      lines.push_back(line);
      line = fit(word, columns);
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void put(int row, int column, const std::string& text, int attributes = A_NORMAL) {
  if (row < 0 || row >= LINES || column >= COLS) return;
  attron(attributes);
  mvaddstr(row, column, fit(text, COLS - column).c_str());
  attroff(attributes);
}

}  // namespace

TuiView::TuiView() {
  std::setlocale(LC_ALL, "");
  set_escdelay(25);
  initscr();
  cbreak();
  noecho();
  keypad(stdscr, TRUE);
  nodelay(stdscr, TRUE);
  curs_set(0);
  if (has_colors()) {
    start_color();
    use_default_colors();
    init_pair(banner_pair, COLOR_BLACK, COLOR_YELLOW);
    init_pair(alert_pair, COLOR_WHITE, COLOR_RED);
    init_pair(header_pair, COLOR_CYAN, -1);
    colors_ = true;
  }
}

TuiView::~TuiView() {
  curs_set(1);
  endwin();
}

int TuiView::read_key() {
  return getch();
}

int TuiView::put_wrapped(int row, int last_row, const std::string& text, int attributes) {
  for (const auto& line : wrap(text, std::max(10, COLS - 4))) {
    if (row > last_row) break;
    std::string padded = " " + line;
    padded += std::string(
        static_cast<std::size_t>(std::max(0, COLS - 3 - static_cast<int>(columns_of(padded)))),
        ' ');
    put(row++, 1, padded, attributes);
  }
  return row;
}

TuiView::Styles TuiView::styles() const {
  Styles styles;
  styles.highlight = colors_ ? (COLOR_PAIR(banner_pair) | A_BOLD) : (A_REVERSE | A_BOLD);
  styles.alert = colors_ ? (COLOR_PAIR(alert_pair) | A_BOLD) : (A_REVERSE | A_BOLD);
  styles.header = colors_ ? (COLOR_PAIR(header_pair) | A_BOLD) : A_BOLD;
  return styles;
}

void TuiView::draw(const TuiModel& model) {
  erase();
  const int key_row = LINES - 2;
  const int prompt_row = LINES - 1;
  const int last_body_row = key_row - 1;
  const Styles style = styles();

  int row = 0;
  put(row++, 0, "zipfab tui — " + model.socket_path, A_BOLD);
  if (!model.connected) {
    row = put_wrapped(row + 1, last_body_row, "zipfabd disconnected — retrying", style.alert);
  }
  std::string banner_key;  // the confirm key the selected printer's banner asks for
  for (std::size_t i = 0; i < model.printers.size() && row <= last_body_row; ++i) {
    const bool acts_on = i == model.selected || model.printers.size() == 1;
    row = draw_printer(row, last_body_row, model, i, acts_on ? &banner_key : nullptr);
  }

  // Recent events fill what is left, newest last.
  if (row + 2 <= last_body_row && !model.events.empty()) {
    ++row;
    put(row++, 0, "recent events", style.header);
    int room = last_body_row - row + 1;
    std::size_t shown = std::min(model.events.size(), static_cast<std::size_t>(std::max(0, room)));
    for (std::size_t i = model.events.size() - shown; i < model.events.size(); ++i) {
      put(row++, 2, model.events[i]);
    }
  }

  std::string keys = "p pause  r resume  c cancel  q quit";
  if (!banner_key.empty()) keys = banner_key + "  " + keys;
  if (model.printers.size() > 1) keys += "  tab next printer";
  put(key_row, 0, keys, A_REVERSE);
  if (!model.prompt.empty()) {
    put(prompt_row, 0, model.prompt, style.highlight);
  } else {
    put(prompt_row, 0, model.message);
  }
  refresh();
}

int TuiView::draw_printer(int row, int last_row, const TuiModel& model, std::size_t index,
                          std::string* banner_key) {
  const Styles style = styles();
  const auto& printer = model.printers[index];
  const auto& status = printer.status;
  bool selected = model.printers.size() > 1 && index == model.selected;
  ++row;
  std::string title = fmt::format("{}{}  {}", selected ? "> " : "", json_text(status, "name"),
                                  json_text(status, "state"));
  std::string firmware = json_text(status, "firmware");
  if (!firmware.empty()) title += "  (" + firmware + ")";
  put(row, 0, std::string(static_cast<std::size_t>(std::max(0, COLS)), '-'), style.header);
  put(row++, 2, " " + title + " ", style.header);
  // Unplugged or switched off: why the port would not open (its jobs wait for it).
  if (std::string error = json_text(status, "link_error");
      !error.empty() && json_text(status, "state") == "offline")
    row = put_wrapped(row, last_row, error, style.alert);
  const auto& job = json_member(status, "job");
  const auto& temperatures = json_member(status, "temperatures");
  std::string temperature_line = "hotend " + temperature_text(json_member(temperatures, "hotend")) +
                                 "   bed " + temperature_text(json_member(temperatures, "bed"));
  if (!job.is_object()) {
    bool clear = json_member(status, "bed_clear").is_boolean() && status["bed_clear"].get<bool>();
    put(row++, 2, "no job   bed " + std::string(clear ? "clear" : "not known clear"));
    put(row++, 2, temperature_line);
    return row;
  }
  row = draw_job(row, job);
  put(row++, 2, temperature_line);
  std::string banner = banner_text(job, printer.mesh);
  if (!banner.empty()) {
    row = put_wrapped(row, last_row, banner, style.highlight);
    if (banner_key) {
      *banner_key = confirmation_needed(job) == std::optional<std::string>("mesh-placed")
                        ? "M mesh placed"
                        : "B bed cleared";
    }
  } else if (auto waiting = waiting_text(job, printer.mesh); !waiting.empty()) {
    // Operator and printer-not-responding pauses: r resumes.
    row = put_wrapped(row, last_row, waiting, A_BOLD);
  }
  return row;
}

int TuiView::draw_job(int row, const nlohmann::json& job) {
  put(row++, 2,
      fmt::format("job {} {}  {}", json_integer(job, "id"), json_text(job, "name"),
                  json_text(job, "status") + (json_text(job, "pause_reason").empty()
                                                  ? std::string()
                                                  : " (" + json_text(job, "pause_reason") + ")")));
  double percent = json_number(job, "percent");
  int bar_width = std::clamp(COLS - 60, 10, 40);
  long long layers = json_integer(job, "layers");
  std::string layer_text =
      layers > 0 ? fmt::format("layer {}/{}", std::max(0LL, json_integer(job, "layer")), layers)
                 : std::string("layer -");
  const auto& eta = json_member(job, "eta_s");
  put(row++, 2,
      fmt::format("{} {:5.1f} %   plate {}/{}   {}   ETA {}", progress_bar(percent, bar_width),
                  percent, std::max(1LL, json_integer(job, "plate")),
                  std::max(1LL, json_integer(job, "plates")), layer_text,
                  eta.is_number() ? duration_text(eta.get<double>()) : std::string("--")));
  return row;
}

}  // namespace zipfab::cli
