#include "daemon/job.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "core/excerpt.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/utc_time.hpp"

namespace zipfab::daemon {

namespace {

using Json = nlohmann::json;

constexpr std::array<std::pair<JobStatus, std::string_view>, 10> kStatusNames{{
    {JobStatus::queued, "queued"},
    {JobStatus::preparing, "preparing"},
    {JobStatus::ready, "ready"},
    {JobStatus::printing, "printing"},
    {JobStatus::paused, "paused"},
    {JobStatus::awaiting_bed_clear, "awaiting-bed-clear"},
    {JobStatus::done, "done"},
    {JobStatus::cancelled, "cancelled"},
    {JobStatus::failed, "failed"},
    {JobStatus::interrupted, "interrupted"},
}};
constexpr std::array<std::pair<PauseReason, std::string_view>, 5> kReasonNames{{
    {PauseReason::none, "none"},
    {PauseReason::mesh, "mesh"},
    {PauseReason::operator_request, "operator"},
    {PauseReason::printer_not_responding, "printer-not-responding"},
    {PauseReason::stray_command, "stray-command"},
}};
constexpr std::array<std::pair<Confirmation, std::string_view>, 3> kConfirmationNames{{
    {Confirmation::mesh_placed, "mesh-placed"},
    {Confirmation::bed_cleared, "bed-cleared"},
    {Confirmation::resume, "resume"},
}};
constexpr std::array<std::pair<JobKind, std::string_view>, 3> kKindNames{{
    {JobKind::design, "design"},
    {JobKind::stl, "stl"},
    {JobKind::gcode, "gcode"},
}};

template <typename Enum, std::size_t N>
std::string_view name_of(const std::array<std::pair<Enum, std::string_view>, N>& names,
                         Enum value) {
  for (const auto& [item, name] : names)
    if (item == value) return name;
  return "?";
}

template <typename Enum, std::size_t N>
std::optional<Enum> value_of(const std::array<std::pair<Enum, std::string_view>, N>& names,
                             std::string_view text) {
  for (const auto& [item, name] : names)
    if (name == text) return item;
  return std::nullopt;
}

// The event's "time" as unix seconds (0 if absent or not a time).
double event_time_s(const Json& event) {
  auto time = event.find("time");
  if (time == event.end() || !time->is_string()) return 0;
  return parse_utc_time(time->get<std::string>()).value_or(0);
}

Json time_or_null(double unix_s) {
  return unix_s > 0 ? Json(format_utc_time(unix_s)) : Json(nullptr);
}

// A journal value as T. A whole number must be one within T's range: a damaged or hand-edited
// value (1e300, -1 for a count) must not reach a conversion whose result is undefined.
template <typename T>
T value_as(const Json& item, const char* key) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const bool fits = item.is_number_unsigned()  ? std::in_range<T>(item.get<std::uint64_t>())
                      : item.is_number_integer() ? std::in_range<T>(item.get<std::int64_t>())
                                                 : false;
    if (!fits)
      throw std::domain_error(
          fmt::format("{}: {} is not a whole number from {} to {}", key,
                      excerpt(item.dump(-1, ' ', false, Json::error_handler_t::replace)),
                      std::numeric_limits<T>::min(), std::numeric_limits<T>::max()));
  }
  return item.get<T>();
}

template <typename T>
void take(const Json& event, const char* key, T& into) {
  if (auto item = event.find(key); item != event.end() && !item->is_null())
    into = value_as<T>(*item, key);
}

// One journal event as an applier sees it: the event, its time, and how to refuse it.
struct EventView {
  const Json& event;
  double time_s = 0;
  std::function<std::runtime_error(const std::string&)> fail;

  void progress(Job& job) const {
    take(event, "last_acked_line", job.last_acked_line);
    take(event, "last_acked_layer", job.last_acked_layer);
    take(event, "commands_acked", job.commands_acked);
  }
  void message(Job& job) const {
    if (auto item = event.find("message"); item != event.end() && item->is_string())
      job.message = item->get<std::string>();
  }
};

void clear_progress(Job& job) {
  job.last_acked_line = 0;
  job.last_acked_layer = -1;
  job.commands_acked = 0;
}

void apply_submitted(Job& job, const EventView& e) {
  take(e.event, "job", job.id);
  take(e.event, "printer", job.printer);
  if (auto item = e.event.find("kind"); item != e.event.end()) {
    auto parsed = job_kind_from(item->get<std::string>());
    if (!parsed) throw e.fail(fmt::format("unknown kind '{}'", excerpt(item->get<std::string>())));
    job.kind = *parsed;
  }
  take(e.event, "input", job.input);
  if (auto source = e.event.find("source"); source != e.event.end() && source->is_string())
    job.source = source->get<std::string>();
  take(e.event, "name", job.name);
  if (job.name.empty()) job.name = std::filesystem::path(job.input).stem().string();
  take(e.event, "options", job.options);
  take(e.event, "user", job.submitted_by);
  job.submitted_at_unix_s = e.time_s;
}

