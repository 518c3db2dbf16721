// ApiKeyStore: the API keys of zipfabd's web page and of the slicers that upload to it: a file
// of names and SHA-256 hashes (a key itself is shown once, when it is made, and never stored),
// mode 0600, owned by the daemon's user. `zipfab api-key create|revoke|list` edits it.
#pragma once

#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace zipfab::daemon {

struct DaemonConfig;

struct ApiKeyEntry {
  std::string name;        // [A-Za-z0-9._-], 1 to 64 characters: journalled with what it does
  std::string sha256_hex;  // of the key's text
  std::string created;     // UTC, ISO 8601
};

class ApiKeyStore {
 public:
  static constexpr std::string_view key_prefix = "zfk_";  // then 64 hex digits: 32 random bytes

  // <state_dir>/api-keys.
  static std::filesystem::path default_path(const DaemonConfig& config);

  // Reads the file; a file that does not exist is an empty store. InputError "FILE:LINE: why"
  // for a malformed line or a repeated name, and "FILE: ..." for a file that others than its
  // owner may read or write (keys grant control of the printers: chmod 600 FILE).
  static ApiKeyStore load(const std::filesystem::path& file);

  // Makes a key for `name` and returns it (the only time it is seen). InputError for a name
  // that is not 1 to 64 of [A-Za-z0-9._-] or that has a key already (revoke it first).
  std::string create(const std::string& name, std::time_t now);
  // Removes the key of `name`; false when there is none.
  bool revoke(const std::string& name);
  // The name a key belongs to, or nothing. Every entry's hash is compared, in constant time.
  std::optional<std::string> name_of(std::string_view key) const;

  // Writes the file at once (a temporary file beside it, synced, renamed over it), mode 0600;
  // run as root, it gives the file to the owner of its directory (the daemon's user).
  void save() const;

  // True when the store still holds `name` with the key whose SHA-256 is `sha256_hex` (a web
  // session made with a key ends when the key is revoked, even if the name gets a new one).
  bool holds(std::string_view name, std::string_view sha256_hex) const;

  // `bytes` random bytes from the kernel as hex (keys, session tokens).
  static std::string random_hex(std::size_t bytes);
  // Compares in time that depends only on the lengths.
  static bool same_text(std::string_view a, std::string_view b);

  const std::vector<ApiKeyEntry>& entries() const { return entries_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  std::vector<ApiKeyEntry> entries_;
};

}  // namespace zipfab::daemon
