// Daemon: the control protocol's printer methods (daemon.info, printers.list, printer.status).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "core/excerpt.hpp"
#include "daemon/daemon.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/rpc_params.hpp"
#include "daemon/utc_time.hpp"
#include "profiles/profile_loader.hpp"
#include "profiles/setting_keys.hpp"

namespace zipfab::daemon {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

void Daemon::register_printer_methods() {
  methods_.add("daemon.info", [this](const RpcCall& call) { return daemon_info(call); });
  methods_.add("printers.list", [this](const RpcCall& call) { return printers_list(call); });
  methods_.add("printer.status", [this](const RpcCall& call) { return printer_status(call); });
  methods_.add("profiles.list", [](const RpcCall& call) { return profiles_list(call); });
}

// The profiles a job may name (the web page's mesh and material choosers): name and what it is.
nlohmann::json Daemon::profiles_list(const RpcCall& call) {
  const std::string kind = param_string(call, "kind", true);
  if (kind != "mesh" && kind != "material" && kind != "printer")
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("kind: '{}' is not mesh, material or printer", excerpt(kind)));
  const profiles::ProfileLoader loader;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& name : loader.available(kind)) {
    std::string description = name;
    if (kind == "mesh") {
      try {
        profiles::ProfileChoice choice;
        choice.mesh = name;
        description = loader.load(choice).get(profiles::key::mesh_name);
      } catch (const std::exception& error) {
        description = fmt::format("{} (cannot be read: {})", name, excerpt(error.what(), 160));
      }
    }
    list.push_back({{"name", name}, {"description", description}});
  }
  return {{"profiles", list}};
}

nlohmann::json Daemon::daemon_info(const RpcCall&) {
  return {{"version", ZIPFAB_VERSION},
          {"pid", ::getpid()},
          {"uptime_s", std::chrono::duration<double>(Clock::now() - started_).count()},
          {"state_dir", config_.state_dir.string()},
          {"socket", config_.socket_path.string()},
          {"http", http_ ? nlohmann::json(http_->endpoints()) : nlohmann::json(nullptr)},
          {"printers", config_.printers.size()},
          {"jobs", jobs_.size()},
          {"methods", methods_.names()}};
}

std::string Daemon::printer_param(const RpcCall& call, bool required) {
  std::string name = param_string(call, "printer", false);
  if (name.empty()) {
    if (config_.printers.size() == 1) return config_.printers.front().name;
    if (!required) return {};
    std::string names;
    for (const auto& printer : config_.printers)
      names += (names.empty() ? "" : ", ") + printer.name;
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("printer: required when there are several printers ({})", names));
  }
  if (!sessions_.count(name)) {
    std::string names;
    for (const auto& printer : config_.printers)
      names += (names.empty() ? "" : ", ") + printer.name;
    throw RpcError(rpc_code::not_found,
                   fmt::format("no printer named '{}' (printers: {})", excerpt(name), names));
  }
  return name;
}

// [width, depth] of the printer's bed from its profile (the page's layer preview), read once.
nlohmann::json Daemon::bed_size_of(const std::string& name) {
  auto [it, added] = bed_size_mm_.try_emplace(name, nullptr);
  if (!added) return it->second;
  if (const auto* printer = config_.printer(name)) {
    try {
      const auto settings = JobPreparer::settings_for(nlohmann::json::object(), *printer);
      it->second = {settings.get(profiles::key::bed_width), settings.get(profiles::key::bed_depth)};
    } catch (const std::exception& error) {
      spdlog::warn("printer {}: {}", name, error.what());
    }
  }
  return it->second;
}

