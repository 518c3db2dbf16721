// `zipfab api-key create|revoke|list`: the keys zipfabd's web page and the slicers' uploads
// authenticate with, in the key file beside the daemon's state (docs/web.md). Edits the file
// directly (it runs where zipfabd runs, as root or as the daemon's user); the daemon reads it
// again on every login.
#include <pwd.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "core/input_error.hpp"
#include "daemon/api_key_store.hpp"
#include "daemon/daemon_config.hpp"
#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct ApiKeyOptions {
  std::string config = "/etc/zipfab/zipfabd.yaml";
  std::string name;
};

// The key file's directory, made when zipfabd has not run yet (a key must exist before it may
// listen beyond loopback); made by root, it goes to the daemon's user, as systemd's
// StateDirectory= would make it, so that the file saved in it is the daemon's too.
void make_state_dir(const std::filesystem::path& dir) {
  if (std::filesystem::exists(dir)) return;
  std::filesystem::create_directories(dir);
  if (::geteuid() != 0) return;
  if (const struct passwd* user = ::getpwnam("zipfab"))
    if (::chown(dir.c_str(), user->pw_uid, user->pw_gid) != 0)
      throw std::runtime_error(dir.string() + ": cannot give it to the zipfab user");
}

daemon::ApiKeyStore store_of(const ApiKeyOptions& options, bool for_writing) {
  const auto config = daemon::DaemonConfig::load(options.config);
  const auto file = config.http && !config.http->api_keys.empty()
                        ? config.http->api_keys
                        : daemon::ApiKeyStore::default_path(config);
  if (for_writing) make_state_dir(file.parent_path());
  return daemon::ApiKeyStore::load(file);
}

int create(const ApiKeyOptions& options) {
  auto store = store_of(options, true);
  const std::string key = store.create(options.name, std::time(nullptr));
  store.save();
  std::cout << key << "\n";
  std::cerr << "zipfab: the API key of '" << options.name << "' is above; it is shown only now ("
            << store.file().string() << " keeps its hash). Give it as X-Api-Key, or log in to "
            << "the web page with it.\n";
  return exit_ok;
}

int revoke(const ApiKeyOptions& options) {
  auto store = store_of(options, true);
  if (!store.revoke(options.name))
    throw InputError(store.file().string() + ": no key named '" + options.name + "'");
  store.save();
  std::cout << "revoked the API key of '" << options.name << "'\n";
  return exit_ok;
}

int list(const ApiKeyOptions& options) {
  const auto store = store_of(options, false);
  std::vector<std::vector<std::string>> rows{{"NAME", "CREATED"}};
  for (const auto& entry : store.entries()) rows.push_back({entry.name, entry.created});
  std::cout << table_text(rows);
  return exit_ok;
}

}  // namespace

void add_api_key_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<ApiKeyOptions>();
  auto* command =
      app.add_subcommand("api-key", "Make, revoke or list the API keys of zipfabd's web page");
  command->require_subcommand(1);
  const auto config_option = [&](CLI::App* sub) {
    sub->add_option("--config", options->config, "zipfabd's configuration (its state_dir)")
        ->capture_default_str();
  };
  auto* make = command->add_subcommand("create", "Make a key for NAME and print it, once");
  make->add_option("name", options->name, "Who or what uses it (journalled)")->required();
  config_option(make);
  make->callback([options, &body] { body = [options] { return create(*options); }; });
  auto* remove = command->add_subcommand("revoke", "Remove NAME's key");
  remove->add_option("name", options->name, "The key's name")->required();
  config_option(remove);
  remove->callback([options, &body] { body = [options] { return revoke(*options); }; });
  auto* show = command->add_subcommand("list", "The keys' names and when they were made");
  config_option(show);
  show->callback([options, &body] { body = [options] { return list(*options); }; });
}

}  // namespace zipfab::cli
