// OctoPrintApi: zipfab's printer and job as OctoPrint's REST API shows them (GET /api/job and
// GET /api/printer), built from printer.status, for slicers and tools that speak OctoPrint.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace zipfab::daemon {

class OctoPrintApi {
 public:
  // OctoPrint's state text: "Operational", "Printing", "Paused", "Offline".
  static std::string state_text(const nlohmann::json& status);
  // GET /api/job: {job {file, estimatedPrintTime, ...}, progress {completion, printTime,
  // printTimeLeft, ...}, state}; completion in percent, as OctoPrint gives it.
  static nlohmann::json job(const nlohmann::json& status);
  // GET /api/printer: {temperature {tool0, bed}, state {text, flags}}.
  static nlohmann::json printer(const nlohmann::json& status);
};

}  // namespace zipfab::daemon
