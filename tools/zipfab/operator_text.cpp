#include "tools/zipfab/operator_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "daemon/utc_time.hpp"

namespace zipfab::cli {

namespace {

using Json = nlohmann::json;

double number(const Json& object, const char* key, double fallback = 0) {
  return json_number(object, key, fallback);
}
long long integer(const Json& object, const char* key, long long fallback = 0) {
  return json_integer(object, key, fallback);
}
std::string text(const Json& object, const char* key) {
  return json_text(object, key);
}
const Json& member(const Json& object, const char* key) {
  return json_member(object, key);
}

// printer.status jobs carry plates as a count; job.get results as a list plus plates_total.
long long plates_total(const Json& job) {
  const Json& plates = member(job, "plates");
  if (plates.is_number()) return plates.get<long long>();
  if (job.contains("plates_total")) return integer(job, "plates_total");
  return plates.is_array() ? static_cast<long long>(plates.size()) : 0;
}

long long current_layer(const Json& job) {
  if (member(job, "layer").is_number()) return integer(job, "layer");
  return integer(member(job, "progress"), "last_acked_layer", -1);
}

long long layers_total(const Json& job) {
  if (member(job, "layers").is_number()) return integer(job, "layers");
  return integer(member(job, "progress"), "layers");
}

double percent_of(const Json& job) {
  if (member(job, "percent").is_number()) return number(job, "percent");
  return number(member(job, "progress"), "percent");
}

std::string fixed3(double value) {
  return fmt::format("{:.3f}", value);
}

std::string plate_of(const Json& event) {
  return member(event, "plate").is_number() ? fmt::format("plate {}", integer(event, "plate"))
                                            : std::string();
}

std::string local_time_with(const Json& utc_time, const char* format) {
  if (!utc_time.is_string()) return "-";
  auto unix_s = daemon::parse_utc_time(utc_time.get<std::string>());
  if (!unix_s) return utc_time.get<std::string>();
  auto seconds = static_cast<std::time_t>(std::floor(*unix_s));
  std::tm local{};
  localtime_r(&seconds, &local);
  char buffer[64];
  std::size_t n = std::strftime(buffer, sizeof buffer, format, &local);
  return std::string(buffer, n);
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const auto& part : parts) {
    if (part.empty()) continue;
    if (!out.empty()) out += separator;
    out += part;
  }
  return out;
}

}  // namespace

double json_number(const Json& object, const char* key, double fallback) {
  if (!object.is_object()) return fallback;
  auto item = object.find(key);
  return item != object.end() && item->is_number() ? item->get<double>() : fallback;
}

long long json_integer(const Json& object, const char* key, long long fallback) {
  if (!object.is_object()) return fallback;
  auto item = object.find(key);
  return item != object.end() && item->is_number() ? item->get<long long>() : fallback;
}

std::string json_text(const Json& object, const char* key) {
  if (!object.is_object()) return {};
  auto item = object.find(key);
  return item != object.end() && item->is_string() ? item->get<std::string>() : std::string();
}

const Json& json_member(const Json& object, const char* key) {
  static const Json null_json;
  if (!object.is_object()) return null_json;
  auto item = object.find(key);
  return item != object.end() ? *item : null_json;
}

std::string duration_text(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
  auto total = static_cast<long long>(seconds + 0.5);
  if (total >= 3600) return fmt::format("{} h {:02} min", total / 3600, total / 60 % 60);
  if (total >= 60) return fmt::format("{} min {} s", total / 60, total % 60);
  return fmt::format("{} s", total);
}

std::string progress_bar(double percent, int width) {
  width = std::max(1, width);
  double clamped = std::clamp(std::isfinite(percent) ? percent : 0.0, 0.0, 100.0);
  int filled = static_cast<int>(clamped * width / 100.0);
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(width - filled), '.') + "]";
}

