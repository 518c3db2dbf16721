// CliRunner: runs the built executables as a user would and captures exit code and output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace zipfab::test {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

inline std::filesystem::path zipfab_binary() {
  return std::filesystem::path(ZIPFAB_BINARY_DIR) / "tools" / "zipfab";
}

// Runs `command` through /bin/sh with stdin from /dev/null.
inline CliResult run_shell(const std::string& command) {
  static int counter = 0;
  auto dir = std::filesystem::temp_directory_path() / "zipfab-cli";
  std::filesystem::create_directories(dir);
  auto out_path = dir / ("out-" + std::to_string(::getpid()) + "-" + std::to_string(counter));
  auto err_path = dir / ("err-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::string full = command + " </dev/null >" + out_path.string() + " 2>" + err_path.string();
  int status = std::system(full.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_text(out_path);
  result.err = read_text(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

inline CliResult run_zipfab(const std::string& arguments) {
  return run_shell(zipfab_binary().string() + " " + arguments);
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "zipfab-it" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace zipfab::test
