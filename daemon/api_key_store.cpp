#include "daemon/api_key_store.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/input_error.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/utc_time.hpp"
#include "printer/print_hash.hpp"

namespace zipfab::daemon {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kHeader =
    "# zipfabd's API keys: name, SHA-256 of the key, created (UTC). The keys themselves are\n"
    "# shown once, by `zipfab api-key create NAME`; `zipfab api-key revoke NAME` removes one.\n";

bool valid_name(const std::string& name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

bool valid_hash(const std::string& hex) {
  return hex.size() == 64 && std::all_of(hex.begin(), hex.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Equal without a timing that says how many leading characters matched.
}  // namespace

bool ApiKeyStore::same_text(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ |= static_cast<unsigned char>(a[i] ^ b[i]);
  return differ == 0;
}

std::string ApiKeyStore::random_hex(std::size_t bytes) {
  std::string raw(bytes, '\0');
  for (std::size_t got = 0; got < bytes;) {
    const ssize_t n = ::getrandom(raw.data() + got, bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(fmt::format("getrandom: {}", std::strerror(errno)));
    got += static_cast<std::size_t>(n);
  }
  std::string hex;
  for (unsigned char c : raw) hex += fmt::format("{:02x}", c);
  return hex;
}

namespace {

void check_mode(const fs::path& file) {
  struct stat status {};
  if (::stat(file.c_str(), &status) != 0) return;
  if (status.st_mode & (S_IRWXG | S_IRWXO))
    throw InputError(
        fmt::format("{}: others than its owner may read or write it (mode {:03o}); "
                    "it holds the keys to the printers: chmod 600 {}",
                    file.string(), status.st_mode & 0777, file.string()));
}

ApiKeyEntry parse_line(const std::string& line, const std::string& where) {
  std::istringstream in(line);
  ApiKeyEntry entry;
  std::string extra;
  if (!(in >> entry.name >> entry.sha256_hex >> entry.created) || (in >> extra))
    throw InputError(where + ": expected NAME SHA256 CREATED");
  if (!valid_name(entry.name))
    throw InputError(fmt::format("{}: '{}' is not a key name (1 to 64 of A-Z a-z 0-9 . _ -)", where,
                                 entry.name));
  if (!valid_hash(entry.sha256_hex))
    throw InputError(where + ": the hash is not 64 lower-case hex digits");
  if (!parse_utc_time(entry.created))
    throw InputError(fmt::format("{}: '{}' is not a UTC time", where, entry.created));
  return entry;
}

[[noreturn]] void fail_errno(const fs::path& path, std::string_view what) {
  throw std::runtime_error(fmt::format("{}: {}: {}", path.string(), what, std::strerror(errno)));
}

}  // namespace

fs::path ApiKeyStore::default_path(const DaemonConfig& config) {
  return config.state_dir / "api-keys";
}

ApiKeyStore ApiKeyStore::load(const fs::path& file) {
  ApiKeyStore store;
  store.file_ = file;
  std::ifstream in(file);
  if (!in) {
    if (!fs::exists(file)) return store;
    throw InputError(fmt::format("{}: cannot read", file.string()));
  }
  check_mode(file);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line.front() == '#') continue;
    const std::string where = fmt::format("{}:{}", file.string(), number);
    ApiKeyEntry entry = parse_line(line, where);
    for (const auto& other : store.entries_)
      if (other.name == entry.name)
        throw InputError(fmt::format("{}: a second key named '{}'", where, entry.name));
    store.entries_.push_back(std::move(entry));
  }
  return store;
}

std::string ApiKeyStore::create(const std::string& name, std::time_t now) {
  if (!valid_name(name))
    throw InputError(fmt::format("'{}' is not a key name (1 to 64 of A-Z a-z 0-9 . _ -)", name));
  for (const auto& entry : entries_)
    if (entry.name == name)
      throw InputError(fmt::format("{}: '{}' has a key already (zipfab api-key revoke {} first)",
                                   file_.string(), name, name));
  const std::string key = std::string(key_prefix) + random_hex(32);
  entries_.push_back({name, printer::Sha256::hex(key), format_utc_time(static_cast<double>(now))});
  return key;
}

bool ApiKeyStore::revoke(const std::string& name) {
  const auto it = std::find_if(entries_.begin(), entries_.end(),
                               [&](const ApiKeyEntry& entry) { return entry.name == name; });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

std::optional<std::string> ApiKeyStore::name_of(std::string_view key) const {
  const std::string hash = printer::Sha256::hex(key);
  std::optional<std::string> found;
  for (const auto& entry : entries_)
    if (same_text(entry.sha256_hex, hash)) found = entry.name;
  return found;
}

bool ApiKeyStore::holds(std::string_view name, std::string_view sha256_hex) const {
  bool found = false;
  for (const auto& entry : entries_)
    found |= entry.name == name && same_text(entry.sha256_hex, sha256_hex);
  return found;
}

void ApiKeyStore::save() const {
  std::string text(kHeader);
  for (const auto& entry : entries_)
    text += fmt::format("{} {} {}\n", entry.name, entry.sha256_hex, entry.created);
  const fs::path dir = file_.parent_path().empty() ? fs::path(".") : file_.parent_path();
  const fs::path temporary = dir / fmt::format(".{}.{}", file_.filename().string(), ::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) fail_errno(temporary, "cannot create");
  std::string failed;  // the first step that failed, with errno's text
  const auto step = [&](bool ok, std::string_view what) {
    if (!ok && failed.empty()) failed = fmt::format("{}: {}", what, std::strerror(errno));
    return ok && failed.empty();
  };
  step(::fchmod(fd, 0600) == 0, "cannot chmod 600");
  // Run as root (zipfab api-key by the administrator), the daemon's user must still read it.
  struct stat owner {};
  if (::geteuid() == 0 && ::stat(dir.c_str(), &owner) == 0)
    step(::fchown(fd, owner.st_uid, owner.st_gid) == 0, "cannot give it to the directory's owner");
  for (std::size_t done = 0; failed.empty() && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (step(n > 0, "cannot write")) done += static_cast<std::size_t>(n);
  }
  step(::fsync(fd) == 0, "cannot fsync");
  ::close(fd);
  step(::rename(temporary.c_str(), file_.c_str()) == 0, "cannot rename into place");
  if (!failed.empty()) {
    ::unlink(temporary.c_str());
    throw std::runtime_error(fmt::format("{}: {}", file_.string(), failed));
  }
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    ::fsync(dfd);  // the rename itself survives a power cut
    ::close(dfd);
  }
}

}  // namespace zipfab::daemon