void apply_prepared(Job& job, const EventView& e) {
  job.plates.clear();
  for (const auto& item : e.event.at("plates")) job.plates.push_back(PlateInfo::from_json(item));
  // Journals written before design kinds had artifacts have none.
  job.artifacts.clear();
  if (auto item = e.event.find("artifacts"); item != e.event.end())
    for (const auto& artifact : *item) job.artifacts.push_back(ArtifactInfo::from_json(artifact));
  take(e.event, "artifacts_dir", job.artifacts_dir);
}

void apply_awaiting_bed_clear(Job& job, const EventView& e) {
  take(e.event, "plate", job.plate);
  job.pause.reset();
  job.waiting_since_unix_s = e.time_s;
  clear_progress(job);  // the plate that waits has not started
}

void apply_started(Job& job, const EventView& e) {
  take(e.event, "plate", job.plate);
  job.pause.reset();
  job.message.clear();
  job.waiting_since_unix_s = 0;
  clear_progress(job);
}

void apply_layer(Job& job, const EventView& e) {
  take(e.event, "plate", job.plate);
  take(e.event, "layer", job.last_acked_layer);
  take(e.event, "line", job.last_acked_line);
  e.progress(job);
}

void apply_paused(Job& job, const EventView& e) {
  const Json& event = e.event;
  take(event, "plate", job.plate);
  PauseRecord record;
  const auto reason_text = event.at("reason").get<std::string>();
  const auto reason = pause_reason_from(reason_text);
  if (!reason || *reason == PauseReason::none)
    throw e.fail(fmt::format("unknown pause reason '{}'", excerpt(reason_text)));
  record.reason = *reason;
  take(event, "message", record.message);
  take(event, "layer", record.layer);
  take(event, "z", record.marker_z);
  if (auto position = event.find("position"); position != event.end()) {
    take(*position, "x", record.x);
    take(*position, "y", record.y);
    take(*position, "z", record.z);
    take(*position, "e", record.e);
  }
  take(event, "relative_e", record.relative_e);
  take(event, "relative_xyz", record.relative_xyz);
  take(event, "feed_mm_s", record.feed_mm_s);
  take(event, "reheat_c", record.reheat_c);
  take(event, "marker_line", record.marker_line);
  take(event, "last_acked_line", record.last_acked_line);
  record.since_unix_s = e.time_s;
  job.pause = record;
  e.message(job);
  e.progress(job);
  if (record.layer >= 0 && !event.contains("last_acked_layer")) job.last_acked_layer = record.layer;
  job.waiting_since_unix_s = e.time_s;
}

void apply_resumed(Job& job, const EventView& e) {
  take(e.event, "plate", job.plate);
  job.pause.reset();
  job.message.clear();
  job.waiting_since_unix_s = 0;
}

void apply_requeued(Job& job, const EventView& e) {
  job.plates.clear();
  job.artifacts.clear();
  job.artifacts_dir.clear();
  job.plate = 0;
  e.message(job);
}

void apply_ended(Job& job, const EventView& e) {  // cancelled, failed, interrupted
  take(e.event, "plate", job.plate);
  e.progress(job);
  e.message(job);
  job.pause.reset();
  job.waiting_since_unix_s = 0;
}

void apply_cancelled(Job& job, const EventView& e) {
  apply_ended(job, e);
  if (e.event.contains("message")) return;
  const auto user = e.event.value("user", Json::object());
  job.message = user.contains("name") && user["name"].is_string()
                    ? "cancelled by " + user["name"].get<std::string>()
                    : "cancelled";
}

void apply_plate_done(Job& job, const EventView& e) {
  take(e.event, "plate", job.plate);
  e.progress(job);
}

void apply_stray_command(Job& job, const EventView& e) {
  // The count is the streamer's, per plate: the job adds them up.
  ++job.stray_acks;
  if (e.event.value("ran_command", true)) ++job.stray_commands;
}

void apply_done(Job& job, const EventView& e) {
  e.message(job);  // "2 plate(s) printed", "nothing to print; 3 artifacts in …"
  job.pause.reset();
  job.waiting_since_unix_s = 0;
}

void apply_message_only(Job& job, const EventView& e) {
  e.message(job);  // waiting-for-printer: why the port could not be opened
}

using EventApplier = void (*)(Job&, const EventView&);