std::string temperature_text(const Json& sensor) {
  if (!sensor.is_object() || !member(sensor, "actual_c").is_number()) return "-";
  double actual = number(sensor, "actual_c");
  double target = number(sensor, "target_c");
  if (target <= 0) return fmt::format("{:.0f} °C off", actual);
  return fmt::format("{:.0f}/{:.0f} °C", actual, target);
}

std::string local_time_text(const Json& utc_time) {
  return local_time_with(utc_time, "%Y-%m-%d %H:%M:%S");
}

std::string local_clock_text(const Json& utc_time) {
  return local_time_with(utc_time, "%H:%M:%S");
}

std::string user_text(const Json& user) {
  if (!user.is_object()) return "someone";
  std::string name = text(user, "name");
  // A web client is known by its API key's name (docs/web.md).
  if (text(user, "via") == "web") return (name.empty() ? "someone" : name) + " (web key)";
  if (!member(user, "uid").is_number()) return name.empty() ? "someone" : name;
  if (name.empty()) return fmt::format("uid {}", integer(user, "uid"));
  return fmt::format("{} (uid {})", name, integer(user, "uid"));
}

std::string mesh_name(const Json& job) {
  // zipfabd names the mesh the plates were sliced with; older replies only the job's option.
  if (auto name = text(job, "mesh"); !name.empty()) return name;
  return text(member(job, "options"), "mesh");
}

std::optional<std::string> confirmation_needed(const Json& job) {
  if (!job.is_object()) return std::nullopt;
  if (job.contains("confirm")) {
    const Json& confirm = job["confirm"];
    return confirm.is_string() ? std::optional(confirm.get<std::string>()) : std::nullopt;
  }
  std::string status = text(job, "status");
  std::string reason = text(job, "pause_reason");
  if (status == "awaiting-bed-clear") return "bed-cleared";
  if (status != "paused") return std::nullopt;
  if (reason == "mesh") return "mesh-placed";
  return "resume";
}

std::string plate_layer_text(const Json& job) {
  std::string out = fmt::format("plate {}", integer(job, "plate"));
  long long layer = current_layer(job);
  long long layers = layers_total(job);
  if (layer >= 0 && layers > 0) out += fmt::format(", layer {}/{}", layer, layers);
  return out;
}

std::string job_progress_line(const Json& printer_status) {
  const Json& job = member(printer_status, "job");
  if (!job.is_object()) return {};
  double percent = percent_of(job);
  long long layers = layers_total(job);
  std::string layer_part =
      layers > 0 ? fmt::format("layer {}/{}", std::max(0LL, current_layer(job)), layers)
                 : std::string("layer -");
  const Json& eta = member(job, "eta_s");
  std::string eta_part = eta.is_number() ? duration_text(eta.get<double>()) : "--";
  const Json& temperatures = member(printer_status, "temperatures");
  std::string status = text(job, "status");
  std::string reason = text(job, "pause_reason");
  if (status == "paused" && !reason.empty()) status += " (" + reason + ")";
  // Figures older than two poll intervals say how old they are.
  const Json& age = member(temperatures, "age_s");
  const std::string age_part = age.is_number() && age.get<double>() > 10
                                   ? fmt::format(" ({:.0f} s old)", age.get<double>())
                                   : std::string();
  return fmt::format("{} plate {}/{}  {}  {:.1f} %  ETA {}  hotend {}  bed {}{}  {}",
                     progress_bar(percent), std::max(1LL, integer(job, "plate")),
                     std::max(1LL, plates_total(job)), layer_part, percent, eta_part,
                     temperature_text(member(temperatures, "hotend")),
                     temperature_text(member(temperatures, "bed")), age_part, status);
}

