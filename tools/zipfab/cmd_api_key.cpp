// `zipfab api-key create|revoke|list`: the keys zipfabd's web page and the slicers' uploads
// authenticate with, in the key file beside the daemon's state (docs/web.md). Edits the file
// directly (it runs where zipfabd runs, as root or as the daemon's user); the daemon reads it
// again on every login.
#include <ctime>
#include <iostream>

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

daemon::ApiKeyStore store_of(const ApiKeyOptions& options) {
  const auto config = daemon::DaemonConfig::load(options.config);
  return daemon::ApiKeyStore::load(daemon::ApiKeyStore::default_path(config));
}

int create(const ApiKeyOptions& options) {
  auto store = store_of(options);
  const std::string key = store.create(options.name, std::time(nullptr));
  store.save();
  std::cout << key << "\n";
  std::cerr << "zipfab: the API key of '" << options.name << "' is above; it is shown only now ("
            << store.file().string() << " keeps its hash). Give it as X-Api-Key, or log in to "
            << "the web page with it.\n";
  return exit_ok;
}

int revoke(const ApiKeyOptions& options) {
  auto store = store_of(options);
  if (!store.revoke(options.name))
    throw InputError(store.file().string() + ": no key named '" + options.name + "'");
  store.save();
  std::cout << "revoked the API key of '" << options.name << "'\n";
  return exit_ok;
}

int list(const ApiKeyOptions& options) {
  const auto store = store_of(options);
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
