// What the operator reads: durations, progress bars, temperatures, waits and journal events in
// words. Shared by `zipfab status`, `log`, `resume` and the TUI so they say the same things.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace zipfab::cli {

// Lenient readers of the daemon's JSON: the fallback for a missing key, null or another type.
double json_number(const nlohmann::json& object, const char* key, double fallback = 0);
long long json_integer(const nlohmann::json& object, const char* key, long long fallback = 0);
std::string json_text(const nlohmann::json& object, const char* key);
// object[key], or null.
const nlohmann::json& json_member(const nlohmann::json& object, const char* key);

// "12 s", "4 min 10 s", "1 h 05 min"; "--" for a negative or unknown duration.
std::string duration_text(double seconds);
// "[########............]" for 40 % at width 20.
std::string progress_bar(double percent, int width = 20);
// {actual_c, target_c} → "215/215 °C"; a heater that is off: "24 °C off"; missing: "-".
std::string temperature_text(const nlohmann::json& sensor);
// A protocol time ("2026-12-15T05:01:02.345Z") in local time: "2026-12-15 06:01:02"; "-" if null.
std::string local_time_text(const nlohmann::json& utc_time);
// The same, time of day only: "06:01:02".
std::string local_clock_text(const nlohmann::json& utc_time);
// {uid, name, ...} → "alice (uid 1000)".
std::string user_text(const nlohmann::json& user);

// The mesh a job pauses for: its "mesh" (the plates' mesh profile), else options.mesh (job.get
// result); "" when unknown.
std::string mesh_name(const nlohmann::json& job);

// A printer.status job (or job.get result) is waiting for the operator: the confirmation it
// needs ("mesh-placed", "bed-cleared", "resume"), else nullopt.
std::optional<std::string> confirmation_needed(const nlohmann::json& job);

// printer.status → "[####....] plate 1/2  layer 12/40  30.0 %  ETA 4 min 10 s  hotend 215/215 °C
// bed 60/60 °C  printing" (the job's part; empty without a job).
std::string job_progress_line(const nlohmann::json& printer_status);
// What a waiting job needs, for `zipfab status`: "paused: lay the mesh M over plate 2 and pull it
// taut — run `zipfab resume`"; "" when it is not waiting.
std::string waiting_text(const nlohmann::json& job, const std::string& mesh);
// printer.status job.link → "link: ping-pong window, 12 resend requests, 1 stray acknowledgement
// (1 ran a command)"; without a live link only the strays (or "").
std::string link_line(const nlohmann::json& link);
// The TUI's banner: "PLATE 2: LAY THE MESH M OVER THE PART, pull it taut, then press M to
// confirm mesh placed"; "" when the job is not waiting for the mesh or the bed.
std::string banner_text(const nlohmann::json& job, const std::string& mesh);
// `zipfab resume`'s question for a job (job.get result) and its confirmation, e.g. "Mesh placed
// and taut over plate 2? [y/N] ".
std::string resume_question(const nlohmann::json& job, const std::string& confirmation);
// "plate 1, layer 12/40" (or "plate 1" before its first layer).
std::string plate_layer_text(const nlohmann::json& job);

// `zipfab status`: one printer's block (name and state line, then indented job lines).
std::vector<std::string> printer_block(const nlohmann::json& printer_status,
                                       const std::string& mesh);

// A job's artifacts (job.get result: files that are not printed, to cut, bend or read before
// the first plate): "artifacts in DIR:" and one "  FILE  ROLE  DESCRIPTION" line each; none
// without artifacts.
std::vector<std::string> artifact_lines(const nlohmann::json& job);

// A journal event's interesting fields: "mesh at layer 2, Z 0.900 (X 120.000 Y 100.000)",
// "mesh-placed by alice (uid 1000) after 42 s".
std::string event_words(const nlohmann::json& event);
// "2026-12-15 06:01:02  paused      mesh at layer 2, ..." (clock_only: "06:01:02  job 7  ...").
std::string event_line(const nlohmann::json& event, bool clock_only = false);

// A table with a header row; columns two spaces apart, the last one not padded.
std::string table_text(const std::vector<std::vector<std::string>>& rows);

// Final job states: done, cancelled, failed, interrupted.
bool is_final_status(const std::string& status);

}  // namespace zipfab::cli