std::string waiting_text(const Json& job, const std::string& mesh) {
  auto confirm = confirmation_needed(job);
  if (!confirm) return {};
  long long plate = std::max(1LL, integer(job, "plate"));
  if (std::string attention = text(job, "attention"); !attention.empty())
    return "paused, needs attention: " + attention;
  std::string mesh_words = mesh.empty() ? "the mesh" : "the mesh " + mesh;
  if (*confirm == "mesh-placed") {
    return fmt::format("paused: lay {} over plate {} and pull it taut — run `zipfab resume`",
                       mesh_words, plate);
  }
  if (*confirm == "bed-cleared") {
    return fmt::format("waiting: clear the bed for plate {} of {} — run `zipfab resume`", plate,
                       std::max(1LL, plates_total(job)));
  }
  std::string reason = text(job, "pause_reason");
  std::string message = text(job, "pause_message");
  if (message.empty()) message = text(job, "message");
  if (reason == "printer-not-responding") {
    return fmt::format(
        "paused: the printer stopped responding{} — check it, then run "
        "`zipfab resume`",
        message.empty() ? std::string() : " (" + message + ")");
  }
  if (reason == "stray-command") {
    return "paused: the printer ran a line zipfab did not number (a move may have run out of "
           "order) — look at the part, then run `zipfab resume` or `zipfab cancel`";
  }
  return "paused by the operator — run `zipfab resume`";
}

std::string banner_text(const Json& job, const std::string& mesh) {
  auto confirm = confirmation_needed(job);
  if (!confirm) return {};
  long long plate = std::max(1LL, integer(job, "plate"));
  if (*confirm == "mesh-placed") {
    return fmt::format(
        "PLATE {}: LAY THE MESH {}OVER THE PART, pull it taut, then press M to confirm mesh "
        "placed",
        plate, mesh.empty() ? std::string() : mesh + " ");
  }
  if (*confirm == "bed-cleared") {
    if (plate > 1) {
      return fmt::format(
          "PLATE {} DONE: CLEAR THE BED for plate {} of {}, then press B to confirm bed cleared",
          plate - 1, plate, std::max(1LL, plates_total(job)));
    }
    return "BEFORE PLATE 1: CLEAR THE BED, then press B to confirm bed cleared";
  }
  return {};
}

std::string resume_question(const Json& job, const std::string& confirmation) {
  long long plate = std::max(1LL, integer(job, "plate"));
  if (confirmation == "mesh-placed") {
    return fmt::format("Mesh placed and taut over plate {}? [y/N] ", plate);
  }
  if (confirmation == "bed-cleared") {
    return fmt::format("Bed clear for plate {} of {}? [y/N] ", plate,
                       std::max(1LL, plates_total(job)));
  }
  return fmt::format("Resume printing job {}? [y/N] ", integer(job, "id"));
}

std::string link_line(const Json& link) {
  if (!link.is_object()) return {};
  long long strays = integer(link, "stray_acks");
  long long ran = integer(link, "stray_commands");
  std::string stray_text = strays == 0
                               ? "no stray acknowledgement"
                               : fmt::format("{} stray acknowledgement{} ({} ran a command)",
                                             strays, strays == 1 ? "" : "s", ran);
  if (!member(link, "window").is_string()) return strays == 0 ? std::string() : stray_text;
  const Json& starved = member(link, "planner_starved_s");
  const std::string planner_text =
      starved.is_number() ? fmt::format(", planner starved {:.1f} s", starved.get<double>())
                          : std::string();
  const long long arcs = integer(link, "arcs_as_lines");
  const std::string arcs_text =
      arcs > 0 ? fmt::format(", {} arcs sent as lines (Cap:ARCS:0)", arcs) : std::string();
  return fmt::format("link: {} window, {} resend requests, {}{}{}", text(link, "window"),
                     integer(link, "resend_requests"), stray_text, planner_text, arcs_text);
}

