#include "tools/zipfab/daemon_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <iostream>
#include <thread>
#include <vector>

#include "daemon/rpc_error.hpp"
#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

std::atomic<bool> interrupt_flag{false};

extern "C" void on_watch_interrupt(int) {
  interrupt_flag.store(true);
}

}  // namespace

void add_socket_option(CLI::App* command, std::string& socket_path) {
  socket_path = daemon::ControlClient::default_socket_path().string();
  command->add_option("--socket", socket_path, "zipfabd's control socket ($ZIPFAB_SOCKET)")
      ->capture_default_str();
}

std::unique_ptr<daemon::ControlClient> connect_daemon(const std::string& socket_path) {
  return std::make_unique<daemon::ControlClient>(socket_path);
}

int run_daemon_command(const std::function<int()>& body) {
  try {
    return body();
  } catch (const daemon::ControlConnectionError& error) {
    std::cerr << "zipfab: " << error.what() << "\n";
    return exit_failure;
  } catch (const daemon::RpcError& error) {
    std::cerr << "zipfab: " << error.what() << "\n";
    bool bad_input = error.code() == daemon::rpc_code::invalid_params ||
                     error.code() == daemon::rpc_code::not_found;
    return bad_input ? exit_bad_input : exit_failure;
  } catch (const CommandFailure& failure) {
    std::cerr << "zipfab: " << failure.what() << "\n";
    return failure.exit_code();
  }
}

void catch_interrupts() {
  struct sigaction action {};
  action.sa_handler = on_watch_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
}

bool interrupted() {
  return interrupt_flag.load();
}

bool ask_yes(const std::string& question, bool assume_yes) {
  std::cout << question;
  if (assume_yes) {
    std::cout << "yes (--yes)\n";
    return true;
  }
  std::cout.flush();
  std::string answer;
  if (!std::getline(std::cin, answer)) {
    std::cout << "\n";
    return false;
  }
  auto first = answer.find_first_not_of(" \t\r");
  auto last = answer.find_last_not_of(" \t\r");
  answer = first == std::string::npos ? "" : answer.substr(first, last - first + 1);
  std::transform(answer.begin(), answer.end(), answer.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return answer == "y" || answer == "yes";
}

long long select_job(daemon::ControlClient& client, std::optional<long long> job,
                     const std::string& printer,
                     const std::function<bool(const nlohmann::json& job)>& wanted,
                     const std::string& none_message) {
  if (job) return *job;
  nlohmann::json params = {{"active", true}};
  if (!printer.empty()) params["printer"] = printer;
  auto jobs = client.call("job.list", params).at("jobs");
  std::vector<nlohmann::json> candidates;
  for (const auto& item : jobs) {
    if (wanted(item)) candidates.push_back(item);
  }
  if (candidates.size() == 1) return candidates.front().at("id").get<long long>();
  if (candidates.empty()) throw CommandFailure(exit_failure, none_message);
  std::string list;
  for (const auto& item : candidates) {
    if (!list.empty()) list += ", ";
    list += fmt::format("{} on {}", json_integer(item, "id"), json_text(item, "printer"));
  }
  throw CommandFailure(exit_bad_input, fmt::format("{} jobs fit: {}; name one (or --printer)",
                                                   candidates.size(), list));
}

nlohmann::json get_job(daemon::ControlClient& client, long long job) {
  return client.call("job.get", {{"job", job}});
}

nlohmann::json wait_job(daemon::ControlClient& client, long long job,
                        const std::function<bool(const nlohmann::json& job)>& done,
                        std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    auto result = get_job(client, job);
    if (done(result) || std::chrono::steady_clock::now() >= deadline) return result;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace zipfab::cli