// Every event this daemon knows, with what it takes from it besides the state (nullptr: only
// the state). An event of another name is a newer daemon's: kept, and skipped.
const std::map<std::string, EventApplier, std::less<>>& event_appliers() {
  static const std::map<std::string, EventApplier, std::less<>> appliers{
      {"submitted", apply_submitted},
      {"preparing", nullptr},
      {"prepared", apply_prepared},
      {"ready", nullptr},
      {"awaiting-bed-clear", apply_awaiting_bed_clear},
      {"confirmed", nullptr},
      {"started", apply_started},
      {"layer", apply_layer},
      {"paused", apply_paused},
      {"resumed", apply_resumed},
      {"resends", nullptr},
      {"error", nullptr},
      {"plate-done", apply_plate_done},
      {"done", apply_done},
      {"cancelled", apply_cancelled},
      {"failed", apply_ended},
      {"interrupted", apply_ended},
      {"requeued", apply_requeued},
      {"recovered", nullptr},
      {"message", nullptr},
      {"requested", nullptr},
      {"waiting-for-printer", apply_message_only},
      {"window", nullptr},
      {"stray-command", apply_stray_command},
  };
  return appliers;
}

void apply_event(Job& job, const Json& event) {
  if (!event.is_object())
    throw std::runtime_error(fmt::format("job {}: a journal event that is not an object", job.id));
  const auto field = [&](const char* key) { return event.contains(key) ? event[key] : Json(); };
  const std::uint64_t seq =
      field("seq").is_number_unsigned() ? field("seq").get<std::uint64_t>() : 0;
  const std::string type = field("event").is_string() ? field("event").get<std::string>() : "";
  const long long job_id =
      job.id != 0 || !field("job").is_number_integer() ? job.id : field("job").get<long long>();
  const auto fail = [&](const std::string& what) {
    return std::runtime_error(
        fmt::format("job {}: journal event {} ({}): {}", job_id, seq, excerpt(type), what));
  };
  const auto applier = event_appliers().find(type);
  if (applier == event_appliers().end()) {
    job.last_seq = std::max(job.last_seq, seq);
    return;  // a newer daemon's event: nothing this one knows to take from it
  }
  try {
    const auto state_item = event.find("state");
    if (state_item == event.end() || !state_item->is_string()) throw fail("has no \"state\"");
    const auto next = job_status_from(state_item->get<std::string>());
    if (!next)
      throw fail(fmt::format("unknown state '{}'", excerpt(state_item->get<std::string>())));
    // The first event sets the state; any other may keep it (a layer while printing) or must be
    // a transition of the state machine.
    const bool first = type == "submitted";
    if (!first && *next != job.status && !JobStateMachine::allowed(job.status, *next))
      throw fail(
          fmt::format("{} → {} is not a job transition", to_string(job.status), to_string(*next)));
    if (applier->second) applier->second(job, EventView{event, event_time_s(event), fail});
    job.status = *next;
    job.last_seq = std::max(job.last_seq, seq);
  } catch (const Json::exception& error) {
    throw fail(error.what());
  } catch (const std::domain_error& error) {
    throw fail(error.what());
  }
}

}  // namespace

std::string_view to_string(JobStatus status) {
  return name_of(kStatusNames, status);
}
std::string_view to_string(PauseReason reason) {
  return name_of(kReasonNames, reason);
}
std::string_view to_string(Confirmation confirmation) {
  return name_of(kConfirmationNames, confirmation);
}
std::string_view to_string(JobKind kind) {
  return name_of(kKindNames, kind);
}

std::optional<JobStatus> job_status_from(std::string_view text) {
  return value_of(kStatusNames, text);
}
std::optional<PauseReason> pause_reason_from(std::string_view text) {
  return value_of(kReasonNames, text);
}
std::optional<Confirmation> confirmation_from(std::string_view text) {
  return value_of(kConfirmationNames, text);
}
std::optional<JobKind> job_kind_from(std::string_view text) {
  return value_of(kKindNames, text);
}

std::optional<JobKind> job_kind_for_file(std::string_view file_name) {
  std::string extension = std::filesystem::path(file_name).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".yaml" || extension == ".yml") return JobKind::design;
  // A part's mesh in any format geometry::MeshReader reads: the kind keeps its first name.
  if (extension == ".stl" || extension == ".obj" || extension == ".off" || extension == ".ply" ||
      extension == ".3mf")
    return JobKind::stl;
  if (extension == ".gcode" || extension == ".gco" || extension == ".g") return JobKind::gcode;
  return std::nullopt;
}

bool is_final(JobStatus status) {
  return status == JobStatus::done || status == JobStatus::cancelled ||
         status == JobStatus::failed || status == JobStatus::interrupted;
}