std::vector<std::string> printer_block(const Json& printer_status, const std::string& mesh) {
  std::vector<std::string> lines;
  std::string head =
      fmt::format("{}  {}", text(printer_status, "name"), text(printer_status, "state"));
  std::string firmware = text(printer_status, "firmware");
  if (!firmware.empty()) head += "  (" + firmware + ")";
  lines.push_back(head);
  // Why the port would not open (unplugged, off, no permission): jobs wait until it does.
  if (std::string error = text(printer_status, "link_error");
      !error.empty() && text(printer_status, "state") == "offline")
    lines.push_back("  " + error);
  const Json& job = member(printer_status, "job");
  if (!job.is_object()) {
    const Json& temperatures = member(printer_status, "temperatures");
    bool clear =
        member(printer_status, "bed_clear").is_boolean() && printer_status["bed_clear"].get<bool>();
    lines.push_back(fmt::format("  no job  bed {}  hotend {}  bed {}",
                                clear ? "clear" : "not known clear",
                                temperature_text(member(temperatures, "hotend")),
                                temperature_text(member(temperatures, "bed"))));
    return lines;
  }
  lines.push_back(fmt::format("  job {} {}", integer(job, "id"), text(job, "name")));
  lines.push_back("  " + job_progress_line(printer_status));
  if (std::string link = link_line(member(job, "link")); !link.empty())
    lines.push_back("  " + link);
  std::string waiting = waiting_text(job, mesh);
  if (!waiting.empty()) lines.push_back("  " + waiting);
  return lines;
}

std::vector<std::string> artifact_lines(const Json& job) {
  const Json& artifacts = member(job, "artifacts");
  if (!artifacts.is_array() || artifacts.empty()) return {};
  std::vector<std::string> lines = {fmt::format("artifacts in {}:", text(job, "artifacts_dir"))};
  std::vector<std::vector<std::string>> rows;
  std::size_t file_width = 0, role_width = 0;
  for (const auto& artifact : artifacts) {
    rows.push_back({std::filesystem::path(text(artifact, "file")).filename().string(),
                    text(artifact, "role"), text(artifact, "description")});
    file_width = std::max(file_width, rows.back()[0].size());
    role_width = std::max(role_width, rows.back()[1].size());
  }
  for (const auto& row : rows)
    lines.push_back(
        fmt::format("  {:<{}}  {:<{}}  {}", row[0], file_width, row[1], role_width, row[2]));
  return lines;
}

namespace {

std::string submitted_words(const Json& event) {
  const Json& options = member(event, "options");
  std::string mesh = text(options, "mesh");
  std::string material = text(options, "material");
  return join({fmt::format("{} {} on {} by {}", text(event, "kind"), text(event, "input"),
                           text(event, "printer"), user_text(member(event, "user"))),
               mesh.empty() ? "" : "mesh " + mesh, material.empty() ? "" : "material " + material},
              ", ");
}

std::string prepared_words(const Json& event) {
  std::vector<std::string> parts;
  const Json& plates = member(event, "plates");
  if (plates.is_array() && plates.empty()) parts.push_back("nothing to print");
  if (plates.is_array()) {
    for (const auto& plate : plates) {
      std::string mesh_part;
      if (member(plate, "mesh_pause_after_layer").is_number()) {
        mesh_part = fmt::format(", mesh after layer {}", integer(plate, "mesh_pause_after_layer"));
      }
      parts.push_back(fmt::format("plate {}: {} layers{}, {}, {:.1f} g", integer(plate, "number"),
                                  integer(plate, "layers"), mesh_part,
                                  duration_text(number(plate, "estimated_time_s")),
                                  number(plate, "filament_g")));
    }
  }
  const Json& artifacts = member(event, "artifacts");
  if (artifacts.is_array() && !artifacts.empty()) {
    std::vector<std::string> files;
    for (const auto& artifact : artifacts)
      files.push_back(fmt::format("{} ({})", text(artifact, "file"), text(artifact, "role")));
    parts.push_back(fmt::format("{} artifact{}: {}", artifacts.size(),
                                artifacts.size() == 1 ? "" : "s", join(files, ", ")));
  }
  // A mesh job's repair: "repaired: welded 8 vertices, ...".
  if (std::string repair = text(member(event, "mesh_repair"), "summary"); !repair.empty())
    parts.push_back(repair);
  return join(parts, "; ");
}

std::string paused_words(const Json& event) {
  const Json& position = member(event, "position");
  long long layer = integer(event, "layer", -1);
  std::string out = layer >= 0 ? fmt::format("{} at layer {}, Z {}", text(event, "reason"), layer,
                                             fixed3(number(event, "z")))
                               : fmt::format("{} before the first layer", text(event, "reason"));
  if (position.is_object()) {
    out +=
        fmt::format(" (X {} Y {})", fixed3(number(position, "x")), fixed3(number(position, "y")));
  }
  std::string message = text(event, "message");
  if (text(event, "reason") != "mesh" && !message.empty()) out += ": " + message;
  if (std::string attention = text(event, "attention"); !attention.empty())
    out += "; needs attention: " + attention;
  return out;
}

}  // namespace