nlohmann::json Daemon::printer_status_of(const std::string& name) {
  auto& session = *sessions_.at(name);
  nlohmann::json out = session.status();
  out["bed_clear"] = bed_clear_[name];
  out["bed_size_mm"] = bed_size_of(name);
  JobEntry* entry = jobs_.active(name);
  std::string state = session.busy() ? "printing" : "idle";
  if (!out["link_error"].is_null() && !entry) state = "offline";
  nlohmann::json job = nullptr;
  if (entry) {
    const auto& j = entry->job;
    state = std::string(to_string(j.status));
    const PlateInfo* plate = j.plate >= 1 && j.plate <= static_cast<int>(j.plates.size())
                                 ? &j.plates[static_cast<std::size_t>(j.plate - 1)]
                                 : nullptr;
    std::uint64_t acked = j.commands_acked;
    int layer = j.last_acked_layer;
    std::uint64_t line = j.last_acked_line;
    nlohmann::json link = {{"window", nullptr},
                           {"resend_requests", nullptr},
                           {"stray_acks", j.stray_acks},
                           {"stray_commands", j.stray_commands},
                           {"planner_starved_s", nullptr},
                           {"arcs_as_lines", nullptr}};
    if (entry->streaming) {
      const auto live = session.snapshot();
      link["window"] = live.credit_window ? "credit" : "ping-pong";
      link["resend_requests"] = live.resend_requests;
      // Seconds the planner held at most one move (ADVANCED_OK's P); null without reports.
      if (live.planner_move_oks > 0)
        link["planner_starved_s"] = std::round(live.planner_starved_s * 10) / 10;
      // Arcs the printer cannot run (Cap:ARCS:0), sent as the G1 segments Marlin would plan.
      link["arcs_as_lines"] = live.arcs_as_lines;
      if (live.commands_acked >= acked) {
        acked = live.commands_acked;
        layer = live.last_acked_layer;
        line = live.last_acked_file_line;
      }
    }
    const double fraction = plate && plate->commands
                                ? static_cast<double>(acked) / static_cast<double>(plate->commands)
                                : 0.0;
    double printing_s = entry->printing_s;
    if (j.status == JobStatus::printing)
      printing_s += std::chrono::duration<double>(Clock::now() - entry->printing_since).count();
    const auto confirm = confirmation_needed(j.status, j.pause_reason());
    nlohmann::json eta = nullptr;
    if (fraction > 0.01 && fraction < 1) eta = std::round(printing_s * (1 - fraction) / fraction);
    job = {{"id", j.id},
           {"name", j.name},
           {"mesh", mesh_of(*entry)},
           {"status", std::string(to_string(j.status))},
           {"pause_reason", j.pause ? nlohmann::json(std::string(to_string(j.pause->reason)))
                                    : nlohmann::json(nullptr)},
           {"pause_message", j.pause ? j.pause->message : j.message},
           {"attention",
            entry->attention ? nlohmann::json(entry->attention->message) : nlohmann::json(nullptr)},
           {"message", j.message},
           {"confirm",
            confirm ? nlohmann::json(std::string(to_string(*confirm))) : nlohmann::json(nullptr)},
           {"plate", j.plate},
           {"plates", j.plates.size()},
           {"layer", layer},
           {"layers", plate ? plate->layers : 0},
           {"commands_acked", acked},
           {"commands", plate ? plate->commands : 0},
           {"percent", std::floor(fraction * 1000) / 10},
           {"eta_s", eta},
           {"last_acked_line", line},
           {"link", link}};
  }
  out["state"] = state;
  out["job"] = job;
  return out;
}

nlohmann::json Daemon::printers_list(const RpcCall&) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& printer : config_.printers) {
    auto status = printer_status_of(printer.name);
    list.push_back(
        {{"name", printer.name},
         {"port", printer.port},
         {"profile", printer.profile},
         {"material", printer.material},
         {"mesh", printer.mesh},
         {"state", status["state"]},
         {"connected", status["connected"]},
         {"job", status["job"].is_null() ? nlohmann::json(nullptr) : status["job"]["id"]}});
  }
  return {{"printers", list}};
}

nlohmann::json Daemon::printer_status(const RpcCall& call) {
  return printer_status_of(printer_param(call, true));
}

}  // namespace zipfab::daemon
