#include "daemon/octoprint_api.hpp"

namespace zipfab::daemon {

namespace {

using Json = nlohmann::json;

const Json& member(const Json& object, const char* key) {
  static const Json none;
  if (!object.is_object()) return none;
  const auto it = object.find(key);
  return it == object.end() ? none : *it;
}

Json number_or_null(const Json& value) {
  return value.is_number() ? value : Json(nullptr);
}

Json temperature(const Json& reading) {
  return {{"actual", number_or_null(member(reading, "actual_c"))},
          {"target", number_or_null(member(reading, "target_c"))},
          {"offset", 0}};
}

}  // namespace

std::string OctoPrintApi::state_text(const Json& status) {
  const std::string state =
      member(status, "state").is_string() ? status["state"].get<std::string>() : "";
  if (state == "printing") return "Printing";
  if (state == "paused" || state == "awaiting-bed-clear") return "Paused";
  if (state == "offline" || !member(status, "connected").is_boolean() || !status["connected"])
    return "Offline";
  return "Operational";
}

Json OctoPrintApi::job(const Json& status) {
  const Json& job = member(status, "job");
  Json file = {{"name", nullptr}, {"path", nullptr}, {"origin", "local"},
               {"size", nullptr}, {"date", nullptr}, {"display", nullptr}};
  Json progress = {{"completion", nullptr},
                   {"filepos", nullptr},
                   {"printTime", nullptr},
                   {"printTimeLeft", nullptr},
                   {"printTimeLeftOrigin", nullptr}};
  Json estimated = nullptr;
  if (job.is_object()) {
    file["name"] = member(job, "name");
    file["display"] = member(job, "name");
    file["path"] = member(job, "name");
    progress["completion"] = number_or_null(member(job, "percent"));
    progress["filepos"] = number_or_null(member(job, "last_acked_line"));
    progress["printTimeLeft"] = number_or_null(member(job, "eta_s"));
    if (!progress["printTimeLeft"].is_null()) progress["printTimeLeftOrigin"] = "estimate";
    estimated = number_or_null(member(job, "estimated_time_s"));
  }
  return {{"job",
           {{"file", file},
            {"estimatedPrintTime", estimated},
            {"filament", nullptr},
            {"user", nullptr}}},
          {"progress", progress},
          {"state", state_text(status)}};
}

Json OctoPrintApi::printer(const Json& status) {
  const std::string text = state_text(status);
  const Json& temperatures = member(status, "temperatures");
  const bool operational = text != "Offline";
  return {{"temperature",
           {{"tool0", temperature(member(temperatures, "hotend"))},
            {"bed", temperature(member(temperatures, "bed"))}}},
          {"state",
           {{"text", text},
            {"flags",
             {{"operational", operational},
              {"printing", text == "Printing"},
              {"paused", text == "Paused"},
              {"pausing", false},
              {"cancelling", false},
              {"ready", text == "Operational"},
              {"error", false},
              {"closedOrError", !operational},
              {"sdReady", false},
              {"finishing", false}}}}},
          {"sd", {{"ready", false}}}};
}

}  // namespace zipfab::daemon
