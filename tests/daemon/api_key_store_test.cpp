// ApiKeyStore: keys made once and stored only as hashes, in a 0600 file written at once; the
// file read back with its errors located.
#include "daemon/api_key_store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "core/input_error.hpp"
#include "printer/print_hash.hpp"
#include "tests/daemon/temp_dir.hpp"

namespace zipfab::daemon {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(ApiKeyStore, KeysAreShownOnceAndStoredAsHashes) {
  test::TempDir dir;
  const auto file = dir.path() / "api-keys";
  ApiKeyStore store = ApiKeyStore::load(file);  // no file yet: empty
  EXPECT_TRUE(store.entries().empty());
  const std::string phone = store.create("phone", 1766390400);  // 2025-12-22 08:00:00 UTC
  const std::string slicer = store.create("prusaslicer-mk4", 1766390400);
  EXPECT_THAT(phone, MatchesRegex("zfk_[0-9a-f]{64}"));
  EXPECT_NE(phone, slicer);
  store.save();

  struct stat status {};
  ASSERT_EQ(::stat(file.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0600u);
  const std::string text = read_file(file);
  EXPECT_EQ(text.find(phone.substr(4)), std::string::npos) << "the key itself is stored";
  EXPECT_NE(text.find("phone " + printer::Sha256::hex(phone) + " 2025-12-22T08:00:00"),
            std::string::npos)
      << text;

  const ApiKeyStore again = ApiKeyStore::load(file);
  ASSERT_EQ(again.entries().size(), 2u);
  EXPECT_EQ(again.name_of(phone), "phone");
  EXPECT_EQ(again.name_of(slicer), "prusaslicer-mk4");
  EXPECT_EQ(again.name_of(phone.substr(0, 67) + (phone.back() == '0' ? "1" : "0")), std::nullopt);
  EXPECT_EQ(again.name_of(""), std::nullopt);

  ApiKeyStore edited = again;
  EXPECT_TRUE(edited.revoke("phone"));
  EXPECT_FALSE(edited.revoke("phone"));
  edited.save();
  EXPECT_EQ(ApiKeyStore::load(file).name_of(phone), std::nullopt);
  EXPECT_EQ(ApiKeyStore::load(file).name_of(slicer), "prusaslicer-mk4");
  // No temporary file is left beside it.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& item : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(ApiKeyStore, NamesAreCheckedAndKeptApart) {
  test::TempDir dir;
  ApiKeyStore store = ApiKeyStore::load(dir.path() / "api-keys");
  store.create("phone", 0);
  EXPECT_THAT(error_of([&] { store.create("phone", 0); }),
              HasSubstr("'phone' has a key already (zipfab api-key revoke phone first)"));
  for (const std::string& bad :
       std::vector<std::string>{"", "two words", "semi;colon", std::string(65, 'a'), "é"})
    EXPECT_THAT(error_of([&] { store.create(bad, 0); }), HasSubstr("is not a key name")) << bad;
  EXPECT_NO_THROW(store.create(std::string(64, 'a'), 0));
}

TEST(ApiKeyStore, ABadFileIsRefusedWithItsLine) {
  test::TempDir dir;
  const auto file = dir.path() / "api-keys";
  const std::string hash(64, 'a');
  const auto write = [&](const std::string& text, mode_t mode) {
    std::ofstream(file) << text;
    ::chmod(file.c_str(), mode);
  };
  const auto error = [&] { return error_of([&] { ApiKeyStore::load(file); }); };
  write("# comment\n\nphone " + hash + " 2025-12-22T08:00:00Z\nphone\n", 0600);
  EXPECT_EQ(error(), file.string() + ":4: expected NAME SHA256 CREATED");
  write("phone " + hash + " 2025-12-22T08:00:00Z\nphone " + hash + " 2025-12-22T08:00:00Z\n", 0600);
  EXPECT_EQ(error(), file.string() + ":2: a second key named 'phone'");
  write("phone ABC 2025-12-22T08:00:00Z\n", 0600);
  EXPECT_THAT(error(), HasSubstr(":1: the hash is not 64 lower-case hex digits"));
  write("phone " + hash + " yesterday\n", 0600);
  EXPECT_THAT(error(), HasSubstr(":1: 'yesterday' is not a UTC time"));
  write("phone " + hash + " 2025-12-22T08:00:00Z\n", 0644);
  EXPECT_THAT(error(), HasSubstr("others than its owner may read or write it (mode 644)"));
  EXPECT_THAT(error(), HasSubstr("chmod 600"));
}

}  // namespace
}  // namespace zipfab::daemon
