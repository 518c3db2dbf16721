// JobPreparer: turns a job's input (a design of any kind, STL, G-code) into plates with G-code and
// manifests, and a design's artifacts, in the job's directory. Runs on the daemon's worker thread:
// the event loop never waits for it.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "daemon/daemon_config.hpp"
#include "daemon/job.hpp"
#include "profiles/settings.hpp"

namespace zipfab::daemon {

// What preparing a job made: the plates to print and the design's other files.
struct PreparedJob {
  std::vector<PlateInfo> plates;        // may be empty: a design with nothing to print
  std::vector<ArtifactInfo> artifacts;  // files relative to the job directory
  std::filesystem::path artifacts_dir;  // <job_dir>/plates
  nlohmann::json mesh_repair;           // a mesh job's geometry::RepairReport; null otherwise
  // A G-code job whose slicer left a pause for the mesh (option slicer_pause): what was found and
  // the MeshEmbedder report of the bonding layer put after it; null otherwise.
  nlohmann::json slicer_pause;
};

class JobPreparer {
 public:
  // Writes <job_dir>/plates/ at once (one rename; nothing half-written on error): the plates
  // and a design's artifacts, their files named relative to job_dir. Throws InputError for
  // input the pipeline refuses (the message names the file, key or line), std::exception
  // otherwise. A design's relative file names are found in source_dir (where it was submitted
  // from) when given, else beside `input`.
  static PreparedJob prepare(JobKind kind, const std::filesystem::path& input,
                             const nlohmann::json& options, const PrinterConfig& printer,
                             const std::filesystem::path& job_dir,
                             const std::filesystem::path& source_dir = {});

  // The settings a plate was sliced with, rebuilt from its manifest (the streamer's park
  // position, temperatures and line limits): exact, whatever profiles changed since.
  static profiles::Settings plate_settings(const std::filesystem::path& manifest);

  // The settings for a printer and job options without an input (G-code jobs, checks at
  // submit): printer profile < material < mesh < config overrides < job overrides.
  static profiles::Settings settings_for(const nlohmann::json& options,
                                         const PrinterConfig& printer);
};

}  // namespace zipfab::daemon