std::optional<Confirmation> confirmation_needed(JobStatus status, PauseReason reason) {
  if (status == JobStatus::awaiting_bed_clear) return Confirmation::bed_cleared;
  if (status != JobStatus::paused) return std::nullopt;
  return reason == PauseReason::mesh ? Confirmation::mesh_placed : Confirmation::resume;
}

Json PlateInfo::to_json() const {
  return Json{{"number", number},
              {"gcode", gcode},
              {"manifest", manifest},
              {"layers", layers},
              {"commands", commands},
              {"mesh_pause_after_layer",
               mesh_pause_after_layer ? Json(*mesh_pause_after_layer) : Json(nullptr)},
              {"estimated_time_s", estimated_time_s},
              {"filament_g", filament_g}};
}

PlateInfo PlateInfo::from_json(const Json& json) {
  PlateInfo plate;
  plate.number = value_as<int>(json.at("number"), "number");
  plate.gcode = json.at("gcode").get<std::string>();
  take(json, "manifest", plate.manifest);
  take(json, "layers", plate.layers);
  take(json, "commands", plate.commands);
  if (auto item = json.find("mesh_pause_after_layer"); item != json.end() && !item->is_null())
    plate.mesh_pause_after_layer = value_as<int>(*item, "mesh_pause_after_layer");
  take(json, "estimated_time_s", plate.estimated_time_s);
  take(json, "filament_g", plate.filament_g);
  return plate;
}

Json ArtifactInfo::to_json() const {
  return Json{{"file", file}, {"role", role}, {"description", description}};
}

ArtifactInfo ArtifactInfo::from_json(const Json& json) {
  ArtifactInfo artifact;
  artifact.file = json.at("file").get<std::string>();
  take(json, "role", artifact.role);
  take(json, "description", artifact.description);
  return artifact;
}

Json Job::to_json() const {
  Json pause_json = nullptr;
  if (pause) {
    pause_json =
        Json{{"reason", to_string(pause->reason)},
             {"message", pause->message},
             {"layer", pause->layer},
             {"z", pause->marker_z},
             {"position", {{"x", pause->x}, {"y", pause->y}, {"z", pause->z}, {"e", pause->e}}},
             {"relative_e", pause->relative_e},
             {"feed_mm_s", pause->feed_mm_s},
             {"reheat_c", pause->reheat_c},
             {"marker_line", pause->marker_line},
             {"last_acked_line", pause->last_acked_line},
             {"since", time_or_null(pause->since_unix_s)}};
  }
  Json plates_json = Json::array();
  for (const auto& item : plates) plates_json.push_back(item.to_json());
  Json artifacts_json = Json::array();
  for (const auto& item : artifacts) artifacts_json.push_back(item.to_json());
  const PlateInfo* current = (plate >= 1 && plate <= static_cast<int>(plates.size()))
                                 ? &plates[static_cast<std::size_t>(plate - 1)]
                                 : nullptr;
  const std::uint64_t commands_total = current ? current->commands : 0;
  double percent = 0;
  if (status == JobStatus::done) {
    percent = 100;
  } else if (commands_total > 0) {
    // In whole tenths, rounded down: 99.96 % is not done yet.
    const std::uint64_t tenths = std::min(commands_acked, commands_total) * 1000 / commands_total;
    percent = static_cast<double>(tenths) / 10.0;
  }
  const auto confirm = confirmation_needed(status, pause_reason());
  return Json{
      {"id", id},
      {"name", name},
      {"printer", printer},
      {"kind", to_string(kind)},
      {"status", to_string(status)},
      {"pause_reason",
       pause_reason() == PauseReason::none ? Json(nullptr) : Json(to_string(pause_reason()))},
      {"pause", pause_json},
      {"confirm", confirm ? Json(to_string(*confirm)) : Json(nullptr)},
      {"waiting_since", time_or_null(waiting_since_unix_s)},
      {"message", message},
      {"submitted_by", submitted_by},
      {"submitted_at", time_or_null(submitted_at_unix_s)},
      {"options", options},
      {"input", input},
      {"plates", plates_json},
      {"plate", plate},
      {"plates_total", plates.size()},
      {"artifacts", artifacts_json},
      {"artifacts_dir", artifacts_dir},
      {"progress",
       {{"last_acked_line", last_acked_line},
        {"last_acked_layer", last_acked_layer},
        {"commands_acked", commands_acked},
        {"commands_total", commands_total},
        {"layers", current ? current->layers : 0},
        {"percent", percent}}},
      {"link", {{"stray_acks", stray_acks}, {"stray_commands", stray_commands}}},
  };
}

void Job::apply(const Json& event) {
  Job next = *this;  // a bad event leaves the job as it was
  apply_event(next, event);
  *this = std::move(next);
}

}  // namespace zipfab::daemon
