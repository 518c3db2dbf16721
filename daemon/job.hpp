// Job: one submitted print (a design's plates, an STL or a G-code file) and where it stands.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace zipfab::daemon {

enum class JobStatus {
  queued,              // submitted, waiting for the worker
  preparing,           // the worker slices it into plates
  ready,               // plates sliced, waiting for the printer
  printing,            // a plate is streaming (also while the streamer connects or resumes)
  paused,              // see PauseReason
  awaiting_bed_clear,  // before a plate: the operator confirms the bed is clear
  done,
  cancelled,
  failed,
  interrupted,
};

// stray_command: the printer acknowledged a line zipfabd never numbered (docs/protocol.md).
enum class PauseReason { none, mesh, operator_request, printer_not_responding, stray_command };

// What job.resume must be told; it has to fit the pause.
enum class Confirmation { mesh_placed, bed_cleared, resume };

enum class JobKind { design, stl, gcode };

// Wire strings: "awaiting-bed-clear", "printer-not-responding", "operator", "mesh-placed", ...
std::string_view to_string(JobStatus status);
std::string_view to_string(PauseReason reason);
std::string_view to_string(Confirmation confirmation);
std::string_view to_string(JobKind kind);
// nullopt for an unknown string.
std::optional<JobStatus> job_status_from(std::string_view text);
std::optional<PauseReason> pause_reason_from(std::string_view text);
std::optional<Confirmation> confirmation_from(std::string_view text);
std::optional<JobKind> job_kind_from(std::string_view text);
// By extension: .yaml/.yml design, .stl stl, .gcode/.gco/.g gcode.
std::optional<JobKind> job_kind_for_file(std::string_view file_name);

bool is_final(JobStatus status);  // done, cancelled, failed, interrupted
// The confirmation a job in this state and pause needs (nullopt: it is not waiting for one).
std::optional<Confirmation> confirmation_needed(JobStatus status, PauseReason reason);

struct PlateInfo {
  int number = 0;        // 1-based
  std::string gcode;     // file name inside the job directory ("plate-01.gcode")
  std::string manifest;  // "plate-01.manifest.json"
  int layers = 0;
  std::uint64_t commands = 0;
  std::optional<int> mesh_pause_after_layer;
  double estimated_time_s = 0;
  double filament_g = 0;
  nlohmann::json to_json() const;
  static PlateInfo from_json(const nlohmann::json& json);
};

// A file of a design that is not printed (a cut sheet, a cut list, the layout), kept in the job's
// directory for the operator.
struct ArtifactInfo {
  std::string file;  // inside the job directory ("plates/sheet-1.dxf")
  std::string role;  // "cut-sheet", "cut-list", "layout", ... (geometry/design_artifact.hpp)
  std::string description;
  nlohmann::json to_json() const;
  static ArtifactInfo from_json(const nlohmann::json& json);
};

// The pause as the streamer recorded it: enough to resume after a daemon restart.
struct PauseRecord {
  PauseReason reason = PauseReason::none;
  std::string message;
  int layer = -1;
  double marker_z = 0;
  double x = 0, y = 0, z = 0, e = 0;
  bool relative_e = false;
  bool relative_xyz = false;  // G91 was in force (the resume plan restores it)
  double feed_mm_s = 0;
  double reheat_c = 0;
  std::uint64_t marker_line = 0;      // file line of the "@pause" (0: operator pause)
  std::uint64_t last_acked_line = 0;  // file line
  double since_unix_s = 0;
};

struct Job {
  long long id = 0;
  std::string name;  // the input's stem unless given
  std::string printer;
  JobKind kind = JobKind::gcode;
  std::string input;  // file name under input/
  // The path it was submitted from ("" when its content was sent): a design's relative file
  // names (a scaffold's mesh) are found beside it, not beside its copy under input/.
  std::string source;
  nlohmann::json options = nlohmann::json::object();       // {mesh, material, set[]}
  nlohmann::json submitted_by = nlohmann::json::object();  // peer credentials
  double submitted_at_unix_s = 0;

  JobStatus status = JobStatus::queued;
  std::string message;  // why it paused, failed, was interrupted; how it ended when done
  std::vector<PlateInfo> plates;
  std::vector<ArtifactInfo> artifacts;  // what to cut, bend or read before the first plate
  std::string artifacts_dir;            // where they are (absolute)
  int plate = 0;  // the plate printing, paused or awaiting the bed (1-based); 0 before the first
  std::optional<PauseRecord> pause;
  double waiting_since_unix_s = 0;  // when the current confirmation wait began

  // Progress of the current plate.
  std::uint64_t last_acked_line = 0;
  int last_acked_layer = -1;
  std::uint64_t commands_acked = 0;

  // Oks of lines zipfabd never numbered, over the whole job ("stray-command" events): all of
  // them, and those whose line ran as a command.
  std::uint64_t stray_acks = 0;
  std::uint64_t stray_commands = 0;

  std::uint64_t last_seq = 0;  // seq of the last journal event applied

  PauseReason pause_reason() const { return pause ? pause->reason : PauseReason::none; }
  // The job.get result of docs/control-protocol.md (without events). Besides the spec's fields:
  // pause {reason, message, layer, z, position{x,y,z,e}, relative_e, feed_mm_s, reheat_c,
  // marker_line, last_acked_line, since} or null, confirm (the job.resume confirmation it waits
  // for, or null), waiting_since (ISO or null), options, input, plates_total, artifacts
  // [{file, role, description}] and artifacts_dir. progress.percent is
  // of the current plate, in tenths rounded down (100 once done).
  nlohmann::json to_json() const;
  // Applies one journal event (as written by JobJournal) to the job: status, plates, pause,
  // progress. Events of an unknown type are ignored. Used at submit, at every event and to
  // rebuild jobs from their journal at start.
  void apply(const nlohmann::json& event);
};

}  // namespace zipfab::daemon