std::string event_words(const Json& event) {
  std::string type = text(event, "event");
  if (type == "submitted") return submitted_words(event);
  if (type == "prepared") return prepared_words(event);
  if (type == "awaiting-bed-clear") {
    return fmt::format("clear the bed for plate {}", integer(event, "plate"));
  }
  if (type == "confirmed") {
    return fmt::format("{} by {} after {}", text(event, "kind"), user_text(member(event, "user")),
                       duration_text(number(event, "wait_s")));
  }
  if (type == "started") {
    return fmt::format("plate {}: {} layers, {} commands", integer(event, "plate"),
                       integer(event, "layers"), integer(event, "commands"));
  }
  if (type == "layer") {
    return fmt::format("plate {} layer {}/{}", integer(event, "plate"), integer(event, "layer"),
                       integer(event, "layers"));
  }
  if (type == "paused") return paused_words(event);
  if (type == "window") {
    return fmt::format("plate {}: {} window ({})", integer(event, "plate"), text(event, "window"),
                       text(event, "reason"));
  }
  if (type == "stray-command") return text(event, "message");
  if (type == "requested") {
    return fmt::format("{} by {}", text(event, "action"), user_text(member(event, "user")));
  }
  if (type == "resends") {
    return fmt::format("plate {}: {} resend requests, {} lines resent, {} timeouts",
                       integer(event, "plate"), integer(event, "resend_requests"),
                       integer(event, "lines_resent"), integer(event, "timeouts"));
  }
  if (type == "cancelled") {
    return join({"by " + user_text(member(event, "user")), plate_of(event),
                 member(event, "last_acked_layer").is_number()
                     ? fmt::format("layer {}", integer(event, "last_acked_layer"))
                     : ""},
                ", ");
  }
  if (type == "failed" || type == "interrupted" || type == "error") {
    return join({plate_of(event), text(event, "message"),
                 member(event, "last_acked_layer").is_number()
                     ? fmt::format("at layer {}", integer(event, "last_acked_layer"))
                     : ""},
                ": ");
  }
  if (type == "resumed" || type == "plate-done") return plate_of(event);
  if (type == "requeued" || type == "recovered" || type == "message" ||
      type == "waiting-for-printer") {
    return text(event, "message");
  }
  return {};
}

std::string event_line(const Json& event, bool clock_only) {
  const Json& time = member(event, "time");
  std::string line =
      clock_only ? fmt::format("{}  job {}  {:<10}  {}", local_clock_text(time),
                               integer(event, "job"), text(event, "event"), event_words(event))
                 : fmt::format("{}  {:<10}  {}", local_time_text(time), text(event, "event"),
                               event_words(event));
  line.erase(line.find_last_not_of(' ') + 1);
  return line;
}

std::string table_text(const std::vector<std::vector<std::string>>& rows) {
  auto width_of = [](const std::string& cell) {
    std::size_t count = 0;
    for (unsigned char byte : cell) count += (byte & 0xC0) != 0x80 ? 1 : 0;
    return count;
  };
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], width_of(row[i]));
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      line += row[i];
      if (i + 1 < row.size()) line += std::string(widths[i] - width_of(row[i]) + 2, ' ');
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  return out;
}

bool is_final_status(const std::string& status) {
  return status == "done" || status == "cancelled" || status == "failed" || status == "interrupted";
}

}  // namespace zipfab::cli
